"""The *Match* panel of ``rolecall serve --log``: time slider, play, referee commands, us, cuts.

It sits above the tabs (always on screen while the match plays) and drives a
:class:`~.match_source.MatchPlayer` through its requests; the player calls
:meth:`MatchPanel.refresh` after every round of the frame worker. Cuts are written into the
board's test folder only, under a plain file name (:class:`~.places.Places`), as
*Save as test* writes.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import viser

from ...rules.review.logs import format_time
from ...rules.sources.referee import command_for
from ...rules.sources.trackers import tracker_line
from ..board.places import NameRefused, Places, numbered, safe_file_name
from ..board.rules_file import check_hint
from ..board.session import Session
from ..panel.excerpt import last_result
from ..panel.widgets import Follower, TabActions, set_value
from .match_source import (
    COMMAND_KINDS,
    MAX_STRETCH,
    SPEEDS,
    Cut,
    MatchPlayer,
    of_kind,
    stage_text,
)

PANEL_ORDER = 0.5
"""Above the tabs (viser orders by a counter from 1), below the pages line (0)."""
NO_COMMAND = "–"


def speed_label(v: float) -> str:
    return f"{v:g}×"


def us_options(names: dict[str, str]) -> tuple[str, ...]:
    """``yellow: Yellowstone`` per colour (the colour alone without a name)."""
    return tuple(f"{c}: {names[c]}" if names.get(c) else c for c in ("yellow", "blue"))


def save_in_test_folder(places: Places, name: str, fallback: str, text: str) -> Path:
    """Writes ``text`` as the new test file ``name`` (or ``fallback``, ``<stem>_2``, ... when
    empty) through :meth:`Places.save_test`; returns the true path written.

    Raises:
        NameRefused: ``name`` is not a plain ``.yaml`` file name.
        FileExistsError: Something (a file, a symlink) has the name given.
        OSError: The test folder cannot be made or written.
    """
    stem = Path(safe_file_name(fallback)).stem
    return places.save_test(text, name, names=numbered(stem, first=2, bare=True))


def match_status(player: MatchPlayer) -> str:
    """The panel's read-out (markdown): time, command, stage, score, our side, what-if."""
    name = player.path.name
    if player.status == "indexing":
        return f"Indexing **{name}**: {player.progress:.0%} (the board plays it when done)"
    if player.status == "failed":
        return f"**{name}** could not be opened: {player.error}"
    lines = [f"**{format_time(player.time)}** of {format_time(player.duration)} · `{name}`"]
    ref = player.referee()
    i = player.current_command()
    if i is not None:
        c = player.commands[i]
        lines.append(
            f"`{command_for(c.command, player.color)}` since {format_time(c.t)}"
            f" · {stage_text(c.stage)}"
        )
    names = player.team_names()
    us_name = names.get(player.color) or player.color
    other = "blue" if player.color == "yellow" else "yellow"
    if ref is not None:
        us_t, them_t = ref.team(player.color), ref.team(other)
        score = f"{us_name} {us_t.score} : {them_t.score} {names.get(other) or other}"
        cards = [
            f"{n} yellow card{'s' if k > 1 else ''} running for {who}"
            for who, k in (("us", us_t.active_yellow_cards), ("them", them_t.active_yellow_cards))
            for n in [str(k)]
            if k
        ]
        lines.append(" · ".join([score, *cards]))
    side = "+x" if player.defends_positive() else "−x"
    lines.append(
        f"Us: **{us_name}** ({player.color}), defending vision's {side} goal: drawn on the left"
    )
    log = player.log
    if log is not None and log.tracker is not None:
        lines.append(f"Positions from tracker **{tracker_line(log.tracker, log.index.trackers)}**")
    if player.what_if:
        lines.append("**What-if**: the board shows your edit; *play* or a jump returns to the log")
    elif player.playing:
        lines.append(f"Playing at {speed_label(player.speed)}")
    if player.error:
        lines.append(f"⚠ {player.error}")
    return "  \n".join(lines)


