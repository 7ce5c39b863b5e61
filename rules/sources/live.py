"""The game in front of you: listen to SSL-Vision, a tracker and the game controller.

:class:`LiveFeed` binds UDP sockets (multicast groups by default, or plain unicast addresses),
reads packets on one background thread, merges them with the same code as the log reader
(:class:`~.vision.CameraMerger` or :class:`~.vision.TrackerView`, then
:func:`~.worlds.build_world`) and offers the newest world by polling (:meth:`LiveFeed.latest`)
or by callbacks (:meth:`LiveFeed.on_frame`).

Example:
    >>> feed = LiveFeed(us="blue")
    >>> @feed.on_frame
    ... def show(frame: LiveFrame) -> None:
    ...     print(frame.world.referee, len(frame.world.us.robots))
    >>> with feed:                 # start() ... stop()
    ...     time.sleep(10)

Defaults are the league's: vision 224.5.23.2:10006, tracker 224.5.23.2:10010, referee
224.5.23.1:10003. An address that is not a multicast group is bound as a unicast address
(``127.0.0.1:0`` picks a free port; :attr:`LiveFeed.ports` says which).
"""

from __future__ import annotations

import contextlib
import ipaddress
import selectors
import socket
import struct
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from ..world import DIVISION_A, FieldGeometry, World
from .messages import PayloadError, parse_referee, parse_tracker, tracker_names
from .referee import COLORS, RefereeState, referee_state
from .trackers import safe_text
from .vision import CameraMerger, TrackerView, VisionSnapshot, add_vision
from .worlds import build_world, field_from_geometry

MAX_DATAGRAM = 65535
MAX_PROBLEMS = 100
CHOOSE_SECONDS = 1.0
"""With several trackers publishing, the one that sent most in this first while is taken."""
SILENT_SECONDS = 2.0
"""A chosen tracker silent this long gives way to another that publishes."""
MAX_SOURCES = 16
"""Tracker sources counted at most (forged uuids beyond cost nothing)."""


@dataclass(frozen=True)
class Endpoint:
    """Where to listen: a multicast group or a unicast address, a port, and (for multicast)
    the address of the network interface to join on (empty: the system's choice)."""

    address: str
    port: int
    interface: str = ""

    @property
    def multicast(self) -> bool:
        return ipaddress.ip_address(self.address).is_multicast

    def __str__(self) -> str:
        via = f" via {self.interface}" if self.interface else ""
        return f"{self.address}:{self.port}{via}"


VISION = Endpoint("224.5.23.2", 10006)
TRACKER = Endpoint("224.5.23.2", 10010)
REFEREE = Endpoint("224.5.23.1", 10003)


@dataclass(frozen=True)
class LiveFrame:
    """The newest state of the game.

    Attributes:
        t: Seconds since the feed started (this machine's clock).
        world: The world seen by our team.
        referee: The newest referee state, or None before the first referee message.
        snapshot: What vision sees (vision coordinates, both colours).
    """

    t: float
    world: World
    referee: RefereeState | None
    snapshot: VisionSnapshot


@dataclass
class FeedStats:
    """Packets taken and refused, per kind, and the last problems (with the sender).

    Attributes:
        vision: Vision packets taken.
        tracker: Tracker packets of the chosen source taken.
        referee: Referee packets taken.
        refused: Packets refused (or detections skipped in them), all reasons.
        reasons: Refusals per reason (short, e.g. ``off its camera's clock``).
        other_trackers: Packets of the tracker sources not chosen (ignored, not refused).
        restarts: Times tracking restarted because the vision or tracker clock changed.
        problems: The last refusals in full, with the sender and the packet's number.
        notices: The last events worth saying (a tracker chosen, tracking restarted).
    """

    vision: int = 0
    tracker: int = 0
    referee: int = 0
    refused: int = 0
    reasons: dict[str, int] = field(default_factory=dict)
    other_trackers: int = 0
    restarts: int = 0
    problems: list[str] = field(default_factory=list)
    notices: list[str] = field(default_factory=list)


