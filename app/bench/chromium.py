"""Looking at the board from inside a real page: headless Chromium and a frame sampler.

Used by the browser tests and by ``rolecall bench --browser``. :data:`SAMPLER_JS` hooks the
three.js scene's ``onAfterRender``, so it records what each *drawn* frame showed: the robots'
instance positions, the role lines, the task markers and the first strokes of the label text,
plus, for the latency figure, the time from a pointer release to the first drawn frame whose
role lines changed. ``playwright`` (a test dependency) is imported only when a browser starts.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

CHROMIUM = os.environ.get("ROLECALL_CHROMIUM", "/usr/lib/chromium/chromium")
CHROMIUM_ARGS = [
    "--headless=new",
    "--no-sandbox",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]


def chromium_path() -> str | None:
    """The Chromium to drive, or None when there is none."""
    if os.path.exists(CHROMIUM):
        return CHROMIUM
    return shutil.which("chromium")


@contextmanager
def chromium() -> Iterator[Any]:
    """A headless Chromium (playwright ``Browser``); raises RuntimeError saying what is missing."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError as exc:
        raise RuntimeError("needs playwright: pip install playwright") from exc
    path = chromium_path()
    if path is None:
        raise RuntimeError(f"needs Chromium at {CHROMIUM} (apt-get install chromium)")
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=path, args=CHROMIUM_ARGS, headless=True)
        try:
            yield browser
        finally:
            browser.close()


SAMPLER_JS = r"""
(spec) => {
  // spec: {lines: [node names], pieces: node name or null, markers: [names], text: name|null,
  //        keep: whether to keep every frame's geometry (tests) or only count (benchmarks)}
  const m = window.__viserMutable;
  const S = (window.__rolecallSampler = {
    frames: 0, lineChanges: 0, samples: [], latencies: [], pendingUp: null,
    lastKey: null, t0: performance.now(), on: true,
  });
  const findSeg = (name) => {
    const node = m.nodeRefFromName[name];
    let seg = null;
    if (node) node.traverse((o) => {
      if (seg === null && o.geometry && o.geometry.attributes &&
          o.geometry.attributes.instanceStart && o.raycast && o.material &&
          !(o.material.defines && "VISER_LINE_FRINGE" in o.material.defines)) seg = o;
    });
    return seg;
  };
  const segArray = (seg) => {
    if (!seg) return null;
    const a = seg.geometry.attributes.instanceStart, b = seg.geometry.attributes.instanceEnd;
    const out = [];
    for (let i = 0; i < a.count; i++)
      out.push([a.getX(i), a.getY(i), a.getZ(i), b.getX(i), b.getY(i), b.getZ(i)]);
    return out;
  };
  const lineKey = () => spec.lines.map((n) => { const s = findSeg(n);
    return s ? s.geometry.uuid : "-"; }).join("|");
  window.addEventListener("pointerup", (e) => {
    S.pendingUp = { t: e.timeStamp, key: lineKey() };
  }, true);
  m.scene.onAfterRender = () => {
    if (!S.on) return;
    S.frames += 1;
    const now = performance.now();
    const key = lineKey();
    const changed = key !== S.lastKey;
    if (changed) S.lineChanges += 1;
    S.lastKey = key;
    if (S.pendingUp !== null && key !== S.pendingUp.key) {
      S.latencies.push(now - S.pendingUp.t);
      S.pendingUp = null;
    }
    if (!spec.keep || !changed) return;
    const sample = { t: now, lines: {}, pieces: null, markers: {}, text: null };
    for (const n of spec.lines) sample.lines[n] = segArray(findSeg(n));
    if (spec.pieces) {
      let im = null;
      m.nodeRefFromName[spec.pieces]?.traverse((o) => {
        if (im === null && o.getMatrixAt && o.instancesCount !== undefined) im = o;
      });
      if (im) {
        const M = new m.scene.matrix.constructor();
        const out = [];
        for (let i = 0; i < im.instancesCount; i++) {
          im.getMatrixAt(i, M);
          out.push([M.elements[12], M.elements[13], M.elements[14]]);
        }
        sample.pieces = out;
      }
    }
    for (const n of spec.markers) {
      let pts = null;
      m.nodeRefFromName[n]?.traverse((o) => {
        if (pts === null && o.isPoints) {
          const a = o.geometry.attributes.position;
          pts = [];
          for (let i = 0; i < a.count; i++) pts.push([a.getX(i), a.getY(i), a.getZ(i)]);
        }
      });
      sample.markers[n] = pts;
    }
    if (spec.text) { const t = segArray(findSeg(spec.text)); sample.text = t && t.slice(0, 4); }
    S.samples.push(sample);
  };
}
"""
"""Installs ``window.__rolecallSampler`` (call with ``page.evaluate(SAMPLER_JS, spec)``)."""


def wait_for_viewer(page: Any, timeout_ms: int = 60_000) -> None:
    """Waits until viser's canvas and its scene are up in ``page``."""
    page.locator("canvas").first.wait_for(state="visible", timeout=timeout_ms)
    page.wait_for_function(
        "() => window.__viserMutable && window.__viserMutable.scene && "
        "window.__viserMutable.cameraControl",
        timeout=timeout_ms,
    )
