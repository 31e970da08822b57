"""Fall detection on simulation logs: excessive tilt, non-foot contact, or a stance foot lost."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from wbj.metrics._validate import as_array, as_bool_array, same_length

MAX_TILT = math.pi / 4  # [rad] 45°
"""Body tilt (angle between the body z axis and world up) above which the robot has fallen [rad].

Twice the largest intended tilt of the paper cases (case 4 asks for ≈ 0.24 rad of pitch) and far
past the ≈ 14° at which the COM (0.135 m up) passes over the nearest edge of the support triangle
(0.033 m from its centroid): a body tilted 45° is falling over, not balancing."""

MIN_STANCE_NORMAL_FORCE = 0.5  # [N]
"""A stance foot whose normal force is below this has lost contact [N].

A loaded foot carries about a third (three feet) or a quarter (four) of the 27 N weight, 7–9 N;
0.5 N is ≈ 6 % of that, well clear of the load changes of a weight shift, while a foot in the
air reads ≈ 0."""

MAX_LOST_CONTACT_TIME = 0.1  # [s]
"""How long [s] a stance foot may stay below :data:`MIN_STANCE_NORMAL_FORCE` before it is lost.

A spring-damper contact chatters for a few milliseconds after an impact; 0.1 s (100 ticks at
1 kHz) is far longer, and long enough for a foot to rise ≈ 5 cm off the ground in free fall, yet
short against the cases (1-15 s). Losing a stance foot breaks every Jacobian's stance-foot-fixed
assumption and, with three feet, removes the support triangle."""


@dataclass(frozen=True)
class Fall:
    """Outcome of :func:`detect_fall`.

    Attributes:
        fell: whether any criterion triggered.
        time: when the earliest criterion started to hold [s] (``None`` if not fell). For a lost
            stance foot this is the instant its force dropped below the threshold, not the moment
            the loss was confirmed, so that the metric window (samples before ``time``,
            :func:`~wbj.metrics.end_index`) holds no unsupported sample.
        reason: human-readable cause (``None`` if not fell).
        index: sample index of ``time`` in ``t`` (``None`` if not fell).
    """

    fell: bool
    time: float | None = None
    reason: str | None = None
    index: int | None = None


def body_tilt(R_b: np.ndarray) -> np.ndarray:
    """Angle [rad] between the body z axis and world up, shape (N,), for ``R_b`` (N, 3, 3)."""
    R = as_array(R_b, "R_b", (None, 3, 3))
    return np.arccos(np.clip(R[:, 2, 2], -1.0, 1.0))


def detect_fall(
    t: np.ndarray,
    R_b: np.ndarray,
    non_foot_contact: np.ndarray,
    stance_normal_force: np.ndarray,
    *,
    max_tilt: float = MAX_TILT,
    min_normal_force: float = MIN_STANCE_NORMAL_FORCE,
    max_lost_contact_time: float = MAX_LOST_CONTACT_TIME,
    stance_names: Sequence[str] | None = None,
) -> Fall:
    """Whether, when and why the robot fell; the earliest of three criteria wins.

    1. tilt: ``body_tilt(R_b) > max_tilt`` (see :data:`MAX_TILT`);
    2. non-foot contact: any sample with ``non_foot_contact`` true (body, hip or leg link
       touching the ground);
    3. lost stance foot: a stance foot's normal force below ``min_normal_force`` on every sample
       for at least ``max_lost_contact_time`` (see :data:`MIN_STANCE_NORMAL_FORCE`,
       :data:`MAX_LOST_CONTACT_TIME`); reported at the start of that interval. A loss that is
       still shorter than ``max_lost_contact_time`` when the log ends is not a fall.

    Args:
        t: sample times [s], shape (N,), strictly increasing.
        R_b: world-from-body rotations, shape (N, 3, 3).
        non_foot_contact: shape (N,), bool.
        stance_normal_force: normal force on each stance foot [N], shape (N, k), k >= 1.
        stance_names: the k stance legs' names, for the reason string.

    Raises:
        ValueError: wrong shapes, non-finite values, non-increasing ``t``, bad thresholds.
    """
    ts = as_array(t, "t", (None,))
    R = as_array(R_b, "R_b", (None, 3, 3))
    nfc = as_bool_array(non_foot_contact, "non_foot_contact", (None,))
    fz = as_array(stance_normal_force, "stance_normal_force", (None, None))
    n = same_length(t=ts, R_b=R, non_foot_contact=nfc, stance_normal_force=fz)
    if n == 0:
        raise ValueError("detect_fall needs at least one sample, got N = 0")
    if np.any(np.diff(ts) <= 0):
        raise ValueError("t must be strictly increasing")
    for name, v in (
        ("max_tilt", max_tilt),
        ("min_normal_force", min_normal_force),
        ("max_lost_contact_time", max_lost_contact_time),
    ):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be finite and > 0, got {v}")
    k = fz.shape[1]
    names = (
        list(stance_names) if stance_names is not None else [f"stance foot {j}" for j in range(k)]
    )
    if len(names) != k:
        raise ValueError(f"stance_names has {len(names)} names for {k} force columns")

    candidates: list[tuple[int, str]] = []
    tilt = body_tilt(R)
    over = np.flatnonzero(tilt > max_tilt)
    if over.size:
        i = int(over[0])
        candidates.append(
            (i, f"body tilt {math.degrees(tilt[i]):.1f}° > {math.degrees(max_tilt):.1f}°")
        )
    touch = np.flatnonzero(nfc)
    if touch.size:
        candidates.append((int(touch[0]), "non-foot contact with the ground"))
    for j in range(k):
        lost = _first_long_run(ts, fz[:, j] < min_normal_force, max_lost_contact_time)
        if lost is not None:
            candidates.append(
                (
                    lost,
                    f"{names[j]} lost contact (normal force < {min_normal_force:g} N "
                    f"for >= {max_lost_contact_time:g} s)",
                )
            )
    if not candidates:
        return Fall(fell=False)
    i, reason = min(candidates, key=lambda c: c[0])
    return Fall(fell=True, time=float(ts[i]), reason=reason, index=i)


def _first_long_run(t: np.ndarray, below: np.ndarray, duration: float) -> int | None:
    """Start index of the first run of ``below`` spanning at least ``duration`` [s] of ``t``."""
    if not below.any():
        return None
    padded = np.concatenate([[False], below, [False]])
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    starts, stops = edges[0::2], edges[1::2] - 1  # inclusive
    span = t[stops] - t[starts]
    ok = np.flatnonzero(span >= duration - 1e-9)
    return int(starts[ok[0]]) if ok.size else None
