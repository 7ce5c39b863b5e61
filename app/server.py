"""The rolecall web app: a viser server around one :class:`~.session.Session`.

Threading: viser delivers drags to ``async`` callbacks on its event loop; they only store the
latest pointer per dragged thing. One worker thread takes whatever is pending, edits the
session, runs the planners and redraws inside ``server.atomic()``. A drag therefore never
builds a backlog: however fast events arrive, each frame uses the newest pointer.

The panel's tabs get callbacks (:class:`~.widgets.TabActions`) and never import this module.
Tests make an app without the worker (``worker=False``) and drive it frame by frame with
:meth:`App.process`, :meth:`App.work` and :meth:`App.tick`.
"""

from __future__ import annotations

import gc
import math
import signal
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import viser

from ..rules import RuleError, Scenario, Vec, load_playbook, load_scenario, parse_scenario
from ..rules.sources.records import open_source
from . import guard
from .board.history import Frame
from .board.places import Places
from .board.session import Session
from .board.standing import standing_in
from .board.velocity import velocity_from_pointer
from .board.world_edits import Entity, position_of
from .games.live_panel import attach_live
from .games.live_source import LiveOptions
from .games.match_panel import attach_match
from .games.sources import WorldSource, waiting_world
from .guard import Access, is_loopback, new_token, valid_token
from .panel.notices import Notices
from .panel.panels import Panels
from .panel.widgets import TabActions
from .presence import Presence
from .scene.field import FieldScene
from .scene.rulebook_layer import RulebookLayer

RULES_POLL_S = 1.0
PLAYBACK_DT = 1.0 / 30.0


DEFAULT_SCENARIO = "fig6_sequence.yaml"
OPENING_TIME = 5.5
"""Where the default board opens in Fig. 6: our robots on their way, every role line long."""


def default_scenario() -> Scenario:
    """The paper's Fig. 6 sequence shipped in ``rolecall.static`` (package data).

    Read through :mod:`importlib.resources`, so a wheel, an editable and a zipped install all
    work, from any folder.
    """
    data = resources.files("rolecall.static") / "scenarios" / DEFAULT_SCENARIO
    return parse_scenario(data.read_text(encoding="utf-8"), filename=DEFAULT_SCENARIO)


@dataclass
class _PendingDrag:
    pos: Vec
    begin: bool


def field_point(
    pointer: tuple[float, float, float], camera: tuple[float, float, float] | None, z: float
) -> Vec | None:
    """The pointer brought onto the horizontal plane at height ``z``.

    viser reports the pointer on a camera-aligned plane through the grab point; intersecting
    the camera ray through it with the plane ``z`` gives the point on the field (identical for
    a top-down camera). Returns None for non-finite input.
    """
    px, py, pz = pointer
    if not all(math.isfinite(v) for v in (px, py, pz, z)):
        return None
    if camera is not None and all(math.isfinite(v) for v in camera):
        cx, cy, cz = camera
        dz = pz - cz
        if abs(dz) > 1e-9:
            t = (z - cz) / dz
            if 0.0 < t < 1e4:
                return Vec(cx + t * (px - cx), cy + t * (py - cy))
    return Vec(px, py)


