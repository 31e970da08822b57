"""The replay file: one self-contained HTML page (meshcat's viewer inlined, the scene as
base64 msgpack commands, a small control bar), and its writers.

The page needs no server and no network: every script is inline (meshcat's ``main.min.js``,
which bundles three.js, both MIT-licensed), the data is inline, nothing is fetched. It plays
from disk in any current browser and inline in Jupyter (:func:`iframe_html`: an ``<iframe
srcdoc>``). For tests and screenshots the page exposes ``window.wbjReplay``: ``seek(t)`` [s],
``play()``, ``pause()``, ``setSpeed(s)``, ``setLayer(name, on)``, ``project(xyz, run)`` (a world
point [m] of run ``run`` to page pixels), ``time()``, ``duration``, ``ready``.
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
from collections.abc import Sequence
from functools import cache
from importlib import resources
from pathlib import Path

import numpy as np
import umsgpack

from wbj.io import write_text
from wbj.replay.meshcat_scene import FORCE_SCALE, LAYERS, SPACING, scene_centre, scene_commands
from wbj.replay.scene import ReplayRun

__all__ = ["MESHCAT_VERSION", "iframe_html", "page_html", "write_page"]

MESHCAT_VERSION = "0.3.2"  # the meshcat-python release whose viewer bundle is inlined


@cache
def _viewer_js() -> str:
    """meshcat's viewer bundle (three.js, dat.gui, msgpack inside), as shipped in its wheel."""
    return (resources.files("meshcat") / "viewer" / "dist" / "main.min.js").read_text("utf-8")


def _camera(runs: Sequence[ReplayRun]) -> dict[str, list[float]]:
    """Orbit target and eye offset [m, world]: one run from its right side, above and ahead;
    several from ahead (run 0 on the left), so that they stand side by side."""
    target = scene_centre(runs)
    travel = max(float(np.ptp(r.x_b[:, 0])) for r in runs)
    width = (len(runs) - 1) * SPACING
    d = 0.45 + 0.55 * max(travel, width)
    if len(runs) > 1:  # from the front: the runs (apart along y) stand side by side on screen
        return {"target": target.tolist(), "eye": [1.0 * d, -0.1 * d, 0.45 * d]}
    return {"target": target.tolist(), "eye": [0.55 * d, -0.95 * d, 0.42 * d]}


def _meta(runs: Sequence[ReplayRun], fps: float) -> dict:
    return {
        "fps": fps,
        "duration": max(r.duration for r in runs) - min(float(r.t[0]) for r in runs),
        "layers": list(LAYERS),
        "spacing": SPACING,
        "camera": _camera(runs),
        "runs": [
            {
                "title": r.title,
                "caption": [list(line) for line in r.caption],
                "fall_time": r.fall_time,
                "fall_reason": r.fall_reason,
            }
            for r in runs
        ],
    }


_STYLE = """
body { margin: 0; font: 13px/1.35 system-ui, sans-serif; background: #fff; overflow: hidden; }
#meshcat-pane { width: 100vw; height: 100vh; overflow: hidden; }
#wbj-caption { position: absolute; left: 8px; top: 8px; display: flex; gap: 10px;
  pointer-events: none; }
.wbj-run { background: rgba(255,255,255,.85); border-radius: 6px; padding: 6px 9px;
  max-width: 330px; font-size: 12px; }
.wbj-run b { font-size: 14px; } .wbj-run td { padding: 0 6px 0 0; vertical-align: top; }
.wbj-run td:first-child { white-space: nowrap; }
.wbj-fell { color: #c00; font-weight: 600; }
#wbj-bar { position: absolute; left: 8px; right: 8px; bottom: 8px; display: flex; gap: 8px;
  align-items: center; flex-wrap: wrap; background: rgba(255,255,255,.9); border-radius: 6px;
  padding: 5px 8px; }
#wbj-slider-box { position: relative; flex: 1 1 220px; }
#wbj-slider { width: 100%; }
.wbj-tick { position: absolute; top: -5px; width: 2px; height: 8px; background: #c00; }
#wbj-banner { position: absolute; right: 8px; top: 30px; max-width: 40%;
  color: #fff; background: #c00; border-radius: 6px; padding: 4px 10px; display: none;
  font-weight: 600; }
#wbj-legend { font-size: 11px; color: #333; }
"""

