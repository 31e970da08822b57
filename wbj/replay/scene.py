"""What a replay shows, as arrays: one run (a paper case's :class:`~wbj.results.SimResult` or a
walk's :class:`~wbj.locomotion.walk.WalkResult`) resampled at the replay's frame rate.

A :class:`ReplayRun` knows nothing of how it is drawn (:mod:`wbj.replay.meshcat_scene` turns it
into a scene). Every array is in SI units, world frame, rows in ``wbj.LEGS`` order; ``F`` is the
number of frames. The frame of time ``t`` shows the last logged sample at or before ``t`` (no
interpolation: every picture is a state the simulation had).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from wbj import metrics
from wbj.locomotion.leg import link_frames
from wbj.model import (
    FOOT_POINT_LOWER,
    HIP_PITCH_ORIGIN_HIP,
    HIP_ROLL_ORIGIN_BODY,
    LEG_CYLINDERS,
    LEGS,
)
from wbj.rotations import rot_x
from wbj.sim import TerrainBox

__all__ = [
    "DEFAULT_FPS",
    "DOWN_FORCE",
    "Caption",
    "ReplayRun",
    "leg_segments",
    "run_from_result",
    "run_from_walk",
]

DEFAULT_FPS = 30.0  # [frames per second of robot time]
DOWN_FORCE = 0.5  # [N] a foot whose normal force exceeds this is down (as the contact events)

Caption = tuple[tuple[str, str], ...]
"""``((label, text), ...)``: the lines of a run's caption, in order."""


@dataclass(frozen=True, eq=False)
class ReplayRun:
    """One run, resampled for the replay.

    Attributes:
        title: a short name of the run (shown above its caption).
        caption: :data:`Caption` lines (case, controller, robot, engine, RMS, fall...).
        t: (F,) [s] frame times, from the first sample, ``1 / fps`` apart.
        x_b: (F, 3) [m] body origin; R_b: (F, 3, 3) world-from-body.
        q_a: (F, 12) [rad] measured joints.
        com: (F, 3) [m] COM; ground_z: (F,) [m] ground height under the COM (the feet's mean
            contact height, where the COM's ground projection and the support polygon are drawn).
        contact_point: (F, 4, 3) [m]; contact_force: (F, 4, 3) [N] world frame.
        down: (F, 4) bool, feet down (normal force > :data:`DOWN_FORCE`): the support polygon's
            feet and the stance colour.
        zmp: (F, 2) [m] centre of pressure, meaningful where zmp_valid (F,) bool.
        reference, actual: (M, 3) [m] the tracked point's reference and actual path at every
            logged sample (NaN rows: no reference there, e.g. a walk's open-loop replay).
        fall_time: [s] or None; fall_reason: str or None; fall_point: (3,) [m] the body origin
            at the fall (or None).
        terrain: the static boxes of the terrain (:class:`wbj.sim.TerrainBox`; () on flat ground).
        com_tracked: the tracked point is the COM (its paths are also drawn on the ground, as the
            figures draw them: inside the body they are hard to see).
    """

    title: str
    caption: Caption
    t: np.ndarray
    x_b: np.ndarray
    R_b: np.ndarray
    q_a: np.ndarray
    com: np.ndarray
    ground_z: np.ndarray
    contact_point: np.ndarray
    contact_force: np.ndarray
    down: np.ndarray
    zmp: np.ndarray
    zmp_valid: np.ndarray
    reference: np.ndarray
    actual: np.ndarray
    fall_time: float | None
    fall_reason: str | None
    fall_point: np.ndarray | None
    terrain: tuple[TerrainBox, ...] = ()
    com_tracked: bool = False

    @property
    def duration(self) -> float:
        """[s] time of the last frame."""
        return float(self.t[-1])


# ---------------------------------------------------------------------------- sampling
def frame_indices(t: np.ndarray, fps: float) -> tuple[np.ndarray, np.ndarray]:
    """``(times, index)``: frame times [s] from ``t[0]`` to ``t[-1]`` every ``1 / fps`` s, and
    for each the index of the last sample at or before it. ``t`` (N,) [s], increasing."""
    if not (math.isfinite(fps) and fps > 0):
        raise ValueError(f"fps must be finite and > 0, got {fps}")
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or len(t) == 0:
        raise ValueError("the run has no samples: nothing to replay")
    if not np.all(np.isfinite(t)):
        raise ValueError("the run's sample times are not all finite")
    n = math.floor((t[-1] - t[0]) * fps + 1e-9) + 1
    times = t[0] + np.arange(n) / fps
    index = np.clip(np.searchsorted(t, times + 1e-9, side="right") - 1, 0, len(t) - 1)
    return times, index


