"""Fall detection on simulation logs: excessive tilt, non-foot contact, or a collapsed body.

A stance foot that unloads, or a swing foot that touches down, is not a fall: it is a contact
event (:mod:`wbj.metrics.contact_events`), recorded and reported beside the metrics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wbj.metrics._validate import as_array, as_bool_array, same_length

MAX_TILT = math.pi / 4  # [rad] 45°
"""Body tilt (angle between the body z axis and world up) above which the robot has fallen [rad].

Twice the largest intended tilt of the paper cases (case 4 asks for ≈ 0.24 rad of pitch) and far
past the ≈ 14° at which the COM (0.135 m up) passes over the nearest edge of the support triangle
(0.033 m from its centroid): a body tilted 45° is falling over, not balancing."""

MIN_BODY_HEIGHT = 0.07  # [m]
"""Body origin height above the ground below it under which the robot has fallen [m].

About half the standing height (0.135 m of foot depth plus the foot radius): the paper's cases
move the body by a few centimetres at most, while a body this low has collapsed onto its legs."""


@dataclass(frozen=True)
class Fall:
    """Outcome of :func:`detect_fall`.

    Attributes:
        fell: whether any criterion triggered.
        time: when the earliest criterion started to hold [s] (``None`` if not fell); the
            metric window (:func:`~wbj.metrics.end_index`) ends just before it.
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
    body_height: np.ndarray,
    *,
    max_tilt: float = MAX_TILT,
    min_body_height: float = MIN_BODY_HEIGHT,
) -> Fall:
    """Whether, when and why the robot fell; the earliest of three criteria wins.

    1. tilt: ``body_tilt(R_b) > max_tilt`` (see :data:`MAX_TILT`);
    2. non-foot contact: any sample with ``non_foot_contact`` true (body, hip or leg link
       touching the ground, or one link of the robot touching another; the engines' state does
       not tell the two apart);
    3. collapse: ``body_height < min_body_height`` (see :data:`MIN_BODY_HEIGHT`).

    Args:
        t: sample times [s], shape (N,), strictly increasing.
        R_b: world-from-body rotations, shape (N, 3, 3).
        non_foot_contact: shape (N,), bool.
        body_height: body origin above the ground below it [m], shape (N,).

    Raises:
        ValueError: wrong shapes, non-finite values, non-increasing ``t``, bad thresholds.
    """
    ts = as_array(t, "t", (None,))
    R = as_array(R_b, "R_b", (None, 3, 3))
    nfc = as_bool_array(non_foot_contact, "non_foot_contact", (None,))
    height = as_array(body_height, "body_height", (None,))
    n = same_length(t=ts, R_b=R, non_foot_contact=nfc, body_height=height)
    if n == 0:
        raise ValueError("detect_fall needs at least one sample, got N = 0")
    if np.any(np.diff(ts) <= 0):
        raise ValueError("t must be strictly increasing")
    for name, v in (("max_tilt", max_tilt), ("min_body_height", min_body_height)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be finite and > 0, got {v}")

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
        candidates.append((int(touch[0]), "non-foot contact (with the ground or the robot itself)"))
    low = np.flatnonzero(height < min_body_height)
    if low.size:
        i = int(low[0])
        candidates.append((i, f"body height {height[i]:.3f} m < {min_body_height:g} m"))
    if not candidates:
        return Fall(fell=False)
    i, reason = min(candidates, key=lambda c: c[0])
    return Fall(fell=True, time=float(ts[i]), reason=reason, index=i)