def membership_request(group: str, interface: str = "") -> bytes:
    """The ``IP_ADD_MEMBERSHIP`` argument joining ``group`` on ``interface`` (any if empty)."""
    iface = socket.inet_aton(interface) if interface else struct.pack("=I", socket.INADDR_ANY)
    return socket.inet_aton(group) + iface


def open_socket(endpoint: Endpoint) -> socket.socket:
    """A bound, non-blocking UDP socket for ``endpoint``.

    A multicast endpoint binds the group's port (address reuse on, so several programs can
    listen) and joins the group on the interface; a unicast one binds that address and port.

    Raises:
        OSError: The address cannot be bound or the group joined (the message names it).
    """
    if not 0 <= endpoint.port <= 65535:
        raise OSError(f"{endpoint}: port must be 0 to 65535")
    try:
        multicast = endpoint.multicast
    except ValueError:
        raise OSError(f"{endpoint.address!r} is not an IPv4 address") from None
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
    try:
        if multicast:
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            if hasattr(socket, "SO_REUSEPORT"):
                sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
            sock.bind(("", endpoint.port))
            sock.setsockopt(
                socket.IPPROTO_IP,
                socket.IP_ADD_MEMBERSHIP,
                membership_request(endpoint.address, endpoint.interface),
            )
        else:
            sock.bind((endpoint.address, endpoint.port))
        sock.setblocking(False)
    except OSError as exc:
        sock.close()
        raise OSError(exc.errno, f"cannot listen on {endpoint}: {exc.strerror}") from None
    return sock