def summary_markdown(player: MatchPlayer) -> str:
    """The summary's read-out (markdown): the report's key numbers, or how far it is."""
    if player.summary_status == "waiting":
        return "Summary: after indexing."
    if player.summary_status == "running":
        return f"Summarising the match: {player.summary_progress:.0%}"
    if player.summary_status == "failed":
        return f"Summary failed: {player.summary_error}"
    r = player.summary
    assert r is not None
    sw, b, unit = r["switches"], r["bottleneck"], r["cost_unit"]
    top = ", ".join(f"{k} {v:.0f} s" for k, v in list(r["situations"].items())[:3])
    lines = [
        f"Role switches **{sw['per_minute']:.1f}**/min (without hysteresis "
        f"{sw['per_minute_no_hysteresis']:.1f})",
        f"Bottleneck mean **{b['mean']:.2f} {unit}**, largest {b['max']:.2f} {unit}",
        f"Most time in: {top}",
        f"{len(r['moments'])} moments worth a look (below; `rolecall report` writes the page)",
    ]
    comp = r.get("comparison")
    if comp:
        best = min(comp["methods"], key=lambda m: comp["summary"][m]["bottleneck_mean"])
        lines.append(f"Least mean bottleneck of the methods compared: {best}")
    return "  \n".join(lines)


def moment_options(player: MatchPlayer) -> tuple[str, ...]:
    """One option per moment of the summary: ``0:56.00 largest bottleneck: longest trip 7 m``."""
    r = player.summary
    if r is None:
        return (NO_COMMAND,)
    return (NO_COMMAND, *(moment_text(m) for m in r["moments"] if m["cut"]))


def moment_text(m: dict[str, Any]) -> str:
    return f"{format_time(m['t'])} {m['kind']}: {m['what']}"[:90]