def leg_segments(x_b: np.ndarray, R_b: np.ndarray, q_a: np.ndarray) -> np.ndarray:
    """(F, 4, 3, 2, 3) [m] world end points of each leg's three drawn links, per frame: the hip
    link (hip_roll origin to hip_pitch origin), the upper leg (hip_pitch axis to knee axis, its
    collision cylinder of :data:`wbj.model.LEG_CYLINDERS`) and the lower leg from the knee axis
    to the foot centre (its collision cylinder ends ``SHIN_FOOT_GAP`` short of it; drawn whole,
    so that the foot sphere sits on its leg).

    ``x_b`` (F, 3) [m], ``R_b`` (F, 3, 3), ``q_a`` (F, 12) [rad]."""
    x_b, R_b, q_a = (np.asarray(a, dtype=float) for a in (x_b, R_b, q_a))
    n = len(x_b)
    out = np.zeros((n, 4, 3, 2, 3))
    for k in range(n):
        for i, leg in enumerate(LEGS):
            q = q_a[k, 3 * i : 3 * i + 3]
            roll_origin = np.array(HIP_ROLL_ORIGIN_BODY[leg])
            body = [(roll_origin, roll_origin + rot_x(q[0]) @ np.array(HIP_PITCH_ORIGIN_HIP[leg]))]
            frames = link_frames(leg, q)
            for shape in LEG_CYLINDERS[leg]:
                origin, rot = frames[shape.link]
                end = FOOT_POINT_LOWER[leg] if shape.link == "lower_leg" else shape.end
                body.append((origin + rot @ np.array(shape.start), origin + rot @ np.array(end)))
            for j, (a, b) in enumerate(body):
                out[k, i, j, 0] = x_b[k] + R_b[k] @ a
                out[k, i, j, 1] = x_b[k] + R_b[k] @ b
    return out


def feet_world(x_b: np.ndarray, R_b: np.ndarray, q_a: np.ndarray) -> np.ndarray:
    """(F, 4, 3) [m] the foot centres in the world, per frame (shapes as :func:`leg_segments`)."""
    x_b, R_b, q_a = (np.asarray(a, dtype=float) for a in (x_b, R_b, q_a))
    out = np.zeros((len(x_b), 4, 3))
    for k in range(len(x_b)):
        for i, leg in enumerate(LEGS):
            origin, rot = link_frames(leg, q_a[k, 3 * i : 3 * i + 3])["lower_leg"]
            out[k, i] = x_b[k] + R_b[k] @ (origin + rot @ np.array(FOOT_POINT_LOWER[leg]))
    return out


def _ground_z(contact_point: np.ndarray, down: np.ndarray) -> np.ndarray:
    """(F,) [m] mean height of the feet down (all four if none is down)."""
    z = contact_point[:, :, 2]
    w = down.astype(float)
    none = w.sum(axis=1) == 0
    w[none] = 1.0
    return (z * w).sum(axis=1) / w.sum(axis=1)


def _mm(value: float) -> str:
    return "—" if value is None or not math.isfinite(value) else f"{value * 1000:.2f} mm"


def _fall_text(fell: bool, fall_time: float | None, reason: str | None) -> str:
    if not fell or fall_time is None:
        return "no fall"
    return f"FELL at {fall_time:.3f} s: {reason or 'no reason given'}"


# ---------------------------------------------------------------------------- paper cases
def run_from_result(
    result,
    fps: float = DEFAULT_FPS,
    *,
    engine: str | None = None,
    robot: str | None = None,
    title: str | None = None,
) -> ReplayRun:
    """The :class:`ReplayRun` of a :class:`~wbj.results.SimResult` at ``fps`` frames per second.

    ``engine`` and ``robot`` only go into the caption (a SimResult does not record them; the
    drawn robot is always LittleDog's geometry, :mod:`wbj.model`). Raises ``ValueError`` for a
    result with no samples or a bad ``fps``."""
    t = np.asarray(getattr(result, "t", ()), dtype=float)
    times, idx = frame_indices(t, fps)
    force = np.asarray(result.contact_force, dtype=float)
    point = np.asarray(result.contact_point, dtype=float)
    down = force[:, :, 2] > DOWN_FORCE
    caption: Caption = (
        ("case", f"{result.case_name} (tracked: {result.tracked}, {result.duration:g} s)"),
        ("controller", result.controller),
        ("robot", robot or "LittleDog (drawn from wbj.model)"),
        ("engine", engine or "not recorded in the result"),
        ("RMS error", _mm(result.rms)),
        ("fall", _fall_text(result.fell, result.fall_time, result.fall_reason)),
        ("min COM margin", _mm(result.min_stability_margin)),
        ("max ZMP-COM", _mm(result.max_zmp_com_distance)),
        ("body rotation", f"{result.body_rotation:.4f} rad RMS"),
        ("stance slip", _mm(result.slip)),
        ("involvement", f"{result.involvement:.3f} rad"),
        ("stance", " ".join(result.stance)),
    )
    fall_point = None
    if result.fell and result.fall_time is not None:
        k = int(np.clip(np.searchsorted(t, result.fall_time - 1e-12), 0, len(t) - 1))
        fall_point = np.asarray(result.x_b[k], dtype=float).copy()
    return ReplayRun(
        title=title or f"{result.case_name} {result.controller}",
        caption=caption,
        t=times,
        x_b=np.asarray(result.x_b, dtype=float)[idx],
        R_b=np.asarray(result.R_b, dtype=float)[idx],
        q_a=np.asarray(result.q_a, dtype=float)[idx],
        com=np.asarray(result.com, dtype=float)[idx],
        ground_z=_ground_z(point, down)[idx],
        contact_point=point[idx],
        contact_force=force[idx],
        down=down[idx],
        zmp=np.asarray(result.zmp, dtype=float)[idx],
        zmp_valid=np.asarray(result.zmp_valid, dtype=bool)[idx],
        reference=np.asarray(result.desired, dtype=float).copy(),
        actual=np.asarray(result.actual, dtype=float).copy(),
        fall_time=None if not result.fell else result.fall_time,
        fall_reason=None if not result.fell else result.fall_reason,
        fall_point=fall_point,
        com_tracked=result.tracked == "com",
    )