class LiveFeed:
    """Listens to vision (or a tracker) and the referee; produces worlds as packets arrive.

    Args:
        vision: SSL-Vision's endpoint, or None not to listen.
        tracker: A tracker's endpoint (positions from it instead of vision), or None.
        referee: The game controller's endpoint, or None.
        us: Our colour.
        field: The field until vision sends its geometry (default Division A); a field given
            here is kept even then.
        on_frame: A first callback (more with :meth:`on_frame`).
        tracker_name: With a tracker: which source (its ``source_name`` or ``uuid``) when several
            publish on the port (default: the one that sent most packets in the first second,
            see :attr:`tracker_source`). Packets of the others are ignored: sources are never mixed.

    Callbacks run on the feed's thread, one per vision, tracker or referee packet; keep them
    short (store the frame, wake your own worker). An exception in a callback is reported in
    :attr:`stats` and does not stop the feed.
    """

    def __init__(
        self,
        *,
        vision: Endpoint | None = VISION,
        tracker: Endpoint | None = None,
        referee: Endpoint | None = REFEREE,
        us: str = "yellow",
        field: FieldGeometry | None = None,
        on_frame: Callable[[LiveFrame], None] | None = None,
        tracker_name: str | None = None,
    ) -> None:
        if us not in COLORS:
            raise ValueError(f"us must be yellow or blue, not {us!r}")
        if vision is None and tracker is None:
            raise ValueError("listen to vision or a tracker (or both)")
        self._endpoints = {"vision": vision, "tracker": tracker, "referee": referee}
        self._us = us
        self._fixed_field = field
        self.field = field or DIVISION_A
        self._merger: CameraMerger | TrackerView = (
            TrackerView() if tracker is not None else CameraMerger()
        )
        self._referee: RefereeState | None = None
        self._callbacks: list[Callable[[LiveFrame], None]] = [on_frame] if on_frame else []
        self._lock = threading.Lock()
        self._latest: LiveFrame | None = None
        self._sockets: dict[str, socket.socket] = {}
        self._thread: threading.Thread | None = None
        self._wake_r: socket.socket | None = None
        self._wake_w: socket.socket | None = None
        self._t0 = time.monotonic()
        self.stats = FeedStats()
        self.tracker_name = tracker_name
        """The tracker asked for (source name or uuid), or None: the one that sends most."""
        self._sources: dict[str, list] = {}  # uuid -> [name, packets, last seen]
        self._chosen: str | None = None
        self._choose_until: float | None = None
        self._packets = 0

    # -- configuration -------------------------------------------------------------------------

    @property
    def us(self) -> str:
        return self._us

    @us.setter
    def us(self, color: str) -> None:
        """Switches our colour; the next frame is seen by the other team."""
        if color not in COLORS:
            raise ValueError(f"us must be yellow or blue, not {color!r}")
        self._us = color

    def on_frame(self, callback: Callable[[LiveFrame], None]) -> Callable[[LiveFrame], None]:
        """Registers ``callback`` (usable as a decorator)."""
        self._callbacks.append(callback)
        return callback

    @property
    def ports(self) -> dict[str, int]:
        """The port each listening socket is bound to (useful after binding port 0)."""
        return {k: s.getsockname()[1] for k, s in self._sockets.items()}

    # -- lifetime ------------------------------------------------------------------------------

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def start(self) -> LiveFeed:
        """Binds the sockets and starts the reading thread.

        Raises:
            OSError: A socket could not be bound (none is left open).
            RuntimeError: Already running.
        """
        if self.running:
            raise RuntimeError("the feed is already running")
        try:
            for kind, endpoint in self._endpoints.items():
                if endpoint is not None:
                    self._sockets[kind] = open_socket(endpoint)
        except OSError:
            self._close_sockets()
            raise
        self._wake_r, self._wake_w = socket.socketpair()
        self._wake_r.setblocking(False)
        self._thread = threading.Thread(target=self._run, name="rolecall-live", daemon=True)
        self._thread.start()
        return self

    def stop(self, timeout: float = 2.0) -> None:
        """Stops the thread and closes the sockets."""
        if self._wake_w is not None:
            with contextlib.suppress(OSError):
                self._wake_w.send(b"x")
        if self._thread is not None:
            self._thread.join(timeout)
            self._thread = None
        self._close_sockets()

    def _close_sockets(self) -> None:
        for s in self._sockets.values():
            s.close()
        self._sockets.clear()
        for pipe in (self._wake_r, self._wake_w):
            if pipe is not None:
                pipe.close()
        self._wake_r = self._wake_w = None

    def __enter__(self) -> LiveFeed:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # -- reading -------------------------------------------------------------------------------

    def now(self) -> float:
        """Seconds since the feed was made, on the clock of :attr:`LiveFrame.t`."""
        return time.monotonic() - self._t0

    def latest(self) -> LiveFrame | None:
        """The newest frame, or None before the first vision or tracker packet."""
        with self._lock:
            return self._latest

    def latest_world(self) -> World | None:
        frame = self.latest()
        return None if frame is None else frame.world

    def _run(self) -> None:
        sel = selectors.DefaultSelector()
        assert self._wake_r is not None
        sel.register(self._wake_r, selectors.EVENT_READ, "stop")
        for kind, sock in self._sockets.items():
            sel.register(sock, selectors.EVENT_READ, kind)
        try:
            while True:
                for key, _ in sel.select():
                    if key.data == "stop":
                        return
                    udp = key.fileobj
                    assert isinstance(udp, socket.socket)
                    while True:
                        try:
                            data, sender = udp.recvfrom(MAX_DATAGRAM)
                        except (BlockingIOError, InterruptedError):
                            break
                        except OSError:
                            break
                        self.feed(key.data, data, sender=f"{sender[0]}:{sender[1]}")
        finally:
            sel.close()

    def _problem(self, text: str, reason: str = "does not parse") -> None:
        st = self.stats
        st.refused += 1
        st.reasons[reason] = st.reasons.get(reason, 0) + 1
        st.problems.append(text)
        del st.problems[:-MAX_PROBLEMS]

    def _notice(self, text: str) -> None:
        self.stats.notices.append(text)
        del self.stats.notices[:-MAX_PROBLEMS]

    def _merged(self, note: str | None, where: str) -> bool:
        """Files what the merger said about a packet; False if the packet was refused."""
        if note is None:
            return True
        if "restarted" in note:
            self.stats.restarts += 1
            self._notice(f"{where}: {note}")
        if " refused" in note:
            reason = "camera id out of range" if "ids go up to" in note else "time off its clock"
            self._problem(f"{where}: {note}", reason)
            return False
        if "skipped" in note:
            reason = "robot without robot_id" if "robot_id" in note else "off the field"
            self._problem(f"{where}: {note}", reason)
        return True

    @property
    def tracker_source(self) -> tuple[str, str] | None:
        """``(uuid, source name)`` of the tracker shown, or None before one is chosen."""
        if self._chosen is None:
            return None
        return self._chosen, self._sources[self._chosen][0]

    def _take_tracker(self, uuid: str, name: str, now: float) -> bool:
        """Whether a packet of this source is the one to show (choosing one if need be)."""
        src = self._sources.get(uuid)
        if src is None:
            if len(self._sources) >= MAX_SOURCES:
                return False
            src = self._sources[uuid] = [name, 0, now]
        src[1] += 1
        src[2] = now
        wanted = self.tracker_name
        if wanted is not None:
            if wanted not in (uuid, name):
                return False
            if self._chosen != uuid:
                self._chosen = uuid
                self._notice(
                    f"tracker {safe_text(name or uuid)} ({safe_text(uuid)}) shown, as asked"
                )
            return True
        if self._chosen is None:
            self._chosen, self._choose_until = uuid, now + CHOOSE_SECONDS
        elif self._choose_until is not None and now >= self._choose_until:
            self._choose_until = None
            best = max(self._sources, key=lambda k: self._sources[k][1])
            self._switch(best, f"most packets in the first {CHOOSE_SECONDS:g} s")
        elif (
            self._choose_until is None
            and uuid != self._chosen
            and now - self._sources[self._chosen][2] > SILENT_SECONDS
        ):
            self._switch(uuid, f"{safe_text(self._sources[self._chosen][0])} went silent")
        return uuid == self._chosen

    def _switch(self, uuid: str, why: str) -> None:
        if uuid != self._chosen or len(self._sources) > 1:
            name = safe_text(self._sources[uuid][0] or uuid)
            self._notice(f"tracker {name} ({safe_text(uuid)}) shown: {why}")
        if uuid != self._chosen and isinstance(self._merger, TrackerView):
            self._merger.reset()
        self._chosen = uuid

    def feed(self, kind: str, data: bytes, *, sender: str = "") -> LiveFrame | None:
        """Takes one packet of ``kind`` (``vision``, ``tracker``, ``referee``) as received.

        The reading thread calls this; tests and replays may call it directly.

        Returns:
            The new frame, or None if the packet changed no world (or was refused).
        """
        src = f" from {sender}" if sender else ""
        self._packets += 1
        where = f"{kind} packet{src} (no. {self._packets})"
        now = time.monotonic() - self._t0
        try:
            if kind == "referee":
                self._referee = referee_state(parse_referee(data))
                self.stats.referee += 1
            elif kind == "vision":
                merger = self._merger
                got = add_vision(merger if isinstance(merger, CameraMerger) else None, data, now)
                self.stats.vision += 1
                if got.geometry is not None and self._fixed_field is None:
                    self.field = field_from_geometry(got.geometry)
                if not got.detection or not self._merged(got.note, where):
                    return None
            elif kind == "tracker":
                trk = parse_tracker(data)
                if not isinstance(self._merger, TrackerView):
                    return None
                if not self._take_tracker(*tracker_names(trk), now):
                    self.stats.other_trackers += 1
                    return None
                self.stats.tracker += 1
                if not self._merged(self._merger.add(trk.tracked_frame, now), where):
                    return None
            else:
                raise ValueError(f"unknown packet kind {kind!r}")
        except PayloadError as exc:
            self._problem(f"{where} refused: {exc}")
            return None
        snap = self._merger.snapshot()
        if snap.t == float("-inf"):
            return None
        frame = LiveFrame(
            time.monotonic() - self._t0,
            build_world(snap, self._referee, self.field, us=self._us),
            self._referee,
            snap,
        )
        with self._lock:
            self._latest = frame
        for callback in list(self._callbacks):
            try:
                callback(frame)
            except Exception as exc:  # a board's bug must not stop the feed
                self._problem(f"callback {getattr(callback, '__name__', callback)!r} failed: {exc}")
        return frame
