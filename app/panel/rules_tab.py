"""The *Rules* tab: the playbook editor, apply/save/reload, uploads, downloads, save as test.

It owns its controls and the rules actions; the session (its :class:`~.rules_file.RulesFile`)
does the parsing, reading and writing. The app's frame worker calls :meth:`RulesTab.poll` to
follow the rules file on disk.

The tab writes only the two places of :class:`~.places.Places`: *Save* writes the rules file
the command line named, *Save as test* a file in the test folder, under a name the coach may
choose (a plain file name, never a path). Uploads larger than ``MAX_UPLOAD`` are refused
before anything decodes or parses them.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import viser

from ...rules import RuleError, Scenario, parse_scenario
from ...rules.scenario import NotAScenario
from ...rules.testing.snapshots import is_snapshot, scenario_from_snapshot
from ..board.lint_runner import LintResult, LintRunner
from ..board.places import NameRefused, numbered, scenario_stem
from ..board.rules_file import check_hint
from ..board.session import Session
from ..guard import MAX_UPLOAD
from .excerpt import error_excerpt, last_result
from .readout import finding_line, lint_counts, lint_markdown, rules_status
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


_SCENARIO_KEY = re.compile(r"^(us|them|ball|frames|referee|field)\s*:", re.M)
_RULES_KEY = re.compile(r"^(roles|situations|define|assignment|keeper|idle)\s*:", re.M)


def looks_like_scenario(text: str, filename: str = "<upload>") -> bool:
    """Whether an uploaded file is a scenario or a Sumatra snapshot rather than rules.

    A file that parses as a scenario is one; so is a broken file with a scenario's top-level
    keys (``us:``, ``frames:``, ...) and none of a playbook's (``roles:``, ``situations:``).
    """
    if is_snapshot(text):
        return True
    try:
        parse_scenario(text, filename=filename)
    except NotAScenario:
        return False
    except RuleError:
        return bool(_SCENARIO_KEY.search(text)) and not _RULES_KEY.search(text)
    return True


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
        self.status = gui.add_markdown(rules_status(s.rules, None))
        self.error_view = gui.add_markdown("")  # the failing line, numbered, with context
        self.lint_view = gui.add_markdown(lint_markdown(None))
        self.linter = LintRunner(self._lint_done)
        self.buttons = gui.add_button_group("Rules", ("apply", "save", "reload", "download"))
        self.upload_rules = gui.add_upload_button("Upload rules", mime_type="*/*")
        self.upload_scenario = gui.add_upload_button("Upload scenario", mime_type="*/*")
        self.download_scenario = gui.add_button("Download scenario")
        self.places = gui.add_markdown(
            f"Tests are saved in `{s.places.tests}` (`rolecall serve --tests DIR`)."
        )
        self.test_name = gui.add_text(
            "Test name", "", hint="a file name in the test folder; empty: a new name"
        )
        self.save_test_button = gui.add_button("Save as test")
        self.test_result = gui.add_markdown("")  # the last Save as test, until the next
        self._bind()
        self.linter.submit(s.playbook)

    def _bind(self) -> None:
        s = self.session

        @self.buttons.on_click
        def _(event: viser.GuiEvent[Any]) -> None:
            action = self.buttons.value
            if action == "apply":
                self.apply(self.editor.value, client=event.client)
            elif action == "save":
                self.save(self.editor.value, client=event.client)
            elif action == "reload":
                self.reload(client=event.client)
            elif event.client is not None:
                name = s.rules_path.name
                event.client.send_file_download(name, self.editor.value.encode("utf-8"))

        @self.upload_rules.on_upload
        def _(event: viser.GuiEvent[Any]) -> None:
            f = self.upload_rules.value
            self.upload(f.name, f.content, client=event.client)

        @self.upload_scenario.on_upload
        def _(event: viser.GuiEvent[Any]) -> None:
            f = self.upload_scenario.value
            text = self._uploaded_text(f.name, f.content, event.client)
            if text is not None:
                self.load_scenario_text(text, f.name or "<upload>", client=event.client)

        @self.download_scenario.on_click
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                event.client.send_file_download("scenario.yaml", s.scenario_yaml().encode("utf-8"))

        @self.save_test_button.on_click
        def _(event: viser.GuiEvent[Any]) -> None:
            self.save_test(self.test_name.value, client=event.client)

    def close(self) -> None:
        """Stops the background lint (the board is stopping)."""
        self.linter.close()

    # -- rules ------------------------------------------------------------------------------

    def _show_status(self, err: RuleError | None = None) -> None:
        self.status.content = rules_status(self.session.rules, err)

    def _error(
        self, client: viser.ClientHandle | None, title: str, err: RuleError, text: str | None = None
    ) -> None:
        """Notification (short file name, line, column, message) plus the full text below, and
        the failing line of ``text`` (default: the editor's) with its neighbours, numbered."""
        self._show_status(err)
        self.error_view.content = error_excerpt(self.editor.value if text is None else text, err)
        # The rules as they are now have this error: earlier rules errors are stale.
        self.actions.notices.clear_errors("rules")
        self.actions.notices.notify(client, title, short_error(err), error=True, topic="rules")

    def _changed(self, client: viser.ClientHandle | None = None) -> None:
        """New rules run: stale rules errors go, the legend and the margin follow, and the
        lint runs on them in the background (:meth:`_lint_done` shows what it finds)."""
        self.actions.notices.clear_errors("rules")
        self._show_status()
        self.error_view.content = ""
        self._on_rules_changed()
        self.actions.request_frame()
        self.lint_view.content = lint_markdown(None)
        self.linter.submit(self.session.playbook, context=client)

    def _lint_done(self, result: LintResult) -> None:
        """Lists the running rules' lint findings (called on the lint thread).

        Errors are an error notice that stays until the next clean lint; notes alone a
        notice that goes by itself. A clean lint takes stale lint notices away.
        """
        if result.playbook is not self.session.playbook:
            return  # other rules run by now: their own lint follows
        self.lint_view.content = lint_markdown(result.findings)
        notices = self.actions.notices
        notices.clear_errors("lint")
        if not result.findings:
            return
        client = result.context if isinstance(result.context, viser.ClientHandle) else None
        body = "  \n".join(finding_line(f) for f in result.findings[:3])
        if len(result.findings) > 3:
            body += f"  \n… {len(result.findings) - 3} more in the Rules tab"
        notices.notify(
            client,
            f"Lint: {lint_counts(result.findings)}",
            body,
            error=result.errors > 0,
            topic="lint",
        )

    def apply(
        self,
        text: str,
        *,
        client: viser.ClientHandle | None = None,
        source: str = "the editor",
        filename: str | None = None,
    ) -> RuleError | None:
        """Applies ``text``; on error notifies with file:line:col and keeps the last rules."""
        s = self.session
        err = s.apply_rules(text, source=source, filename=filename)
        if err is not None:
            self._error(client, "Rules not applied", err, text)
            return err
        s.note_edit(f"applied rules from {source}", by=None if client is None else client.client_id)
        body = f"{len(s.playbook.roles)} roles"
        if not s.rules.saved:
            body += f"; not saved: {s.rules_path} holds other rules"
        self.actions.notices.notify(client, "Rules applied", body)
        self._changed(client)
        return None

    def save(self, text: str, *, client: viser.ClientHandle | None = None) -> RuleError | None:
        """Applies ``text`` and writes it to the rules file atomically, keeping ``<name>.bak``.

        A file that cannot be written (read-only, a named pipe, a missing folder) is refused
        with the reason; the edited rules then keep running, the editor keeps the text, and
        the notice and the status line say that the file holds other rules.
        """
        s = self.session
        path = s.rules_path
        try:
            err = s.save_rules(text)
        except OSError as exc:
            self.actions.notices.notify(
                client,
                "Rules not saved",
                f"{exc}. Running: your edited rules (applied, not saved); "
                f"{path} still holds the rules it had.",
                error=True,
                topic="rules",
            )
            self._show_status()
            self._on_rules_changed()
            self.actions.request_frame()
            self.lint_view.content = lint_markdown(None)
            self.linter.submit(s.playbook, context=client)
            return RuleError(str(exc))
        if err is not None:
            self._error(client, "Not saved: rules have an error", err, text)
            return err
        s.note_edit(f"saved the rules to {path}", by=None if client is None else client.client_id)
        self.actions.notices.notify(client, "Rules saved", str(path))
        self._changed(client)
        return None

    def upload(
        self, name: str, content: bytes, *, client: viser.ClientHandle | None = None
    ) -> RuleError | None:
        """Rules uploaded by a page: into the editor and applied (the file is not written).

        A scenario or a Sumatra snapshot uploaded here is loaded as a scenario instead (the
        editor keeps its text), and the notice says so.
        """
        text = self._uploaded_text(name, content, client)
        if text is None:
            return RuleError(f"upload {name!r} refused")
        label = name or "<upload>"
        if looks_like_scenario(text, label):
            if self.load_scenario_text(text, label, client=client):
                return None
            return RuleError(f"{label}: a scenario that could not be loaded")
        set_value(self.editor, text)
        return self.apply(text, client=client, source=f"upload {label}", filename=label)

    def _uploaded_text(
        self, name: str, content: bytes, client: viser.ClientHandle | None
    ) -> str | None:
        """The upload's text, or None (and a notice) when it is over ``MAX_UPLOAD``."""
        if len(content) > MAX_UPLOAD:
            self.actions.notices.notify(
                client,
                "Upload refused",
                f"{name or 'the file'} is {len(content):,} bytes; the limit is {MAX_UPLOAD:,}.",
                error=True,
                topic="files",
            )
            return None
        return content.decode("utf-8", errors="replace")

    def poll(self) -> None:
        """Reloads the rules file when it changed, unless the coach has unsaved work.

        Unsaved work: editor text that is not running, or running rules the file does not
        hold (applied, uploaded, or a save that failed). Those are kept, and a notice says
        the file changed.
        """
        s = self.session
        notices = self.actions.notices
        try:
            text = s.rules_file_changed()
        except OSError as exc:
            notices.notify(
                None, "Rules file changed but cannot be read", str(exc), error=True, topic="rules"
            )
            return
        if text is None:
            return
        if self.editor.value != s.rules_text or not s.rules.saved:
            notices.notify(
                None,
                "Rules file changed on disk",
                f"{s.rules_path}: your edits are kept; Apply them or reload the file",
            )
            return
        self._reload(text, None)

    def reload(self, *, client: viser.ClientHandle | None = None) -> None:
        """Replaces the editor text with the rules file and applies it."""
        s = self.session
        if not s.rules.watched and not s.rules_path.exists():
            self.actions.notices.notify(
                client, "Nothing to reload", f"{s.rules_path} does not exist yet: Save writes it"
            )
            return
        try:
            text = s.rules.read()
        except OSError as exc:
            self.actions.notices.notify(
                client, "Rules not reloaded", str(exc), error=True, topic="rules"
            )
            return
        set_value(self.editor, text)
        self._reload(text, client)

    def _reload(self, text: str, client: viser.ClientHandle | None) -> None:
        s = self.session
        err = s.reload_rules(text)
        if err is not None:
            self._error(client, "Rules file has an error", err, text)
            return
        set_value(self.editor, text)
        self.actions.notices.notify(client, "Rules reloaded", str(s.rules_path))
        self._changed(client)

    # -- scenarios and tests ----------------------------------------------------------------

    def load_scenario_text(
        self, text: str, filename: str, *, client: viser.ClientHandle | None = None
    ) -> bool:
        """Loads an uploaded scenario: its first frame on the board, its keyframes to play.

        ``text`` is a scenario file (YAML) or a TIGERs Sumatra snapshot (JSON, read as
        Division A with us yellow, as ``rolecall import-snapshot`` reads it by default). The
        board keeps running its rules, even when the scenario names others (``rules:``); the
        notice says so.
        """
        snapshot = is_snapshot(text)
        try:
            scenario: Scenario = (
                scenario_from_snapshot(text, filename=filename)
                if snapshot
                else parse_scenario(text, filename=filename)
            )
        except RuleError as err:
            what = "Snapshot not loaded" if snapshot else "Scenario not loaded"
            self.actions.notices.notify(client, what, str(err), error=True, topic="files")
            return False
        self.session.load_scenario(scenario, by=None if client is None else client.client_id)
        body = filename
        if snapshot:
            body += (
                f" (a Sumatra snapshot on {scenario.world.field.name}, us yellow; "
                "rolecall import-snapshot --us blue --field division_b reads it otherwise)"
            )
        if scenario.rules is not None:
            body += (
                f"; it names the rules {scenario.rules}: the board keeps running "
                f"{self.session.rules.source} (rolecall serve --scenario FILE runs the "
                "scenario's rules)"
            )
        self.actions.notices.clear_errors("files")
        self.actions.notices.notify(client, "Scenario loaded", body)
        self.actions.request_frame(fit_camera=True)
        return True

    def save_test(self, name: str = "", *, client: viser.ClientHandle | None = None) -> Path | None:
        """Writes the frame the board shows, with its expectations, into the test folder.

        The test pins the roles shown (with the earlier keyframes that make hysteresis hold
        them, when it held them), the task keys and points, and names the rules file it was
        made with (see :meth:`Session.export_test`). ``name`` is a plain file name in the test
        folder (``.yaml`` added when missing); empty picks a new one. A path, ``..``, a drive,
        a hidden name or an existing file is refused with a notice. The page also gets the
        file as a download; the notice gives the absolute path, the ``rolecall check``
        command, and anything the coach must know (held roles, unsaved rules).
        """
        places = self.session.places
        try:
            exported = self.session.export_test(places.tests)
            path = places.save_test(
                exported.text, name, names=numbered(scenario_stem(exported.situation))
            )
        except (OSError, RuleError, NameRefused, ValueError) as exc:
            self.actions.notices.notify(
                client, "Test not saved", str(exc), error=True, topic="files"
            )
            self.test_result.content = last_result("Test not saved", [str(exc)])
            return None
        self.actions.notices.clear_errors("files")
        if client is not None:
            client.send_file_download(path.name, exported.text.encode("utf-8"))
        lines = [f"{path} ({self.check_hint(path, names_rules=exported.rules is not None)})"]
        lines += [f"{h}." for h in exported.held]
        lines += [f"Note: {n}." for n in exported.notes]
        ok = exported.reproduces and exported.passes
        title = "Test saved" if ok else "Test saved, but it does not hold what the board shows"
        self.actions.notices.notify(client, title, "  \n".join(lines), error=not ok, topic="files")
        self.test_result.content = last_result(title, lines)
        return path

    def check_hint(self, test: Path, *, names_rules: bool = False) -> str:
        """How to run ``test`` with ``rolecall check`` against the rules that run now.

        ``names_rules``: the test names its rules file (``rules:``), so no ``--rules`` is needed.
        """
        return check_hint(self.session.rules, test, names_rules=names_rules)


__all__ = ["EDITOR_CSS", "RulesTab", "looks_like_scenario", "short_error"]