class MatchPanel:
    """The *Match* folder (see the module's text).

    Args:
        gui: The server's GUI.
        session: The board's state.
        player: The match.
        actions: Callbacks into the app.
    """

    def __init__(
        self, gui: viser.GuiApi, session: Session, player: MatchPlayer, actions: TabActions
    ) -> None:
        self.session = session
        self.player = player
        self.actions = actions
        self.folder = gui.add_folder("Match", order=PANEL_ORDER)
        with self.folder:
            self.status = gui.add_markdown(match_status(player))
            self.progress = gui.add_progress_bar(0.0, animated=True)
            self.time = gui.add_slider(
                "Match time (s)", min=0.0, max=1.0, step=0.1, initial_value=0.0, disabled=True
            )
            self.transport = gui.add_button_group(
                "Match", ("◀ command", "play", "pause", "command ▶")
            )
            self.kind = gui.add_dropdown(
                "Commands",
                tuple(COMMAND_KINDS),
                initial_value="all",
                hint="which referee commands ◀ and ▶ and the list below go to",
            )
            self.command = gui.add_dropdown("Jump to", (NO_COMMAND,), disabled=True)
            self.speed = gui.add_dropdown(
                "Speed", tuple(speed_label(v) for v in SPEEDS), initial_value=speed_label(1.0)
            )
            self.us = gui.add_dropdown(
                "Us",
                us_options({}),
                initial_value="yellow",
                disabled=True,
                hint="our team: the board is seen from its side",
            )
            with gui.add_folder("Summary", expand_by_default=True):
                self.summary = gui.add_markdown(summary_markdown(player))
                self.summary_progress = gui.add_progress_bar(0.0, animated=True)
                self.moment = gui.add_dropdown(
                    "Moment",
                    (NO_COMMAND,),
                    disabled=True,
                    hint="the moments worth a look: picking one jumps the match there",
                )
            with gui.add_folder("Cut a test", expand_by_default=False):
                self.cut_name = gui.add_text(
                    "Cut name", "", hint="a file name in the test folder; empty: a new name"
                )
                self.cut_length = gui.add_number(
                    "Stretch (s)",
                    4.0,
                    min=0.5,
                    max=MAX_STRETCH,
                    step=0.5,
                    hint="a stretch starts at the time shown",
                )
                self.cut_expect = gui.add_checkbox("With expect: (a test)", initial_value=True)
                self.cut = gui.add_button_group("Cut", ("moment", "stretch"))
                gui.add_markdown(f"Cuts are saved in `{session.places.tests}`.")
                self.cut_result = gui.add_markdown("")  # the last cut, until the next
        self._follow = Follower(self.time)
        self._follow_command = Follower(self.command)
        self._follow_us = Follower(self.us)
        self._summary_shown: object = None
        self._options: tuple[str, ...] = ()
        self._options_key: tuple[str, str, int] | None = None
        self._failed_shown = False
        self._bind()
        player.observers.append(self.refresh)

    def _bind(self) -> None:
        p = self.player

        @self.time.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                p.seek(float(self.time.value))

        @self.transport.on_click
        def _(event: viser.GuiEvent[Any]) -> None:
            self.transport_action(self.transport.value, client=event.client)

        @self.kind.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                self.refresh()

        @self.command.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                self.jump_to(self.command.value)

        @self.moment.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                self.jump_to_moment(self.moment.value)

        @self.speed.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                p.set_speed(float(self.speed.value.rstrip("×")))

        @self.us.on_update
        def _(event: viser.GuiEvent[Any]) -> None:
            if event.client is not None:
                p.set_us(self.us.value.split(":")[0])

        @self.cut.on_click
        def _(event: viser.GuiEvent[Any]) -> None:
            self.save_cut(
                stretch=self.cut.value == "stretch",
                name=self.cut_name.value,
                client=event.client,
            )

    # -- actions (the callbacks above; tests call them directly) -----------------------------

    def transport_action(self, action: str, *, client: viser.ClientHandle | None = None) -> None:
        """``play``, ``pause``, ``◀ command`` or ``command ▶`` (of the kind picked)."""
        p = self.player
        if action == "play":
            p.play()
        elif action == "pause":
            p.pause()
        elif action in ("◀ command", "command ▶"):
            step = 1 if action == "command ▶" else -1
            if p.jump_command(step, self.kind.value) is None:
                which = "next" if step > 0 else "previous"
                kind = "command" if self.kind.value == "all" else self.kind.value
                self.actions.notices.notify(client, "Match", f"No {which} {kind} in the log.")
        else:
            raise ValueError(f"unknown match action {action!r}")

    def jump_to(self, option: str) -> None:
        """Seeks to the command an option of the list names (``12:31.50 direct_free_them``)."""
        if option == NO_COMMAND:
            return
        for c in self.player.commands:
            if self.player.command_text(c) == option:
                self.player.seek(c.t)
                return

    def jump_to_moment(self, option: str) -> float | None:
        """Seeks to the summary's moment an option names; its time, or None."""
        r = self.player.summary
        if option == NO_COMMAND or r is None:
            return None
        for m in r["moments"]:
            if moment_text(m) == option:
                self.player.seek(m["t"])
                return float(m["t"])
        return None

    def save_cut(
        self, *, stretch: bool, name: str = "", client: viser.ClientHandle | None = None
    ) -> Path | None:
        """Cuts the moment shown (or the stretch from it) into the test folder; the page also
        gets the file. The expectations are the running rules', for the analyzer shown."""
        p, s = self.player, self.session
        team = "them" if s.view == "theirs" else "us"
        try:
            to = p.time + float(self.cut_length.value) if stretch else None
            cut: Cut = p.cut(
                at=p.time,
                to=to,
                playbook=s.playbook if self.cut_expect.value else None,
                team=team,
            )
            path = save_in_test_folder(s.places, name, cut.name, cut.text)
        except (OSError, ValueError, NameRefused) as exc:
            self.actions.notices.notify(
                client, "Cut not saved", str(exc), error=True, topic="files"
            )
            self.cut_result.content = last_result("Cut not saved", [str(exc)])
            return None
        self.actions.notices.clear_errors("files")
        if client is not None:
            client.send_file_download(path.name, cut.text.encode("utf-8"))
        what = "stretch" if stretch else "moment"
        hint = (
            check_hint(s.rules, path)
            if self.cut_expect.value
            else "a scenario without expect: (load it with --scenario)"
        )
        self.actions.notices.notify(client, f"Cut the {what}", f"{path} ({hint})")
        self.cut_result.content = last_result(f"Cut the {what}", [f"{path} ({hint})"])
        return path

    # -- per round ---------------------------------------------------------------------------

    def command_options(self) -> tuple[str, ...]:
        """The list's options: the commands of the kind picked, from our side."""
        p = self.player
        key = (self.kind.value, p.color, len(p.commands))
        if key == self._options_key:
            return self._options
        shown = [
            p.command_text(c)
            for c in p.commands
            if of_kind(command_for(c.command, p.color), self.kind.value)
        ]
        self._options_key = key
        self._options = (NO_COMMAND, *shown)
        return self._options

    def refresh_summary(self) -> None:
        """The summary's read-out, progress and moments, as far as the player has them."""
        p = self.player
        key = (p.summary_status, round(p.summary_progress, 2), id(p.summary))
        if key == self._summary_shown:
            return
        self._summary_shown = key
        self.summary.content = summary_markdown(p)
        running = p.summary_status == "running"
        if self.summary_progress.visible != running:
            self.summary_progress.visible = running
        if running:
            set_value(self.summary_progress, round(100 * p.summary_progress, 1))
        options = moment_options(p)
        if tuple(self.moment.options) != options:
            self.moment.options = options
            self.moment.disabled = len(options) <= 1

    def refresh(self) -> None:
        """Follows the player: progress, read-out, slider, lists (the worker, every round)."""
        p = self.player
        self.status.content = match_status(p)
        self.refresh_summary()
        if p.status == "indexing":
            set_value(self.progress, round(100 * p.progress, 1))
            return
        if self.progress.visible:
            self.progress.visible = False
        if p.status == "failed":
            if not self._failed_shown:
                self._failed_shown = True
                self.actions.notices.notify(
                    None, "Log not opened", p.error or "", error=True, topic="match"
                )
            return
        duration = max(round(p.duration, 1), 0.1)
        if self.time.max != duration:
            self.time.max = duration
            self.time.disabled = False
            self.command.disabled = False
            self.us.disabled = False
        self._follow.show(self.time, min(round(p.time, 1), duration))
        options = self.command_options()
        if tuple(self.command.options) != options:
            self.command.options = options  # viser may reset the value: follow it afresh
            self._follow_command = Follower(self.command)
        i = p.current_command()
        current = NO_COMMAND
        if i is not None:
            text = p.command_text(p.commands[i])
            current = text if text in options else NO_COMMAND
        self._follow_command.show(self.command, current)
        names = us_options(p.team_names())
        if tuple(self.us.options) != names:
            self.us.options = names
            self._follow_us = Follower(self.us)
        self._follow_us.show(self.us, names[0] if p.color == "yellow" else names[1])
        set_speed = speed_label(p.speed)
        if self.speed.value != set_speed and p.speed in SPEEDS:
            set_value(self.speed, set_speed)


def attach_match(app: Any, path: str | Path, **options: Any) -> MatchPlayer:
    """Shows the log at ``path`` on ``app``'s board: the player, its panel, indexing started.

    ``options`` go to :class:`MatchPlayer` (``us``, ``source``, ``tracker``, ``rate``,
    ``lead_in``, ``at``).
    """
    player = MatchPlayer(
        app.session, path, request_frame=app.request_frame, wake=app.wake, **options
    )
    actions = TabActions(
        request_frame=app.request_frame, reset_camera=app.reset_camera, notices=app.notices
    )
    app.match_panel = MatchPanel(app.server.gui, app.session, player, actions)
    app.source = player
    player.start()
    return player


__all__ = [
    "MatchPanel",
    "attach_match",
    "match_status",
    "moment_options",
    "save_in_test_folder",
    "summary_markdown",
    "us_options",
]