class App:
    """A running board: viser server, scene, panel and the frame worker.

    Use :func:`serve` to make one. ``app.board.session`` holds all state.

    Args:
        session: The board's state.
        host: Interface to bind.
        port: TCP port (0 picks a free one).
        worker: Start the frame worker thread; without it nothing happens until the caller
            drives the frames (tests: deterministic, no sleeping).
        token: The token every request must carry (None: none; see :mod:`.guard`).
    """

    def __init__(
        self,
        session: Session,
        *,
        host: str,
        port: int,
        worker: bool = True,
        token: str | None = None,
    ) -> None:
        self.session = session
        self.server = viser.ViserServer(host=host, port=port, label="rolecall", verbose=False)
        self.host = host
        self.port = self.server.get_port()
        self.access = Access(port=self.port, loopback=is_loopback(host), token=token)
        guard.install(self.server, self.access)
        self._pending_lock = threading.Lock()
        self._drags: dict[Entity, _PendingDrag] = {}
        self._drag_by: dict[Entity, int | None] = {}
        self._aims: dict[Entity, _PendingDrag] = {}
        self._aim_by: dict[Entity, int | None] = {}
        self.source: WorldSource | None = None
        """A match log or the live feed the board shows (see :mod:`.sources`), if any."""
        self._grab: dict[tuple[int, Entity], tuple[Vec, float]] = {}
        self._pending_since: float | None = None
        self._fit_camera = False
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._frame_lock = threading.Lock()
        self._last_poll = -math.inf
        self.frame_ms: float | None = None
        self.latency_ms: float | None = None
        self.frames_drawn = 0
        self.notices = Notices(self.server)
        self.scene = FieldScene(
            self.server,
            session.world,
            on_drag=self._on_drag,
            on_velocity_drag=self._on_velocity_drag,
        )
        self.scene.reset_camera([])
        self.rulebook = RulebookLayer(self.server.scene)
        self.panels = Panels(
            self.server.gui,
            session,
            TabActions(
                request_frame=self.request_frame,
                reset_camera=self.reset_camera,
                notices=self.notices,
            ),
        )
        self.scene.on_select = self.panels.board.select
        guard.limit_uploads(self.server, self._upload_refused)

        self.presence = Presence(self.server, session, order=self.panels.top)

        @self.server.on_client_connect
        def _(client: viser.ClientHandle) -> None:
            self.scene.reset_camera([client])
            self.scene.fit_when_known(client)
            self.presence.joined(client)
            # viser runs connect and disconnect callbacks on a thread pool: a page that went
            # while this ran may have been forgotten already, and joined again just now.
            if client.client_id not in self.server.get_clients():
                self.forget_client(client.client_id)

        @self.server.on_client_disconnect
        def _(client: viser.ClientHandle) -> None:
            self.forget_client(client.client_id)

        self._worker: threading.Thread | None = None
        if worker:
            self._worker = threading.Thread(target=self._run, name="rolecall-frames", daemon=True)
            self._worker.start()
        self.request_frame()

    def forget_client(self, client_id: int) -> None:
        """Lets go of everything the board kept for a page that went: its notices, its place
        on the "on this board" line, its camera fit and a drag it left unfinished."""
        self.notices.forget(client_id)
        self.scene.camera.forget(client_id)
        for key in [k for k in list(self._grab) if k[0] == client_id]:
            self._grab.pop(key, None)
        self.presence.left(client_id)  # last: a page shown as gone has left nothing behind

    @property
    def url(self) -> str:
        """The board's address, with its token when it has one."""
        host = "localhost" if self.host in ("0.0.0.0", "::", "") else self.host
        if ":" in host:
            host = f"[{host}]"
        query = f"/?token={self.access.token}" if self.access.token else ""
        return f"http://{host}:{self.port}{query}"

    def _upload_refused(self, client_id: int, name: str, why: str) -> None:
        client = self.server.get_clients().get(client_id)
        if client is not None:
            self.notices.notify(
                client, "Upload refused", f"{name or 'the file'}: {why}.", error=True, topic="files"
            )

    # -- input ------------------------------------------------------------------------------

    async def _on_drag(self, entity: Entity, event: viser.SceneNodeDragEvent[Any]) -> None:
        """Stores the newest target of a drag; never computes a frame itself."""
        if self.panels.board.drag_sets_velocity:  # the Board tab's box: drags aim, as shift does
            await self._on_velocity_drag(entity, event)
            return
        key = (event.client_id, entity)
        try:
            camera = tuple(float(v) for v in event.client.camera.position)
        except Exception:  # camera not yet known
            camera = None
        if event.phase == "start":
            z = float(event.start_position[2])
            grab = field_point(event.start_position, camera, z)  # type: ignore[arg-type]
            pos = position_of(self.session.world, entity)
            if grab is None or pos is None:
                return
            self._grab[key] = (pos - grab, z)
        entry = self._grab.get(key)
        if entry is None:
            return
        offset, z = entry
        p = field_point(event.end_position, camera, z)  # type: ignore[arg-type]
        if event.phase == "end":
            self._grab.pop(key, None)
        if p is None:
            return
        self.push_drag(entity, p + offset, begin=event.phase == "start", by=event.client_id)

    async def _on_velocity_drag(self, entity: Entity, event: viser.SceneNodeDragEvent[Any]) -> None:
        """A shift-drag from a piece: its velocity follows the pointer (see :mod:`.velocity`)."""
        try:
            camera = tuple(float(v) for v in event.client.camera.position)
        except Exception:  # camera not yet known
            camera = None
        center = position_of(self.session.world, entity)
        z = float(event.start_position[2])
        p = field_point(event.end_position, camera, z)  # type: ignore[arg-type]
        if center is None or p is None:
            return
        vel = velocity_from_pointer(entity, center, p)
        if vel is not None:
            self.push_velocity(entity, vel, begin=event.phase == "start", by=event.client_id)

    def push_velocity(
        self, entity: Entity, vel: Vec, *, begin: bool = False, by: int | None = None
    ) -> None:
        """Queues ``entity``'s new velocity for the next frame (newest wins), like a drag."""
        with self._pending_lock:
            old = self._aims.get(entity)
            self._aims[entity] = _PendingDrag(vel, begin or (old is not None and old.begin))
            self._aim_by[entity] = by
            if self._pending_since is None:
                self._pending_since = time.perf_counter()
        self._wake.set()

    def push_drag(
        self, entity: Entity, pos: Vec, *, begin: bool = False, by: int | None = None
    ) -> None:
        """Queues ``entity`` to move to ``pos`` on the next frame (newest wins).

        ``begin`` starts a new undo step; ``by`` is the page dragging.
        """
        with self._pending_lock:
            old = self._drags.get(entity)
            self._drags[entity] = _PendingDrag(pos, begin or (old is not None and old.begin))
            self._drag_by[entity] = by
            if self._pending_since is None:
                self._pending_since = time.perf_counter()
        self._wake.set()

    def request_frame(self, *, fit_camera: bool = False) -> None:
        """Asks the worker for a new frame (after any session edit).

        ``fit_camera`` resets every camera once that frame has drawn the session's field (after
        a division change or a scenario load).
        """
        with self._pending_lock:
            self._fit_camera = self._fit_camera or fit_camera
            if self._pending_since is None:
                self._pending_since = time.perf_counter()
        self._wake.set()

    def wake(self) -> None:
        """Wakes the worker for a round without asking for a frame (a source's request)."""
        self._wake.set()

    def reset_camera(self, client: viser.ClientHandle | None = None) -> None:
        """Top-down over the whole field for ``client`` (None: every page)."""
        self.scene.reset_camera(None if client is None else [client])

    # -- worker -----------------------------------------------------------------------------

    def _run(self) -> None:
        last_tick = time.perf_counter()
        while not self._stop.is_set():
            playing = self.session.playback.playing or (
                self.source is not None and self.source.running
            )
            self._wake.wait(PLAYBACK_DT if playing else 0.25)
            self._wake.clear()
            if self._stop.is_set():
                break
            now = time.perf_counter()
            try:
                self.work(now=now, dt=min(now - last_tick, 0.25) if playing else 0.0)
            except Exception as exc:  # keep the board alive whatever happens
                import traceback

                traceback.print_exc()
                self.notices.notify(None, "Internal error", str(exc), error=True)
            last_tick = now

    def work(self, *, now: float | None = None, dt: float = 0.0) -> Frame | None:
        """One round of the worker: follow the rules file, advance playback ``dt``, draw.

        The rules file is looked at once every ``RULES_POLL_S`` (of ``now``, in
        ``time.perf_counter`` seconds; None looks now). Returns the frame drawn, if any.
        """
        now = time.perf_counter() if now is None else now
        if now - self._last_poll >= RULES_POLL_S:
            self._last_poll = now
            self.panels.rules.poll()
        dirty = self.session.tick(dt) if dt > 0 else False
        if self.source is not None:
            dirty = self.source.advance(dt) or dirty
        return self.process(force=dirty)

    def tick(self, dt: float) -> Frame | None:
        """Advances playback by ``dt`` seconds and draws that frame (tests, no worker)."""
        dirty = self.session.tick(dt)
        if self.source is not None:
            dirty = self.source.advance(dt) or dirty
        return self.process(force=dirty)

    def process(self, *, force: bool = False) -> Frame | None:
        """Applies pending drags, runs the planners and redraws; returns the frame drawn.

        Called by the worker; tests call it directly to draw frames synchronously.
        """
        with self._frame_lock:
            return self._process(force=force)

    def _process(self, *, force: bool) -> Frame | None:
        with self._pending_lock:
            drags, self._drags = self._drags, {}
            drag_by, self._drag_by = self._drag_by, {}
            aims, self._aims = self._aims, {}
            aim_by, self._aim_by = self._aim_by, {}
            since, self._pending_since = self._pending_since, None
            fit_camera, self._fit_camera = self._fit_camera, False
        timeline = self.panels.timeline
        if not drags and not aims and since is None and not force:
            if timeline.stale:  # the frames stopped: draw what was skipped
                with self.server.atomic():
                    timeline.redraw()
            return None
        t0 = time.perf_counter()
        s = self.session
        for entity, d in drags.items():
            by = drag_by.get(entity)
            if d.begin:
                s.checkpoint(
                    by=by, label=f"moved {'the ball' if entity.kind == 'ball' else entity.label}"
                )
            s.move(entity, d.pos, record=False, by=by)
        for entity, d in aims.items():
            by = aim_by.get(entity)
            if d.begin:
                s.checkpoint(by=by, label=f"set the velocity of {entity.title}")
            s.set_velocity(entity, d.pos, record=False, by=by)
        frame = s.step()
        colors = self.role_colors()
        view = s.view_teams
        # Judged once a round, for the board's red rings and the read-out's lines alike.
        standing = standing_in(frame, view)
        with self.server.atomic():
            self.scene.ghosts.method = self.panels.compare_method  # Compare with
            self.scene.update(frame, view=view, role_colors=colors)
            self.rulebook.update(
                frame,
                view=view,
                role_colors=colors,
                zones=bool(self.panels.board.show_zones.value),
                standing=standing,
            )
            self.panels.update(frame)
            t1 = time.perf_counter()
            self.frame_ms = (t1 - t0) * 1000.0
            self.latency_ms = (t1 - since) * 1000.0 if since is not None else None
            self.panels.show_status(
                frame,
                role_colors=colors,
                frame_ms=self.frame_ms,
                latency_ms=self.latency_ms,
                view=view,
                standing=standing,
            )
            if fit_camera:
                self.scene.reset_camera()
            self.presence.announce_edits()
        self.frames_drawn += 1
        return frame

    def set_view(self, mode: str) -> None:
        """Which team's analyzer is drawn: ``ours``, ``theirs`` or ``both``."""
        self.session.set_view(mode)
        self.request_frame()

    def role_colors(self) -> dict[str, str]:
        return {name: role.color for name, role in self.session.playbook.roles.items()}

    # -- lifecycle --------------------------------------------------------------------------

    def wait_frame(self, count: int, timeout: float = 10.0) -> bool:
        """Blocks until at least ``count`` frames were drawn (for tests with the worker)."""
        deadline = time.monotonic() + timeout
        while self.frames_drawn < count and time.monotonic() < deadline:
            time.sleep(0.01)
        return self.frames_drawn >= count

    def stop(self) -> None:
        """Stops the worker and the server."""
        self._stop.set()
        self._wake.set()
        if self._worker is not None:
            self._worker.join(timeout=5.0)
        if self.source is not None:
            self.source.close()
        self.panels.rules.close()
        self.server.stop()


