"""A replay's scene as meshcat commands: the robot from primitive shapes, the terrain, the
signals, and one animation of them all (meshcat's ``set_animation``, three.js keyframe tracks).

Every run sits under ``/replay/run<k>/`` (runs side by side: run ``k`` is moved :data:`SPACING`
along world y), with one node per *layer*, which the page toggles:

========== ===========================================================================
layer      what it draws
========== ===========================================================================
robot      body box, each leg's hip link, upper and lower leg (of the radius of
           :data:`wbj.model.LEG_CYLINDERS`, the shin drawn to the foot centre), foot spheres:
           green down, orange in the air
terrain    the ground plane and a walk's blocks and stairs
com        the COM (blue sphere), a line down to its ground projection (blue disc)
support    the support polygon of the feet down at that frame (dark edges)
zmp        the ZMP (magenta), where valid
forces     each foot's contact force as an arrow, :data:`FORCE_SCALE` [m/N], drawn over the legs
paths      the tracked point's reference path (red) and actual path (blue), whole (a COM's
           also on the ground)
fall       a red marker at the body where the run fell, shown from the fall's time
========== ===========================================================================

Commands are lowered to meshcat's msgpack-ready dicts (:func:`scene_commands`); keyframe times
and values are packed as ``Float32Array`` (4 bytes a number) rather than meshcat's per-key
dicts. Every uuid is derived from the object's path, so the same run gives the same bytes.
"""

from __future__ import annotations

import uuid as _uuid
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
import umsgpack
from scipy.spatial.transform import Rotation

from wbj.metrics.support import support_polygon
from wbj.model import BODY_BOX, LEG_RADIUS, LEGS
from wbj.replay.scene import ReplayRun, common_duration, feet_world, leg_segments

with warnings.catch_warnings():  # meshcat 0.3.2 imports pyzmq's deprecated zmq.eventloop
    warnings.simplefilter("ignore", DeprecationWarning)
    from meshcat import animation, commands
    from meshcat import geometry as g
    from meshcat.path import Path

__all__ = ["FORCE_SCALE", "LAYERS", "SPACING", "Command", "scene_centre", "scene_commands"]

Command = dict[str, Any]
"""One meshcat command, lowered (``{"type": "set_object", "path": ..., ...}``)."""

LAYERS: tuple[str, ...] = ("robot", "terrain", "com", "support", "zmp", "forces", "paths", "fall")
"""The layers of every run, in the order the page lists their toggles."""
SPACING = 0.45  # [m] runs side by side: run k is moved k * SPACING along world +y
FORCE_SCALE = 0.01  # [m/N] arrow length per newton (a foot's static share, 6.7 N: 6.7 cm)
FOOT_DRAW_RADIUS = 0.012  # [m] the drawn foot sphere, wider than the shin (the point foot: 1 mm)
_MIN_ARROW = 0.05  # [N] shorter forces draw no arrow
_PATH_POINTS = 2000  # a path is drawn through at most this many of its samples
_X90 = Rotation.from_euler("x", 90, degrees=True).as_quat()  # (4,) y axis onto z
_UP_1MM = np.array([0.0, 0.0, 0.001])  # [m]
_COLOURS = {
    "body": 0x4A6FA5,
    "hip": 0x777777,
    "link": 0x3A3A3A,
    "down": 0x2CA02C,
    "up": 0xFF7F0E,
    "com": 0x1F4FD6,
    "support": 0x202020,
    "zmp": 0xC200C2,
    "force": 0xE6A100,
    "reference": 0xD62728,
    "actual": 0x1F4FD6,
    "fall": 0xFF0000,
    "ground": 0xD9D9D9,
}


# ---------------------------------------------------------------------------- helpers
def _uid(path: str, part: str) -> str:
    return str(_uuid.uuid5(_uuid.NAMESPACE_URL, f"wbj-replay:{path}:{part}"))


