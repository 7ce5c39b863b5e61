"""The rolecall web app: a viser server around one :class:`~app.session.Session`.

Threading: viser delivers drags to ``async`` callbacks on its event loop; they only store the
latest pointer per dragged thing. One worker thread takes whatever is pending, edits the
session, runs the planners and redraws inside ``server.atomic()``. A drag therefore never
builds a backlog: however fast events arrive, each frame uses the newest pointer.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import viser

from ..rules import (
    RuleError,
    Scenario,
    Vec,
    atomic_write,
    default_playbook_text,
    load_playbook,
    load_scenario,
    parse_scenario,
)
from .panels import Panels, role_legend, rules_status, set_value
from .scene import FieldScene
from .session import Entity, Frame, Session, position_of, unique_test_path

RULES_POLL_S = 1.0
PLAYBACK_DT = 1.0 / 30.0


DEFAULT_SCENARIO = "fig6_sequence.yaml"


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
    """A running board: viser server, scene, panels and the frame worker.

    Use :func:`serve` to make one. ``app.session`` holds all state.
    """

    def __init__(self, session: Session, *, host: str, port: int) -> None:
        self.session = session
        self.server = viser.ViserServer(host=host, port=port, label="rolecall", verbose=False)
        self.host = host
        self.port = self.server.get_port()
        self._pending_lock = threading.Lock()
        self._drags: dict[Entity, _PendingDrag] = {}
        self._grab: dict[tuple[int, Entity], tuple[Vec, float]] = {}
        self._pending_since: float | None = None
        self._fit_camera = False
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._frame_lock = threading.Lock()
        self.frame_ms: float | None = None
        self.latency_ms: float | None = None
        self.frames_drawn = 0
        self.scene = FieldScene(self.server, session.world, on_drag=self._on_drag)
        self.scene.reset_camera([])
        self.panels = Panels(self)
        self.scene.on_select = self.panels.select

        @self.server.on_client_connect
        def _(client: viser.ClientHandle) -> None:
            self.scene.reset_camera([client])
            self.scene.fit_when_known(client)

        self._worker = threading.Thread(target=self._run, name="rolecall-frames", daemon=True)
        self._worker.start()
        self.request_frame()

    @property
    def url(self) -> str:
        host = "localhost" if self.host in ("0.0.0.0", "::") else self.host
        return f"http://{host}:{self.port}"

    # -- input ------------------------------------------------------------------------------

    async def _on_drag(self, entity: Entity, event: viser.SceneNodeDragEvent[Any]) -> None:
        """Stores the newest target of a drag; never computes a frame itself."""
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
        self.push_drag(entity, p + offset, begin=event.phase == "start")

    def push_drag(self, entity: Entity, pos: Vec, *, begin: bool = False) -> None:
        """Queues ``entity`` to move to ``pos`` on the next frame (newest wins)."""
        with self._pending_lock:
            old = self._drags.get(entity)
            self._drags[entity] = _PendingDrag(pos, begin or (old is not None and old.begin))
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

    # -- worker -----------------------------------------------------------------------------

    def _run(self) -> None:
        last_tick = time.perf_counter()
        last_poll = 0.0
        while not self._stop.is_set():
            playing = self.session.playback.playing
            self._wake.wait(PLAYBACK_DT if playing else 0.25)
            self._wake.clear()
            if self._stop.is_set():
                break
            now = time.perf_counter()
            try:
                if now - last_poll >= RULES_POLL_S:
                    last_poll = now
                    self._poll_rules()
                dirty = False
                if playing:
                    dirty = self.session.tick(min(now - last_tick, 0.25))
                last_tick = now
                self.process(force=dirty)
            except Exception as exc:  # keep the board alive whatever happens
                import traceback

                traceback.print_exc()
                self.notify(None, "Internal error", str(exc), error=True)

    def process(self, *, force: bool = False) -> Frame | None:
        """Applies pending drags, runs the planners and redraws; returns the frame drawn.

        Called by the worker; tests may call it directly to process synchronously.
        """
        with self._frame_lock:
            return self._process(force=force)

    def _process(self, *, force: bool) -> Frame | None:
        with self._pending_lock:
            drags, self._drags = self._drags, {}
            since, self._pending_since = self._pending_since, None
            fit_camera, self._fit_camera = self._fit_camera, False
        if not drags and since is None and not force:
            if self.panels.timeline_stale:  # the frames stopped: draw what was skipped
                with self.server.atomic():
                    self.panels.update_timeline()
            return None
        t0 = time.perf_counter()
        s = self.session
        for entity, d in drags.items():
            if d.begin:
                s.checkpoint()
            s.move(entity, d.pos, record=False)
        frame = s.step()
        colors = self.role_colors()
        with self.server.atomic():
            self.scene.update(frame, view=s.view_teams, role_colors=colors)
            self.panels.update(frame)
            t1 = time.perf_counter()
            self.frame_ms = (t1 - t0) * 1000.0
            self.latency_ms = (t1 - since) * 1000.0 if since is not None else None
            self.panels.show_status(
                frame, role_colors=colors, frame_ms=self.frame_ms, latency_ms=self.latency_ms
            )
            if fit_camera:
                self.scene.reset_camera()
        self.frames_drawn += 1
        return frame

    def set_view(self, mode: str) -> None:
        """Which team's analyzer is drawn: ``ours``, ``theirs`` or ``both``."""
        self.session.set_view(mode)
        set_value(self.panels.view, mode)
        self.request_frame()

    def role_colors(self) -> dict[str, str]:
        return {name: role.color for name, role in self.session.playbook.roles.items()}

    # -- rules, files -----------------------------------------------------------------------

    def notify(
        self, client: viser.ClientHandle | None, title: str, body: str, *, error: bool = False
    ) -> None:
        """Shows a notification to ``client`` (or every client)."""
        clients = [client] if client is not None else list(self.server.get_clients().values())
        for c in clients:
            c.add_notification(
                title,
                body,
                color="red" if error else "green",
                auto_close_seconds=None if error else 4.0,
            )

    def _rules_error(self, client: viser.ClientHandle | None, title: str, err: RuleError) -> None:
        """Notification (short file name, line, column, message) plus the full text in the panel."""
        loc = err.location
        short = (
            str(err)
            if loc is None
            else f"{Path(loc.file).name}:{loc.line}:{loc.column}: {err.message}"
        )
        self.panels.rules_status.content = rules_status(self.session.playbook, err)
        self.notify(client, title, short, error=True)

    def _rules_changed(self) -> None:
        self.panels.rules_status.content = rules_status(self.session.playbook, None)
        self.panels.legend.content = role_legend(self.session.playbook.roles)
        set_value(self.panels.margin, round(self.session.margin, 2))

    def apply_rules(
        self, text: str, *, client: viser.ClientHandle | None = None, filename: str | None = None
    ) -> RuleError | None:
        """Applies editor text; on error notifies with file:line:col and keeps the last rules.

        ``filename`` names uploaded rules: the watched file is no longer watched.
        """
        watched = self.session.rules_path
        err = self.session.apply_rules(text, filename=filename)
        if err is not None:
            self._rules_error(client, "Rules not applied", err)
            return err
        self._rules_changed()
        body = f"{len(self.session.playbook.roles)} roles"
        if watched is not None and self.session.rules_path is None:
            body += f"; {watched} is no longer watched (Save writes these rules)"
        self.notify(client, "Rules applied", body)
        self.request_frame()
        return None

    def save_rules(
        self, text: str, path: Path, *, client: viser.ClientHandle | None = None
    ) -> RuleError | None:
        """Saves valid rules to ``path`` atomically, keeping ``<name>.bak``."""
        try:
            err = self.session.save_rules(text, path)
        except OSError as exc:
            self.notify(client, "Not saved", f"{path}: {exc}", error=True)
            return RuleError(str(exc))
        if err is not None:
            self._rules_error(client, "Not saved: rules have an error", err)
            return err
        self._rules_changed()
        self.notify(client, "Rules saved", str(path))
        self.request_frame()
        return None

    def _poll_rules(self) -> None:
        """Reloads the watched rules file when it changed, unless the coach has unsaved edits."""
        s, path = self.session, self.session.rules_path
        try:
            text = s.rules_file_changed()
        except OSError as exc:
            self.notify(None, "Rules file changed but cannot be read", str(exc), error=True)
            return
        if text is None or path is None:
            return
        if self.panels.editor.value != s.rules_text:
            self.notify(
                None,
                "Rules file changed on disk",
                f"{path}: your edits are kept; Apply them or reload the file",
            )
            return
        self._reload(text, path, None)

    def reload_rules(self, *, client: viser.ClientHandle | None = None) -> None:
        """Replaces the editor text with the watched rules file and applies it."""
        path = self.session.rules_path
        if path is None:
            self.notify(client, "Nothing to reload", "the running rules are not from a file")
            return
        try:
            text = self.session.read_rules_file(path)
        except OSError as exc:
            self.notify(client, "Rules not reloaded", str(exc), error=True)
            return
        set_value(self.panels.editor, text)
        self._reload(text, path, client)

    def _reload(self, text: str, path: Path, client: viser.ClientHandle | None) -> None:
        err = self.session.apply_rules(text, filename=str(path))
        if err is not None:
            self._rules_error(client, "Rules file has an error", err)
            return
        set_value(self.panels.editor, text)
        self._rules_changed()
        self.notify(client, "Rules reloaded", str(path))
        self.request_frame()

    def load_scenario_text(
        self, text: str, filename: str, *, client: viser.ClientHandle | None = None
    ) -> bool:
        try:
            scenario = parse_scenario(text, filename=filename)
        except RuleError as err:
            self.notify(client, "Scenario not loaded", str(err), error=True)
            return False
        s = self.session
        s.load_scenario(scenario)
        self.panels.time.max = max(s.duration, 0.1)
        self.panels.time.disabled = not s.has_sequence
        self.notify(client, "Scenario loaded", filename)
        self.request_frame(fit_camera=True)
        return True

    def save_test(self, folder: Path, *, client: viser.ClientHandle | None = None) -> Path | None:
        """Writes the current world with its expectations into ``folder`` and offers a download."""
        try:
            text, exp = self.session.export_test()
            folder.mkdir(parents=True, exist_ok=True)
            path = unique_test_path(folder, exp["situation"])
            atomic_write(path, text)
        except (OSError, RuleError) as exc:
            self.notify(client, "Test not saved", str(exc), error=True)
            return None
        if client is not None:
            client.send_file_download(path.name, text.encode("utf-8"))
        self.notify(client, "Test saved", f"{path} ({self.check_hint(path)})")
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

    # -- lifecycle --------------------------------------------------------------------------

    def wait_frame(self, count: int, timeout: float = 10.0) -> bool:
        """Blocks until at least ``count`` frames were drawn (for tests)."""
        deadline = time.monotonic() + timeout
        while self.frames_drawn < count and time.monotonic() < deadline:
            time.sleep(0.01)
        return self.frames_drawn >= count

    def stop(self) -> None:
        """Stops the worker and the server."""
        self._stop.set()
        self._wake.set()
        self._worker.join(timeout=5.0)
        self.server.stop()