def scenario_rules(scenario: Scenario) -> Path | None:
    """The rules file ``scenario`` names (``rules:``, relative to it), or None.

    Raises:
        RuleError: The named file cannot be read, located at the scenario's ``rules:`` key.
    """
    path = scenario.rules_path
    if path is not None and not path.is_file():
        raise RuleError(
            f"rules: {scenario.rules!r} names {path}, which is not a file "
            "(give --rules FILE to run other rules)",
            scenario.rules_loc,
        )
    return path


def build_session(
    rules: Path | None = None,
    scenario: Path | None = None,
    tests: Path | None = None,
    *,
    waiting: bool = False,
) -> Session:
    """The session for ``rules``, ``scenario`` and the test folder ``tests``.

    Defaults: the scenario's own rules (its ``rules:`` key, relative to it) or else the
    shipped playbook (saved to ``./playbook.yaml``), the paper's Fig. 6 sequence,
    ``./scenarios``. ``waiting``: an empty field instead of a scenario, for a match log or the
    live feed to fill. ``session.rules.origin`` says where the rules came from. Nothing is
    written or created here.

    Raises:
        RuleError: A rules or scenario file is missing or broken (``file:line:col: message``).
    """
    if waiting:
        playbook = load_playbook(rules)
        places = Places.of(rules, tests)
        return Session(waiting_world(), playbook=playbook, rules_path=rules, places=places)
    scen = load_scenario(scenario) if scenario is not None else default_scenario()
    origin = "--rules"
    if rules is None and scenario is not None:
        rules = scenario_rules(scen)
        origin = f"named by {scenario}'s rules: key"
    playbook = load_playbook(rules)
    places = Places.of(rules, tests)
    session = Session(
        scen.world,
        playbook=playbook,
        rules_path=rules,
        places=places,
        scenario=scen,
    )
    if rules is not None:
        session.rules.origin = origin
    if scenario is None:
        # Fig. 6's keyframes show robots on their targets (no lines to read): open mid-move.
        session.seek(OPENING_TIME)
    return session