def _set_object(path: str, geometry: g.Geometry, material: g.Material) -> Command:
    """The lowered ``set_object`` of a mesh, its uuids derived from ``path``."""
    geometry.uuid, material.uuid = _uid(path, "geometry"), _uid(path, "material")
    mesh = g.Mesh(geometry, material)
    mesh.uuid = _uid(path, "object")
    return commands.SetObject(mesh, path=Path(tuple(path.strip("/").split("/")))).lower()


def _line(path: str, points: np.ndarray, colour: int) -> Command:
    """A static polyline through ``points`` (n, 3) [m], at most :data:`_PATH_POINTS` of them
    (every k-th and the last); NaN rows break it (drawn as segments)."""
    pts = np.asarray(points, dtype=float)
    stride = max(1, -(-len(pts) // _PATH_POINTS))
    pts = np.concatenate([pts[::stride], pts[-1:]]) if stride > 1 else pts
    ok = np.all(np.isfinite(pts), axis=1)
    pairs = ok[:-1] & ok[1:]
    seg = np.stack([pts[:-1][pairs], pts[1:][pairs]], axis=1).reshape(-1, 3)
    geometry = g.PointsGeometry(seg.T.astype(np.float32))
    material = g.LineBasicMaterial(color=colour, linewidth=2)
    geometry.uuid, material.uuid = _uid(path, "geometry"), _uid(path, "material")
    obj = g.LineSegments(geometry, material)
    obj.uuid = _uid(path, "object")
    return commands.SetObject(obj, path=Path(tuple(path.strip("/").split("/")))).lower()


def _material(colour: int, opacity: float = 1.0, overlay: bool = False) -> g.Material:
    """A Lambert material; ``overlay``: drawn over everything (no depth test, in the
    transparent pass, after the opaque robot), for the force arrows that run along the shins."""
    if overlay:
        return g.MeshLambertMaterial(color=colour, opacity=opacity, transparent=True,
                                     depthTest=False)  # fmt: skip
    return g.MeshLambertMaterial(color=colour, opacity=opacity, transparent=opacity < 1.0)


def _translation(path: str, xyz: Sequence[float]) -> Command:
    m = np.eye(4)
    m[:3, 3] = xyz
    return commands.SetTransform(m, Path(tuple(path.strip("/").split("/")))).lower()


class _ArrayTrack(animation.AnimationTrack):
    """A keyframe track whose times [s] and values are packed ``Float32Array`` (three.js's
    ``KeyframeTrack.parse`` takes ``times`` and ``values`` arrays as they are)."""

    def lower(self) -> dict[str, Any]:
        return {
            "name": "." + self.name,
            "type": self.jstype,
            "times": umsgpack.Ext(0x17, np.asarray(self.frames, np.float32).tobytes()),
            "values": umsgpack.Ext(0x17, np.asarray(self.values, np.float32).ravel().tobytes()),
        }


class _BoolTrack(animation.AnimationTrack):
    """A ``visible`` track kept at its change points only (booleans hold until the next key)."""

    def lower(self) -> dict[str, Any]:
        return {
            "name": "." + self.name,
            "type": "boolean",
            "times": [float(v) for v in self.frames],
            "values": [bool(v) for v in self.values],
        }


def _visible_track(t: np.ndarray, shown: np.ndarray) -> _BoolTrack:
    shown = np.asarray(shown, dtype=bool)
    keep = np.r_[True, shown[1:] != shown[:-1]]
    frames = [*t[keep].tolist(), float(t[-1])]
    values = [*shown[keep].tolist(), bool(shown[-1])]
    return _BoolTrack("visible", "boolean", frames, values)


def _y_to(direction: np.ndarray) -> np.ndarray:
    """(F, 4) quaternions (x, y, z, w) turning the y axis onto each row of ``direction`` (F, 3)
    (a zero row: identity)."""
    d = np.asarray(direction, dtype=float)
    n = np.linalg.norm(d, axis=1, keepdims=True)
    u = np.divide(d, n, out=np.tile([0.0, 1.0, 0.0], (len(d), 1)), where=n > 1e-12)
    q = np.stack([u[:, 2], np.zeros(len(u)), -u[:, 0], 1.0 + u[:, 1]], axis=1)
    flip = q[:, 3] < 1e-9  # pointing down -y: half a turn about x
    q[flip] = [1.0, 0.0, 0.0, 0.0]
    return q / np.linalg.norm(q, axis=1, keepdims=True)


class _Clips:
    """The animation being built: one clip per animated object path."""

    def __init__(self, t: np.ndarray) -> None:
        self.t = np.asarray(t, dtype=float)
        self.animation = animation.Animation(default_framerate=1)

    def add(self, path: str, *, position=None, quaternion=None, scale=None, visible=None) -> None:
        clip = animation.AnimationClip(fps=1, name="replay")
        frames = list(self.t)
        for name, jstype, values in (
            ("position", "vector", position),
            ("quaternion", "quaternion", quaternion),
            ("scale", "vector", scale),
        ):
            if values is not None:
                clip.tracks[name] = _ArrayTrack(name, jstype, frames, np.asarray(values))
        if visible is not None:
            clip.tracks["visible"] = _visible_track(self.t, visible)
        self.animation.clips[Path(tuple(path.strip("/").split("/")))] = clip


def _pad(values: np.ndarray, n: int) -> np.ndarray:
    """``values`` (F, ...) extended to ``n`` frames by repeating its last frame."""
    if len(values) >= n:
        return values[:n]
    return np.concatenate([values, np.repeat(values[-1:], n - len(values), axis=0)])


# ---------------------------------------------------------------------------- one run
def _run_commands(
    run: ReplayRun, root: str, t: np.ndarray, clips: _Clips, ground_width: float
) -> list[Command]:
    """The objects of ``run`` under ``root`` and their tracks over the common frame times
    ``t`` (F,) [s] (a shorter run holds its last frame); its ground is ``ground_width`` [m]
    wide along y."""
    n = len(t)
    out: list[Command] = []
    x_b, R_b, q_a = (_pad(np.asarray(a), n) for a in (run.x_b, run.R_b, run.q_a))
    com, gz = _pad(run.com, n), _pad(run.ground_z, n)
    force, point, down = (
        _pad(np.asarray(a), n) for a in (run.contact_force, run.contact_point, run.down)
    )
    zmp, zmp_valid = _pad(run.zmp, n), _pad(run.zmp_valid, n)

    # robot: body, legs, feet
    path = f"{root}/robot/body"
    # translucent, so that the COM and its paths inside the box show
    out.append(_set_object(path, g.Box(list(BODY_BOX)), _material(_COLOURS["body"], 0.6)))
    clips.add(path, position=x_b, quaternion=Rotation.from_matrix(R_b).as_quat())
    seg = leg_segments(x_b, R_b, q_a)  # (F, 4, 3, 2, 3)
    for i, leg in enumerate(LEGS):
        for j, (name, radius, colour) in enumerate(
            (
                ("hip", 0.6 * LEG_RADIUS, "hip"),
                ("upper", LEG_RADIUS, "link"),
                ("lower", LEG_RADIUS, "link"),
            )
        ):
            a, b = seg[:, i, j, 0], seg[:, i, j, 1]
            length = float(np.linalg.norm(b[0] - a[0]))
            path = f"{root}/robot/{leg}/{name}"
            out.append(_set_object(path, g.Cylinder(length, radius), _material(_COLOURS[colour])))
            clips.add(path, position=(a + b) / 2, quaternion=_y_to(b - a))
    feet = feet_world(x_b, R_b, q_a)
    for i, leg in enumerate(LEGS):
        for state, shown in (("down", down[:, i]), ("up", ~down[:, i])):
            path = f"{root}/robot/{leg}/foot_{state}"
            out.append(_set_object(path, g.Sphere(FOOT_DRAW_RADIUS), _material(_COLOURS[state])))
            clips.add(path, position=feet[:, i], visible=shown)

    # terrain: ground and blocks
    span_x = np.nanmax(np.abs(run.x_b[:, 0])) + 0.6
    out.append(
        _set_object(f"{root}/terrain/ground", g.Box([2 * span_x, ground_width, 0.002]),
                    _material(_COLOURS["ground"]))
    )  # fmt: skip
    out.append(_translation(f"{root}/terrain/ground", (0.0, 0.0, -0.0015)))  # top 0.5 mm down
    for k, box in enumerate(run.terrain):
        path = f"{root}/terrain/block{k}"
        colour = int(
            sum(round(255 * c) << s for c, s in zip(box.rgba[:3], (16, 8, 0), strict=True))
        )
        out.append(_set_object(path, g.Box([2 * h for h in box.half_extents]), _material(colour)))
        out.append(_translation(path, box.centre))

    # COM and its ground projection
    ground = np.c_[com[:, :2], gz]
    out.append(_set_object(f"{root}/com/point", g.Sphere(0.012), _material(_COLOURS["com"])))
    clips.add(f"{root}/com/point", position=com)
    out.append(
        _set_object(f"{root}/com/ground", g.Cylinder(0.002, 0.012), _material(_COLOURS["com"]))
    )
    flat = np.tile(_X90, (n, 1))  # the disc's axis (y) turned up (z)
    clips.add(f"{root}/com/ground", position=ground + _UP_1MM, quaternion=flat)
    drop = np.maximum(com[:, 2] - gz, 1e-4)
    out.append(
        _set_object(f"{root}/com/drop", g.Cylinder(1.0, 0.0015), _material(_COLOURS["com"], 0.6))
    )
    clips.add(f"{root}/com/drop", position=(com + ground) / 2, quaternion=_y_to(com - ground),
              scale=np.c_[np.ones(n), drop, np.ones(n)])  # fmt: skip

    # support polygon of the feet down: up to four hull edges
    edges = np.zeros((n, 4, 2, 3))
    shown = np.zeros((n, 4), dtype=bool)
    for k in range(n):
        idx = np.flatnonzero(down[k])
        if len(idx) < 2:
            continue
        xy = point[k, idx, :2]
        hull = support_polygon(xy)
        z = [point[k, idx[int(np.argmin(np.linalg.norm(xy - v, axis=1)))], 2] for v in hull]
        verts = np.c_[hull, z] + [0, 0, 0.002]
        m = len(verts) if len(verts) > 2 else 1
        for e in range(min(m, 4)):
            edges[k, e] = verts[e], verts[(e + 1) % len(verts)]
            shown[k, e] = True
    for e in range(4):
        a, b = edges[:, e, 0], edges[:, e, 1]
        length = np.maximum(np.linalg.norm(b - a, axis=1), 1e-4)
        path = f"{root}/support/edge{e}"
        out.append(_set_object(path, g.Cylinder(1.0, 0.003), _material(_COLOURS["support"])))
        clips.add(path, position=(a + b) / 2, quaternion=_y_to(b - a),
                  scale=np.c_[np.ones(n), length, np.ones(n)], visible=shown[:, e])  # fmt: skip

    # ZMP
    path = f"{root}/zmp/point"
    out.append(_set_object(path, g.Sphere(0.009), _material(_COLOURS["zmp"])))
    zmp_pos = np.c_[np.where(zmp_valid[:, None], zmp, com[:, :2]), gz + 0.004]
    clips.add(path, position=zmp_pos, visible=zmp_valid)

    # contact forces: shaft and head of one arrow per foot
    for i, leg in enumerate(LEGS):
        f = force[:, i]
        mag = np.linalg.norm(f, axis=1)
        length = np.maximum(mag * FORCE_SCALE, 1e-4)
        u = _y_to(f)
        base = point[:, i]
        tip = base + f * FORCE_SCALE
        path = f"{root}/forces/{leg}/shaft"
        out.append(
            _set_object(path, g.Cylinder(1.0, 0.0025), _material(_COLOURS["force"], 0.9, True))
        )
        clips.add(path, position=(base + tip) / 2, quaternion=u, visible=mag > _MIN_ARROW,
                  scale=np.c_[np.ones(n), length, np.ones(n)])  # fmt: skip
        path = f"{root}/forces/{leg}/head"
        head = g.Cylinder(0.014, radiusTop=0.0, radiusBottom=0.006)
        out.append(_set_object(path, head, _material(_COLOURS["force"], 0.9, True)))
        clips.add(path, position=tip, quaternion=u, visible=mag > _MIN_ARROW)

    # the tracked point's paths
    out.append(_line(f"{root}/paths/reference", run.reference, _COLOURS["reference"]))
    out.append(_line(f"{root}/paths/actual", run.actual, _COLOURS["actual"]))
    if run.com_tracked:  # and their ground projections, as the figures draw a COM's paths
        z = float(np.nanmedian(run.ground_z)) + 0.0015
        for name in ("reference", "actual"):
            flat = np.array(getattr(run, name), dtype=float)
            flat[:, 2] = z
            out.append(_line(f"{root}/paths/{name}_ground", flat, _COLOURS[name]))

    # the fall
    if run.fall_time is not None and run.fall_point is not None:
        after = t >= run.fall_time - 1e-9
        p = np.asarray(run.fall_point, dtype=float)
        for name, geometry, offset in (
            ("marker", g.Sphere(0.04), (0.0, 0.0, 0.0)),
            ("pole", g.Cylinder(0.25, 0.004), (0.0, 0.0, 0.125)),
        ):
            path = f"{root}/fall/{name}"
            out.append(_set_object(path, geometry, _material(_COLOURS["fall"], 0.55)))
            pos = np.tile(p + offset, (n, 1))
            quat = np.tile(_X90, (n, 1))
            clips.add(path, position=pos, quaternion=quat, visible=after)
    return out


# ---------------------------------------------------------------------------- the scene
def scene_centre(runs: Sequence[ReplayRun]) -> np.ndarray:
    """(3,) [m] the point the camera orbits: the runs' mean body position (run offsets in)."""
    centres = [np.nanmean(r.x_b, axis=0) + np.array([0.0, k * SPACING, 0.0])
               for k, r in enumerate(runs)]  # fmt: skip
    c = np.mean(centres, axis=0)
    c[2] += 0.03  # a little above the body: the robot stands below the captions
    return c


def frame_times(runs: Sequence[ReplayRun], fps: float) -> np.ndarray:
    """(F,) [s] the common frame times of ``runs``: from 0 to the longest run's duration."""
    start = min(float(r.t[0]) for r in runs)
    n = int(np.floor((common_duration(runs) - start) * fps + 1e-9)) + 1
    return start + np.arange(n) / fps


def scene_commands(runs: Sequence[ReplayRun], fps: float) -> list[Command]:
    """Every command of the replay of ``runs`` (side by side), the animation last.

    The animation is loaded paused at its first frame (``play=False``); the page starts it."""
    t = frame_times(runs, fps)
    clips = _Clips(t - t[0])
    out: list[Command] = [
        commands.SetProperty("visible", False, Path(("Axes",))).lower(),
        commands.SetProperty("visible", False, Path(("Grid",))).lower(),
    ]
    for k, run in enumerate(runs):
        root = f"/replay/run{k}"
        out += _run_commands(run, root, t, clips, 0.95 * SPACING if len(runs) > 1 else 1.2)
        out.append(_translation(root, (0.0, k * SPACING, 0.0)))
    out.append(commands.SetAnimation(clips.animation, play=False, repetitions=1).lower())
    return out