_APP = """
(function () {
  "use strict";
  var meta = JSON.parse(document.getElementById("wbj-meta").textContent);
  var cmds = JSON.parse(document.getElementById("wbj-commands").textContent);
  var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
  cmds.forEach(function (b64) {
    var bin = atob(b64), bytes = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) { bytes[i] = bin.charCodeAt(i); }
    viewer.handle_command_bytearray(bytes);
  });
  // meshcat's scene turns z-up world (x, y, z) into three.js's y-up (x, z, -y); the camera's
  // parents undo that turn, so its position and the orbit target are given in y-up coordinates
  var cam = meta.camera, T = cam.target, E = cam.eye;
  viewer.set_property(["Cameras", "default", "rotated", "<object>"], "position",
    [T[0] + E[0], T[2] + E[2], -(T[1] + E[1])]);
  viewer.controls.target.set(T[0], T[2], -T[1]);
  viewer.controls.update();
  viewer.hide_background();
  var anim = viewer.animator;
  anim.play(); anim.pause(); anim.seek(0); anim.display_progress(0);
  var slider = document.getElementById("wbj-slider"), label = document.getElementById("wbj-time");
  var button = document.getElementById("wbj-play"), banner = document.getElementById("wbj-banner");
  slider.max = meta.duration; slider.step = 1 / meta.fps;
  function now() { return anim.time || 0; }
  function show(t) {
    label.textContent = "t = " + t.toFixed(3) + " s / " + meta.duration.toFixed(3) + " s";
    if (document.activeElement !== slider) { slider.value = t; }
    var falls = meta.runs.filter(function (r) { return r.fall_time !== null && t >= r.fall_time; });
    banner.style.display = falls.length ? "block" : "none";
    banner.textContent = falls.map(function (r) {
      return r.title + ": FELL at " + r.fall_time.toFixed(3) + " s (" + r.fall_reason + ")";
    }).join(" | ");
  }
  function seek(t) {
    t = Math.max(0, Math.min(meta.duration, t));
    anim.seek(t); anim.display_progress(t); show(t);
  }
  function play() {
    if (now() >= meta.duration - 1e-6) { anim.reset(); }
    anim.play(); button.textContent = "pause";
  }
  function pause() { anim.pause(); button.textContent = "play"; }
  function setLayer(name, on) {
    meta.runs.forEach(function (r, k) {
      viewer.set_property(["replay", "run" + k, name], "visible", !!on);
    });
    var box = document.getElementById("wbj-layer-" + name);
    if (box) { box.checked = !!on; }
  }
  function project(xyz, run) {
    var c = viewer.camera;
    c.updateMatrixWorld(true);
    viewer.scene.updateMatrixWorld(true);  // meshcat turns its z-up world into three.js's y-up
    var v = new MeshCat.THREE.Vector3(xyz[0], xyz[1] + (run || 0) * meta.spacing, xyz[2]);
    v.applyMatrix4(viewer.scene.matrixWorld).project(c);
    var r = viewer.renderer.domElement.getBoundingClientRect();
    return [r.left + (v.x + 1) / 2 * r.width, r.top + (1 - v.y) / 2 * r.height];
  }
  button.onclick = function () { if (anim.playing) { pause(); } else { play(); } };
  slider.oninput = function () { pause(); seek(parseFloat(slider.value)); };
  document.getElementById("wbj-speed").onchange = function (e) {
    anim.mixer.timeScale = parseFloat(e.target.value);
  };
  meta.layers.forEach(function (name) {
    var box = document.getElementById("wbj-layer-" + name);
    box.onchange = function () { setLayer(name, box.checked); };
  });
  meta.runs.forEach(function (r) {
    if (r.fall_time === null || !(meta.duration > 0)) { return; }
    var tick = document.createElement("div");
    tick.className = "wbj-tick"; tick.title = "fall: " + r.title;
    tick.style.left = (100 * r.fall_time / meta.duration) + "%";
    document.getElementById("wbj-slider-box").appendChild(tick);
  });
  function loop() {
    if (anim.playing && now() >= meta.duration - 1e-6) { pause(); }
    show(now());
    requestAnimationFrame(loop);
  }
  show(0);
  window.wbjReplay = {
    viewer: viewer, meta: meta, duration: meta.duration, seek: seek, play: play, pause: pause,
    setLayer: setLayer, project: project, time: now,
    setSpeed: function (s) { anim.mixer.timeScale = s; }, ready: true
  };
  requestAnimationFrame(loop);
  if (meta.autoplay) { play(); }
})();
"""


_FELL = ' class="wbj-fell"'


