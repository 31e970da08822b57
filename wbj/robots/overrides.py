"""Replace a URDF's placeholder numbers, each replacement with the source it came from.

``overrides`` maps a field of :data:`FIELDS` to ``(value, source)``: ``value`` a number (every
joint), a sequence of 12 numbers (``q_a`` order) or a mapping from URDF joint name to number
(those joints only); ``source`` a non-empty string saying where the number comes from (a data
sheet, a paper, a measurement). For example::

    wbj.robots.load("solo12", overrides={
        "effort": (2.7, "Grimminger et al. 2020, RA-L, Table I: 2.7 N m peak joint torque"),
        "lower": ({"FL_KFE": -3.0}, "chosen: the knee's cable stop, measured"),
    })

The robot's ``sources[field]`` then holds that string instead of the URDF's path.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

FIELDS = ("lower", "upper", "effort", "velocity", "q_nominal")
"""What may be overridden: joint limits [rad], effort [N m], velocity [rad/s], standing
posture [rad]; each a (12,) array in ``q_a`` order."""


def _values(field: str, value, current: np.ndarray, joint_names: Sequence[str]) -> np.ndarray:
    out = current.astype(float).copy()
    if isinstance(value, Mapping):
        for joint, v in value.items():
            if joint not in joint_names:
                raise ValueError(f"override {field!r}: unknown joint {joint!r}")
            out[list(joint_names).index(joint)] = float(v)
        return out
    arr = np.asarray(value, dtype=float)
    if arr.shape == ():
        return np.full(len(joint_names), float(arr))
    if arr.shape != (len(joint_names),):
        raise ValueError(
            f"override {field!r}: expected a number, {len(joint_names)} numbers or a "
            f"{{joint: number}} mapping, got shape {arr.shape}"
        )
    return arr.copy()


def apply(
    fields: dict[str, np.ndarray],
    sources: dict[str, str],
    joint_names: Sequence[str],
    overrides: Mapping[str, tuple] | None,
) -> tuple[dict[str, np.ndarray], dict[str, str]]:
    """``fields`` and ``sources`` with ``overrides`` applied (the inputs are not changed).

    Raises:
        ValueError: an unknown field or joint, a value of the wrong shape, a missing source,
            or a result that is not finite.
    """
    fields, sources = dict(fields), dict(sources)
    for field, entry in (overrides or {}).items():
        if field not in FIELDS:
            raise ValueError(f"cannot override {field!r}; overridable fields are {FIELDS}")
        if not (isinstance(entry, tuple) and len(entry) == 2):
            raise ValueError(f"override {field!r} must be (value, source), got {entry!r}")
        value, source = entry
        if not isinstance(source, str) or not source.strip():
            raise ValueError(f"override {field!r} needs a source string saying where it comes from")
        new = _values(field, value, fields[field], joint_names)
        if not np.all(np.isfinite(new)):
            raise ValueError(f"override {field!r} must be finite, got {new}")
        fields[field] = new
        sources[field] = source
    return fields, sources
