"""The board's camera: straight down on the field, pan and zoom only.

viser's camera is an orbit camera (camera-controls under the hood): a left drag rotates, arrow
keys rotate, and its key handler ignores only text inputs, so arrows on a focused slider turn
the view. The board locks it in two independent ways:

* in the browser, :data:`TOP_DOWN_JS` (sent once, replayed to every page) pins the orbit's polar
  and azimuth angles, makes the left button and one finger pan instead of rotate, and keeps key
  presses that start inside a control away from the camera's key handler;
* on the server, :class:`TopDownCamera` puts any camera that still reports a tilt or a roll
  (another client build, the orbit-origin tool) back above the point it looks at.

Zoom is bounded so the field cannot be lost: from ``MIN_HEIGHT`` above the grass to a little
more than the whole field with its run-off, for the wheel and the keys alike (W/Q zoom in, S/E
out, as a dolly the same limits bound).
"""

from __future__ import annotations

import math
import threading
from collections.abc import Iterable

import numpy as np
import viser
from viser import _messages as viser_messages

from ...rules import FieldGeometry

CAMERA_FOV = math.radians(30)
TILT_TOLERANCE = math.radians(0.5)
"""A reported view this far from straight down (or rolled this far) is put back."""
MIN_HEIGHT = 1.5
"""Closest zoom, metres above the field."""
MAX_ZOOM_OUT = 1.6
"""Furthest zoom, in multiples of the height that fits the whole field."""

TOP_DOWN_JS = r"""
(() => {
  if (window.__rolecallTopDown) return;
  const state = (window.__rolecallTopDown = { controls: null, blockedKeys: 0 });
  const lock = () => {
    const m = window.__viserMutable;
    const cc = m && m.cameraControl;
    if (!cc || state.controls === cc) return;
    cc.minPolarAngle = 0;
    cc.maxPolarAngle = 0;
    cc.minAzimuthAngle = 0;
    cc.maxAzimuthAngle = 0;
    cc.azimuthRotateSpeed = 0;
    cc.polarRotateSpeed = 0;
    cc.mouseButtons.left = cc.mouseButtons.right;  // the right button pans: so does the left
    cc.touches.one = cc.touches.three;  // three fingers pan: so does one
    state.controls = cc;
  };
  // Exact colours: the canvas tone-maps (ACES filmic) every material that lets it, which
  // drew white plates as #e2e2e2 and the grass darker than asked. The board's colours are
  // chosen for their contrast: they are drawn as they are.
  const exact = () => {
    const m = window.__viserMutable;
    if (!m || !m.scene) return;
    let changed = 0;
    m.scene.traverse((o) => {
      const mats = o.material ? (Array.isArray(o.material) ? o.material : [o.material]) : [];
      for (const mat of mats) {
        if (mat && mat.toneMapped) { mat.toneMapped = false; mat.needsUpdate = true; changed++; }
      }
    });
    state.untoned = (state.untoned || 0) + changed;
    if (changed && m.requestRender) m.requestRender();
  };
  lock();
  exact();
  setInterval(() => { lock(); exact(); }, 250);  // remounts make new controls and materials
  const cameraKeys = new Set(["KeyW", "KeyA", "KeyS", "KeyD", "KeyQ", "KeyE",
    "ArrowUp", "ArrowDown", "ArrowLeft", "ArrowRight"]);
  // The camera listens on document; controls (sliders, buttons) get the key first, on the way
  // up. Stopping it at <body> keeps it from the camera, never from the control.
  // W/S (forward) and Q/E (elevate) move the camera and its target together, past the zoom
  // limits the wheel keeps (Q went on to 0.38 m above the grass). Here they zoom like the
  // wheel: a dolly towards the target, which the controls bound by the same min/max distance.
  const zoomKeys = { KeyW: 1, KeyQ: 1, KeyS: -1, KeyE: -1 };
  const held = new Set();
  let last = null;
  const onCanvas = (t) =>
    t === document.body || t === document.documentElement || t instanceof HTMLCanvasElement;
  const tick = (now) => {
    const m = window.__viserMutable;
    const cc = m && m.cameraControl;
    if (held.size === 0 || !cc) { last = null; return; }
    const dt = last === null ? 1 / 60 : Math.min(0.1, (now - last) / 1000);
    last = now;
    let dir = 0;
    held.forEach((code) => { dir += zoomKeys[code]; });
    if (dir !== 0 && cc.enabled) cc.dolly(dir * 0.9 * cc.distance * dt, false);
    requestAnimationFrame(tick);
  };
  window.addEventListener("keydown", (event) => {
    if (!(event.code in zoomKeys) || !onCanvas(event.target)) return;
    event.stopPropagation();
    state.zoomKeys = (state.zoomKeys || 0) + 1;
    if (!held.has(event.code)) {
      held.add(event.code);
      if (held.size === 1) requestAnimationFrame(tick);
    }
  }, true);
  window.addEventListener("keyup", (event) => {
    if (!(event.code in zoomKeys)) return;
    held.delete(event.code);
    event.stopPropagation();
  }, true);
  window.addEventListener("blur", () => held.clear());
  document.body.addEventListener("keydown", (event) => {
    if (!cameraKeys.has(event.code)) return;
    const t = event.target;
    if (t === document.body || t === document.documentElement || t instanceof HTMLCanvasElement)
      return;
    event.stopPropagation();
    state.blockedKeys += 1;
  });
})();
"""