def _caption_html(runs: Sequence[ReplayRun]) -> str:
    sides = ("left", "right") if len(runs) == 2 else tuple(f"run {k + 1}" for k in range(len(runs)))
    blocks = []
    for k, run in enumerate(runs):
        rows = "".join(
            f"<tr><td>{html.escape(a)}</td><td{_FELL if text.startswith('FELL') else ''}>"
            f"{html.escape(text)}</td></tr>"
            for a, text in run.caption
        )
        where = f" ({sides[k]})" if len(runs) > 1 else ""
        head = f"<b>{html.escape(run.title)}</b>{where}"
        blocks.append(f'<div class="wbj-run">{head}<table>{rows}</table></div>')
    return "".join(blocks)


def _bar_html() -> str:
    speeds = "".join(
        f'<option value="{s}"{" selected" if s == 1 else ""}>{s:g}x</option>'
        for s in (0.1, 0.25, 0.5, 1, 2, 4)
    )
    layers = "".join(
        f'<label><input type="checkbox" id="wbj-layer-{n}" checked> {n}</label>' for n in LAYERS
    )
    legend = (
        "feet: green down, orange in the air; COM blue, its ground point a disc; ZMP magenta; "
        f"reference path red, actual blue; forces {FORCE_SCALE * 100:g} cm/N; drag to orbit"
    )
    return (
        '<button id="wbj-play">play</button>'
        '<div id="wbj-slider-box"><input type="range" id="wbj-slider" min="0" value="0"></div>'
        '<span id="wbj-time"></span>'
        f'<label>speed <select id="wbj-speed">{speeds}</select></label>{layers}'
        f'<div id="wbj-legend" style="flex-basis:100%">{legend}</div>'
    )


def page_html(runs: Sequence[ReplayRun], fps: float, *, autoplay: bool = False) -> str:
    """The whole page of the replay of ``runs`` (side by side, one clock) at ``fps`` [1/s]."""
    if not runs:
        raise ValueError("nothing to replay: no runs given")
    packed = [
        base64.b64encode(umsgpack.packb(c)).decode("ascii") for c in scene_commands(runs, fps)
    ]
    meta = _meta(runs, fps)
    meta["autoplay"] = bool(autoplay)
    title = " vs ".join(r.title for r in runs)
    meta_json = json.dumps(meta, allow_nan=False).replace("</", "<\\/")
    return (
        '<!DOCTYPE html>\n<html><head><meta charset="utf-8">'
        f"<title>{html.escape(title)} - wbj replay</title><style>{_STYLE}</style></head><body>"
        '<div id="meshcat-pane"></div>'
        f'<div id="wbj-caption">{_caption_html(runs)}</div><div id="wbj-banner"></div>'
        f'<div id="wbj-bar">{_bar_html()}</div>\n'
        f"<!-- meshcat {MESHCAT_VERSION} viewer (MIT; bundles three.js, MIT) -->\n"
        f"<script>{_viewer_js()}</script>\n"
        f'<script type="application/json" id="wbj-meta">{meta_json}</script>\n'
        f'<script type="application/json" id="wbj-commands">{json.dumps(packed)}</script>\n'
        f"<script>{_APP}</script>\n</body></html>\n"
    )


def iframe_html(page: str, height: int = 520) -> str:
    """``page`` inline in an ``<iframe srcdoc>`` (for Jupyter: scripts run in their own frame)."""
    return (
        f'<iframe srcdoc="{html.escape(page, quote=True)}" '
        f'style="width:100%;height:{int(height)}px;border:1px solid #ddd" '
        'sandbox="allow-scripts"></iframe>'
    )


def check_target(path: str | os.PathLike[str]) -> Path:
    """``path`` as a :class:`Path` if a file can be written there; else ``ValueError``."""
    target = Path(path)
    if target.is_dir():
        raise ValueError(f"cannot write the replay to {target}: it is a folder")
    parent = target.parent
    if not parent.is_dir():
        raise ValueError(f"cannot write the replay to {target}: folder {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise ValueError(f"cannot write the replay to {target}: folder {parent} is not writable")
    return target


def write_page(path: str | os.PathLike[str], runs: Sequence[ReplayRun], fps: float) -> Path:
    """Write the replay page of ``runs`` to ``path`` whole; returns the path.

    ``ValueError`` (nothing written) if ``path`` cannot be written or ``fps`` is not > 0."""
    if not (math.isfinite(fps) and fps > 0):
        raise ValueError(f"fps must be finite and > 0, got {fps}")
    target = check_target(path)
    text = page_html(runs, fps)
    try:
        return write_text(target, text)
    except OSError as exc:
        raise ValueError(f"cannot write the replay to {target}: {exc}") from exc