# ---------------------------------------------------------------------------- walks
def run_from_walk(
    result,
    fps: float = DEFAULT_FPS,
    *,
    engine: str | None = None,
    title: str | None = None,
) -> ReplayRun:
    """The :class:`ReplayRun` of a walk (:class:`~wbj.locomotion.walk.WalkResult`) at ``fps``.

    The tracked point is the COM (reference: the commanded COM, NaN during an open-loop replay);
    the ZMP is the centre of pressure of the logged contact forces; the terrain's blocks come
    from ``result.terrain_map``. Needs a trace with joint angles (``trace.q_a``, logged by every
    walk since the replay module). Raises ``ValueError`` for a walk with no samples."""
    trace = result.trace
    t = np.asarray(trace.t, dtype=float)
    times, idx = frame_indices(t, fps)
    if trace.q_a is None:
        raise ValueError("the walk's trace has no joint angles (q_a): it cannot be drawn")
    point = np.asarray(trace.contact_point, dtype=float)
    if trace.contact_force is not None:
        force = np.asarray(trace.contact_force, dtype=float)
    else:  # a trace with normal forces only: vertical arrows
        force = np.zeros((len(t), 4, 3))
        force[:, :, 2] = np.asarray(trace.normal_force, dtype=float)
    down = force[:, :, 2] > DOWN_FORCE
    cop = metrics.center_of_pressure(force, point)
    fall_time = fall_point = fall_reason = None
    if result.fell:  # the first sample the fall rule (wbj.metrics.detect_fall) flags
        fall = metrics.detect_fall(
            t, np.asarray(trace.R_b), np.asarray(trace.non_foot_contact, dtype=bool),
            np.asarray(trace.body_height, dtype=float),
        )  # fmt: skip
        fall_time = float(fall.time) if fall.fell else float(t[-1])
        fall_reason = fall.reason if fall.fell else result.cause
        k = int(np.clip(np.searchsorted(t, fall_time - 1e-12), 0, len(t) - 1))
        fall_point = np.asarray(trace.x_b[k], dtype=float).copy()
    m = result.measures
    terrain_name = (
        result.terrain if result.terrain == "flat" else f"{result.terrain} (seed {result.seed})"
    )
    caption: Caption = (
        ("walk", f"{terrain_name}, {m.steps} of {result.steps_asked} steps"),
        ("controller", f"{result.controller} ({result.option})"),
        ("robot", "LittleDog (drawn from wbj.model)"),
        ("engine", engine or "not recorded in the result"),
        ("distance", f"{m.distance_m * 100:.1f} cm at {m.speed_m_s * 100:.2f} cm/s"),
        ("fall", _fall_text(result.fell, fall_time, fall_reason)),
        ("min COM margin", _mm(m.min_margin_m)),
        ("max stance slip", _mm(m.max_stance_slip_m)),
        ("stopped", result.cause or "no: every step done"),
    )
    boxes = getattr(result.terrain_map, "boxes", None)
    return ReplayRun(
        title=title or f"walk {result.terrain} {result.controller}",
        caption=caption,
        t=times,
        x_b=np.asarray(trace.x_b, dtype=float)[idx],
        R_b=np.asarray(trace.R_b, dtype=float)[idx],
        q_a=np.asarray(trace.q_a, dtype=float)[idx],
        com=np.asarray(trace.com, dtype=float)[idx],
        ground_z=_ground_z(point, down)[idx],
        contact_point=point[idx],
        contact_force=force[idx],
        down=down[idx],
        zmp=cop.xy[idx],
        zmp_valid=np.asarray(cop.valid, dtype=bool)[idx],
        reference=np.asarray(trace.com_ref, dtype=float).copy(),
        actual=np.asarray(trace.com, dtype=float).copy(),
        fall_time=fall_time,
        fall_reason=fall_reason,
        fall_point=fall_point,
        terrain=tuple(boxes()) if boxes is not None else (),
        com_tracked=True,
    )


def common_duration(runs: Sequence[ReplayRun]) -> float:
    """[s] the longest run's duration (shorter runs hold their last frame)."""
    return max(r.duration for r in runs)