def build_session(rules: Path | None = None, scenario: Path | None = None) -> Session:
    """The session for ``rules`` and ``scenario`` (defaults: shipped playbook and Fig. 6).

    Raises:
        RuleError: A rules or scenario file is missing or broken (``file:line:col: message``).
    """
    playbook = load_playbook(rules)
    scen = load_scenario(scenario) if scenario is not None else default_scenario()
    # The shipped playbook lives inside the package: nothing to watch, and Save writes
    # ./playbook.yaml (the session's default save path when there is no rules file).
    return Session(scen.world, playbook=playbook, rules_path=rules, scenario=scen)


def serve(
    *,
    rules: Path | None = None,
    scenario: Path | None = None,
    host: str = "127.0.0.1",
    port: int = 8080,
    block: bool = True,
) -> App:
    """Starts the board and prints its URL.

    A broken rules or scenario file raises :class:`RuleError` before anything is served.

    Args:
        rules: Playbook file (default: the shipped playbook).
        scenario: Scenario or sequence file (default: the paper's Fig. 6 sequence).
        host: Interface to bind.
        port: TCP port (0 picks a free one).
        block: Serve until interrupted; False returns the running app (``app.stop()``).

    Returns:
        The running :class:`App`.
    """
    session = build_session(rules, scenario)
    app = App(session, host=host, port=port)
    print(f"rolecall board at {app.url}", flush=True)
    if block:
        try:
            while True:
                time.sleep(3600)
        except KeyboardInterrupt:
            pass
        finally:
            app.stop()
    return app
