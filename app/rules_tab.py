"""The *Rules* tab: the playbook editor, apply/save/reload, uploads, downloads, save as test.

It owns its controls and the rules actions; the session (its :class:`~.rules_file.RulesFile`)
does the parsing, reading and writing. The app's frame worker calls :meth:`RulesTab.poll` to
follow the rules file on disk.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import viser

from ..rules import RuleError, atomic_write, default_playbook_text, parse_scenario
from .readout import rules_status
from .session import Session, unique_test_path
from .widgets import TabActions, set_value

EDITOR_CSS = """<style>
textarea { min-height: 30em !important; font-family: ui-monospace, Menlo, Consolas, monospace
  !important; font-size: 11.5px !important; line-height: 1.35 !important; white-space: pre
  !important; overflow-x: auto !important; tab-size: 2; }
</style>"""
"""viser's multi-line text is a small textarea: make it an editor-sized, monospaced one."""


def short_error(err: RuleError) -> str:
    """``name:line:column: message`` with the file's name only (for a notification)."""
    loc = err.location
    if loc is None:
        return str(err)
    return f"{Path(loc.file).name}:{loc.line}:{loc.column}: {err.message}"


class RulesTab:
    """Controls of the *Rules* tab (create it inside the tab's ``with`` block).

    Args:
        gui: The server's GUI.
        session: The board's state.
        actions: Callbacks into the app.
        on_rules_changed: Called after new rules run (the legend and the margin follow them).
    """

    def __init__(
        self,
        gui: viser.GuiApi,
        session: Session,
        actions: TabActions,
        *,
        on_rules_changed: Callable[[], None],
    ) -> None:
        self.session = session
        self.actions = actions
        self._on_rules_changed = on_rules_changed
        s = session
        gui.add_html(EDITOR_CSS)
        self.editor = gui.add_text("Playbook", s.rules_text, multiline=True)
        self.status = gui.add_markdown(rules_status(s.playbook, None))
        self.buttons = gui.add_button_group("Rules", ("apply", "save", "reload", "download"))
        self.save_to = gui.add_text("Save to", str(s.save_path))
        self.upload_rules = gui.add_upload_button("Upload rules", mime_type="*/*")
        self.upload_scenario = gui.add_upload_button("Upload scenario", mime_type="*/*")
        self.download_scenario = gui.add_button("Download scenario")
        self.test_folder = gui.add_text("Test folder", "./scenarios")
        self.save_test_button = gui.add_button("Save as test")
        self._bind()

    def _bind(self) -> None:
        s = self.session

        @self.buttons.on_click
        def _(event: viser.GuiEvent[Any]) -> None:
            action = self.buttons.value
            if action == "apply":
                self.apply(self.editor.value, client=event.client)
            elif action == "save":
                self.save(self.editor.value, Path(self.save_to.value), client=event.client)
            elif action == "reload":
                self.reload(client=event.client)
            elif event.client is not None:
                name = Path(self.save_to.value).name or "playbook.yaml"
                event.client.send_file_download(name, self.editor.value.encode("utf-8"))

        @self.upload_rules.on_upload
        def _(event: viser.GuiEvent[Any]) -> None:
            f = self.upload_rules.value
            text = f.content.decode("utf-8", errors="replace")
            set_value(self.editor, text)
            self.apply(text, client=event.client, filename=f.name or "<upload>")

        @self.upload_scenario.on_upload
        def _(event: viser.GuiEvent[Any]) -> None:
            f = self.upload_scenario.value
            self.load_scenario_text(
                f.content.decode("utf-8", errors="replace"),
                f.name or "<upload>",
                client=event.client,
            )

        @self.download_scenario.on_click
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                event.client.send_file_download("scenario.yaml", s.scenario_yaml().encode("utf-8"))

        @self.save_test_button.on_click
        def _(event: viser.GuiEvent[Any]) -> None:
            self.save_test(Path(self.test_folder.value), client=event.client)

    # -- rules ------------------------------------------------------------------------------

    def _error(self, client: viser.ClientHandle | None, title: str, err: RuleError) -> None:
        """Notification (short file name, line, column, message) plus the full text below."""
        self.status.content = rules_status(self.session.playbook, err)
        self.actions.notices.notify(client, title, short_error(err), error=True, topic="rules")

    def _changed(self) -> None:
        self.status.content = rules_status(self.session.playbook, None)
        self._on_rules_changed()
        self.actions.request_frame()

    def apply(
        self, text: str, *, client: viser.ClientHandle | None = None, filename: str | None = None
    ) -> RuleError | None:
        """Applies ``text``; on error notifies with file:line:col and keeps the last rules.

        ``filename`` names uploaded rules: the watched file is no longer watched.
        """
        s = self.session
        watched = s.rules_path
        err = s.apply_rules(text, filename=filename)
        if err is not None:
            self._error(client, "Rules not applied", err)
            return err
        body = f"{len(s.playbook.roles)} roles"
        if watched is not None and s.rules_path is None:
            body += f"; {watched} is no longer watched (Save writes these rules)"
        self.actions.notices.notify(client, "Rules applied", body)
        self._changed()
        return None

    def save(
        self, text: str, path: Path, *, client: viser.ClientHandle | None = None
    ) -> RuleError | None:
        """Saves valid rules to ``path`` atomically, keeping ``<name>.bak``."""
        try:
            err = self.session.save_rules(text, path)
        except OSError as exc:
            self.actions.notices.notify(client, "Not saved", f"{path}: {exc}", error=True)
            return RuleError(str(exc))
        if err is not None:
            self._error(client, "Not saved: rules have an error", err)
            return err
        self.actions.notices.notify(client, "Rules saved", str(path))
        self._changed()
        return None

    def poll(self) -> None:
        """Reloads the watched rules file when it changed, unless the coach has unsaved edits."""
        s, path = self.session, self.session.rules_path
        notices = self.actions.notices
        try:
            text = s.rules_file_changed()
        except OSError as exc:
            notices.notify(None, "Rules file changed but cannot be read", str(exc), error=True)
            return
        if text is None or path is None:
            return
        if self.editor.value != s.rules_text:
            notices.notify(
                None,
                "Rules file changed on disk",
                f"{path}: your edits are kept; Apply them or reload the file",
            )
            return
        self._reload(text, path, None)

    def reload(self, *, client: viser.ClientHandle | None = None) -> None:
        """Replaces the editor text with the watched rules file and applies it."""
        path = self.session.rules_path
        notices = self.actions.notices
        if path is None:
            notices.notify(client, "Nothing to reload", "the running rules are not from a file")
            return
        try:
            text = self.session.read_rules_file(path)
        except OSError as exc:
            notices.notify(client, "Rules not reloaded", str(exc), error=True)
            return
        set_value(self.editor, text)
        self._reload(text, path, client)

    def _reload(self, text: str, path: Path, client: viser.ClientHandle | None) -> None:
        err = self.session.apply_rules(text, filename=str(path))
        if err is not None:
            self._error(client, "Rules file has an error", err)
            return
        set_value(self.editor, text)
        self.actions.notices.notify(client, "Rules reloaded", str(path))
        self._changed()

    # -- scenarios and tests ----------------------------------------------------------------

    def load_scenario_text(
        self, text: str, filename: str, *, client: viser.ClientHandle | None = None
    ) -> bool:
        """Loads an uploaded scenario: its first frame on the board, its keyframes to play."""
        try:
            scenario = parse_scenario(text, filename=filename)
        except RuleError as err:
            self.actions.notices.notify(client, "Scenario not loaded", str(err), error=True)
            return False
        self.session.load_scenario(scenario, by=None if client is None else client.client_id)
        self.actions.notices.notify(client, "Scenario loaded", filename)
        self.actions.request_frame(fit_camera=True)
        return True

    def save_test(self, folder: Path, *, client: viser.ClientHandle | None = None) -> Path | None:
        """Writes the current world with its expectations into ``folder`` and offers a download."""
        try:
            text, exp = self.session.export_test()
            folder.mkdir(parents=True, exist_ok=True)
            path = unique_test_path(folder, exp["situation"])
            atomic_write(path, text)
        except (OSError, RuleError) as exc:
            self.actions.notices.notify(client, "Test not saved", str(exc), error=True)
            return None
        if client is not None:
            client.send_file_download(path.name, text.encode("utf-8"))
        self.actions.notices.notify(client, "Test saved", f"{path} ({self.check_hint(path)})")
        return path

    def check_hint(self, test: Path) -> str:
        """How to run ``test`` with ``rolecall check`` against the rules that run now."""
        s, rules = self.session, self.session.rules_path
        if rules is None and s.playbook.text == default_playbook_text():
            return f"run: rolecall check {test}"
        try:
            on_disk = None if rules is None else rules.read_text(encoding="utf-8")
        except OSError:
            on_disk = None
        if rules is None or on_disk != s.playbook.text:
            return (
                "the rules that run are not saved: save them first, "
                f"then run: rolecall check --rules <saved file> {test}"
            )
        return f"run: rolecall check --rules {rules} {test}"


__all__ = ["EDITOR_CSS", "RulesTab", "short_error"]