def settle_heap() -> None:
    """Sets what the board has loaded to last (imports, rules, a log's index) aside from the
    garbage collector: collected once, then frozen (:func:`gc.freeze`).

    The collector's oldest generation walks every object the process holds, a 60-90 ms pause
    with the board and a match loaded: four or five frames late at 60 Hz, every half minute
    of play. Frozen, it walks only what came after (the timeline, the frames on show); frozen
    objects are still freed when nothing refers to them, only cycles among them are not, and
    the board made them once. For the long-running board (``rolecall serve``); a process that
    goes on to other work after a board (a test, the playback bench) lets go with
    :func:`gc.unfreeze`.
    """
    gc.collect()
    gc.freeze()


def serve(
    *,
    rules: Path | None = None,
    scenario: Path | None = None,
    tests: Path | None = None,
    host: str = "127.0.0.1",
    port: int = 8080,
    token: str | None = None,
    block: bool = True,
    worker: bool = True,
    log: Path | None = None,
    match: dict[str, Any] | None = None,
    live: LiveOptions | None = None,
) -> App:
    """Starts the board and prints its URL.

    A broken rules or scenario file raises :class:`RuleError` before anything is served.
    Temporary files a killed board left where this one writes are removed first.

    Args:
        rules: Playbook file (default: the shipped playbook; *Save* writes ./playbook.yaml).
        scenario: Scenario or sequence file (default: the paper's Fig. 6 sequence).
        tests: The folder *Save as test* writes into (default ./scenarios, made when needed).
        host: Interface to bind. Anything but loopback requires a token.
        port: TCP port (0 picks a free one).
        token: The token pages must bring (``?token=``); default: none on loopback, a new
            random one per start elsewhere.
        block: Serve until Ctrl-C or SIGTERM (:func:`serve_until_signalled`; the main thread
            only); False returns the running app (``app.stop()``).
        worker: Run the frame worker (tests pass False and draw frames themselves).
        log: An SSL game log to show (``serve --log``): indexed while the board serves.
        match: Options of the log's :class:`~.match_source.MatchPlayer` (``us``, ``source``,
            ``rate``, ``lead_in``, ``at``).
        live: Listen to SSL-Vision and the game controller (``serve --live``).

    Returns:
        The running :class:`App`.

    Raises:
        LogFormatError: ``log`` is not an SSL game log.
        ValueError: Both ``log`` and ``live``, or ``block`` off the main thread.
        OSError: The board's port, or a socket of the live feed, cannot be bound.
    """
    if log is not None and live is not None:
        raise ValueError("show a match log or the live game, not both")
    if block and threading.current_thread() is not threading.main_thread():
        raise ValueError("serve(block=True) runs on the main thread: Ctrl-C and SIGTERM stop it")
    if log is not None:
        open_source(log).close()  # not a log: say so now, before serving
    session = build_session(rules, scenario, tests, waiting=log is not None or live is not None)
    removed = session.places.clean()
    if removed:
        names = ", ".join(str(p) for p in removed[:3]) + (" ..." if len(removed) > 3 else "")
        print(f"removed {len(removed)} temporary files a killed board left: {names}", flush=True)
    loopback = is_loopback(host)
    if token is not None:
        valid_token(token)
    elif not loopback:
        token = new_token()
    app = App(session, host=host, port=port, worker=worker, token=token)
    try:
        if log is not None:
            attach_match(app, log, **(match or {}))
        elif live is not None:
            attach_live(app, live)
    except BaseException:
        app.stop()
        raise

    def announce() -> None:
        print(f"rolecall board at {app.url}", flush=True)
        print(f"rules: {session.rules.describe()}", flush=True)
        if not loopback:
            print(
                f"warning: serving on {host}: anyone who has this URL can edit the board and "
                f"save the rules to {session.places.rules_file} and tests into "
                f"{session.places.tests}. Share it only with your team.",
                file=sys.stderr,
                flush=True,
            )

    if not block:
        announce()
        return app

    def ready() -> None:  # the URL only once Ctrl-C and SIGTERM stop the board cleanly
        announce()
        settle_heap()

    try:
        serve_until_signalled(ready)
    finally:
        app.stop()
    return app


STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)
"""What stops a blocking :func:`serve`: Ctrl-C, and ``kill``/a service manager's stop."""


def serve_until_signalled(ready: Callable[[], None]) -> None:
    """Calls ``ready``, then blocks until Ctrl-C or SIGTERM arrives.

    The signals only set a flag here; they raise nothing. A ``KeyboardInterrupt`` raised
    where Python happens to be when Ctrl-C lands is lost when that place is a finalizer
    (``__del__``, a weakref callback, run by the collector): Python prints "Exception
    ignored" and goes on, and a board that waited for the exception would serve on. The
    collector runs whenever it likes, and :func:`settle_heap` runs it on purpose just as the
    board comes up, which is when a script's first Ctrl-C comes. The previous handlers are
    back when this returns.

    Args:
        ready: Called once the handlers are in place (the board prints its URL and settles
            its heap): a signal while it runs is kept and ends the wait when it returns.

    Raises:
        ValueError: Not called on the main thread (only it receives signals).
    """
    stop = threading.Event()

    def handler(_signum: int, _frame: object) -> None:
        stop.set()

    previous = {s: signal.signal(s, handler) for s in STOP_SIGNALS}
    try:
        ready()
        while not stop.wait(0.25):  # a timed wait: the flag is looked at four times a second
            pass
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