def top_down_camera(
    field: FieldGeometry, *, fov: float = CAMERA_FOV, aspect: float = 1.65
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """Camera position and look-at that show the whole field with its run-off from above.

    ``aspect`` is the canvas' width over height (the panel is docked beside the canvas, so the
    canvas is all field).
    """
    full_w = field.width + 2 * field.boundary + 0.3
    full_l = field.length + 2 * field.boundary + 0.5
    t = math.tan(fov / 2)
    h = max(full_w / (2 * t), full_l / (aspect * 2 * t))
    # A hair of tilt towards -y keeps the orbit's up vector defined (screen up = field +y).
    return (0.0, -0.001 * h, h), (0.0, 0.0, 0.0)


def is_top_down(wxyz: np.ndarray, *, tolerance: float = TILT_TOLERANCE) -> bool:
    """Whether a camera orientation (viser's, OpenCV axes) looks straight down, +y up on screen."""
    w, x, y, z = (float(v) for v in wxyz)
    # Columns of the rotation matrix: camera x (screen right), y (screen down), z (forward).
    right = np.array([1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)])
    forward = np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])
    tilt = math.acos(max(-1.0, min(1.0, -forward[2])))
    roll = math.acos(max(-1.0, min(1.0, right[0])))
    return tilt <= tolerance and roll <= tolerance


ASPECT_TOLERANCE = 0.01
"""Relative change of a canvas's width:height that counts as a new shape (a resolution change
rounds each side to whole pixels, about 0.3 % at half resolution)."""


def same_shape(a: float, b: float) -> bool:
    """True when two canvas aspect ratios are one shape at different resolutions."""
    return a > 0 and b > 0 and abs(a - b) <= ASPECT_TOLERANCE * a


class TopDownCamera:
    """Fits every client's camera over the field and keeps it top-down.

    Args:
        server: The viser server.
    """

    def __init__(self, server: viser.ViserServer) -> None:
        self.server = server
        self.field: FieldGeometry | None = None
        self.fitted: dict[int, tuple[tuple[float, float, float], tuple[float, float, float]]] = {}
        self.corrections = 0
        self._lock = threading.RLock()
        # Persistent: viser replays it to every page that connects later.
        server._websock_server.queue_message(viser_messages.RunJavascriptMessage(TOP_DOWN_JS))

    def attach(self, client: viser.ClientHandle) -> None:
        """Fits ``client`` now and whenever its canvas changes shape; keeps it top-down.

        The page reports its canvas in device pixels, which the viewer's adaptive resolution
        scales while the coach pans on a slow machine: a change of scale alone is no resize
        (refitting then threw the coach's pan away mid-drag), a change of shape is.
        """
        aspect: list[float] = []
        self.fit([client])

        @client.camera.on_update
        def _(cam: viser.CameraHandle) -> None:
            now = cam.image_width / cam.image_height if cam.image_height > 0 else 0.0
            if not aspect or not same_shape(aspect[0], now):  # first report, the panel docking
                aspect[:] = [now]
                self.fit([client])
                return
            self.correct(client)

    def fit(self, clients: Iterable[viser.ClientHandle] | None = None) -> None:
        """Top-down over the whole field, for every client (or the given ones)."""
        field = self.field
        if field is None:
            return
        default = top_down_camera(field)
        init = self.server.initial_camera
        init.position, init.look_at = default
        init.fov, init.up = CAMERA_FOV, (0.0, 0.0, 1.0)
        for client in clients if clients is not None else self.server.get_clients().values():
            with self._lock:  # with forget(): a page that has gone is never fitted again
                if client.client_id not in self.server.get_clients():
                    continue  # its last camera report, handled after it went
                cam = client.camera
                known = cam.update_timestamp != 0.0 and cam.image_height > 0 and cam.image_width > 0
                pos, look = default  # a page whose canvas is not known yet: the default shape
                if known:
                    pos, look = top_down_camera(field, aspect=cam.image_width / cam.image_height)
                with client.atomic():
                    cam.fov = CAMERA_FOV
                    cam.up_direction = (0.0, 0.0, 1.0)
                    cam.position = pos
                    cam.look_at = look
                    if known:
                        cam.max_orbit_distance = max(pos[2] * MAX_ZOOM_OUT, MIN_HEIGHT * 2)
                        cam.min_orbit_distance = MIN_HEIGHT
                self.fitted[client.client_id] = (pos, look)

    def forget(self, client_id: int) -> None:
        """Drops the fit of a page that went (viser has already let go of it: a camera
        report of it handled later fits nothing)."""
        with self._lock:
            self.fitted.pop(client_id, None)

    def correct(self, client: viser.ClientHandle) -> bool:
        """Puts a tilted or rolled camera back above the point it looks at; True if it did."""
        cam = client.camera
        if cam.update_timestamp == 0.0 or is_top_down(cam.wxyz):
            return False
        with self._lock:
            look = np.asarray(cam.look_at, dtype=float)
            height = float(np.linalg.norm(np.asarray(cam.position) - look))
            height = max(height, MIN_HEIGHT)
            with client.atomic():
                cam.up_direction = (0.0, 0.0, 1.0)
                cam.position = (look[0], look[1] - 0.001 * height, height)
                cam.look_at = (look[0], look[1], 0.0)
            self.corrections += 1
        return True
