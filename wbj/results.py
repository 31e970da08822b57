"""The result of one simulated case: raw logs, derived time series and scalar metrics.

:class:`SimResult` is what ``wbj.simulate`` returns. Build it with :meth:`SimResult.from_logs`,
which computes every metric from the raw logs (so the metrics can always be recomputed from a
saved file, :meth:`SimResult.recomputed`). :meth:`SimResult.to_csv` writes one wide CSV of the
time series (units in the column names) and a JSON sidecar of the scalars, each file written
whole (temporary file in the same directory, then ``os.replace``).

Metric window: every scalar metric uses the samples with ``t <= duration`` and ``t < fall_time``
(:func:`wbj.metrics.end_index`); nothing after a fall or after the commanded trajectory is
averaged in. The time series themselves are kept whole.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from wbj import metrics
from wbj.io import write_text
from wbj.metrics._validate import as_array, as_bool_array
from wbj.model import JOINT_NAMES, LEGS

if TYPE_CHECKING:
    from wbj.cases import Case

_OUTSIDE_RUNS = ("wbj.replay",)
"""Imported by :meth:`SimResult.to_html` only, which no run calls: out of the runs' code closure
(:mod:`wbj.experiments.study.keys`)."""

__all__ = ["FORMAT_VERSION", "SimResult", "metrics_from_logs"]

FORMAT_VERSION = 3
_XYZ = ("x", "y", "z")

# Array fields: name -> (per-sample shape, CSV column names). Order = CSV column order.
_SERIES: dict[str, tuple[tuple[int, ...], list[str]]] = {
    "t": ((), ["t_s"]),
    "desired": ((3,), [f"desired_{a}_m" for a in _XYZ]),
    "actual": ((3,), [f"actual_{a}_m" for a in _XYZ]),
    "com": ((3,), [f"com_{a}_m" for a in _XYZ]),
    "com_ground": ((2,), [f"com_ground_{a}_m" for a in _XYZ[:2]]),
    "zmp": ((2,), [f"zmp_{a}_m" for a in _XYZ[:2]]),
    "zmp_valid": ((), ["zmp_valid"]),
    "stability_margin": ((), ["stability_margin_m"]),
    "zmp_margin": ((), ["zmp_margin_m"]),
    "q_a": ((12,), [f"q_a_{j}_rad" for j in JOINT_NAMES]),
    "q_cmd": ((12,), [f"q_cmd_{j}_rad" for j in JOINT_NAMES]),
    "tau": ((12,), [f"tau_{j}_Nm" for j in JOINT_NAMES]),
    "x_b": ((3,), [f"x_b_{a}_m" for a in _XYZ]),
    "body_height": ((), ["body_height_m"]),
    "R_b": ((3, 3), [f"R_b_{i}{j}" for i in range(3) for j in range(3)]),
    "contact_force": ((4, 3), [f"contact_force_{leg}_{a}_N" for leg in LEGS for a in _XYZ]),
    "contact_point": ((4, 3), [f"contact_point_{leg}_{a}_m" for leg in LEGS for a in _XYZ]),
    "non_foot_contact": ((), ["non_foot_contact"]),
}
_BOOL_SERIES = ("zmp_valid", "non_foot_contact")
_SCALARS = (
    "rms",
    "body_rotation",
    "slip",
    "involvement",
    "max_zmp_com_distance",
    "min_stability_margin",
    "min_zmp_margin",
    "peak_torque_hip_roll",
    "peak_torque_hip_pitch",
    "peak_torque_knee",
    "squeeze_mean",
    "squeeze_end",
)
JOINT_GROUPS = ("hip_roll", "hip_pitch", "knee")  # the three joints of every leg, in leg order


@dataclass(frozen=True, eq=False)
class SimResult:
    """One run of one controller on one case. Arrays are read-only; SI units throughout.

    Identification: ``case_name``, ``controller``, ``stance`` (LEGS order), ``tracked``
    (``"com"`` or the swing leg), ``duration`` [s] (commanded).

    Time series (N samples, ``t = 0`` at the start of the trajectory):
        t (N,) [s]; desired, actual (N, 3) [m]: desired and actual world position of the
        tracked point; com (N, 3) [m]: world COM; com_ground (N, 2) [m]: its ground projection;
        zmp (N, 2) [m]: centre of pressure of the contact forces, meaningful where zmp_valid
        (N,) bool (see :class:`wbj.metrics.CenterOfPressure`); stability_margin (N,) [m]:
        signed distance of com_ground to the support polygon of the feet actually down at that
        sample (:func:`wbj.metrics.stability_margin_series`; positive inside, negative with fewer
        than three feet down); zmp_margin (N,) [m]: the same for the ZMP.

    Raw logs: q_a (N, 12) [rad] measured joints; q_cmd (N, 12) [rad] commanded joints; tau
        (N, 12) [N m] mean servo torque of each period; x_b (N, 3) [m] body origin;
        body_height (N,) [m] body origin above the ground below it; R_b (N, 3, 3)
        world-from-body; contact_force (N, 4, 3) [N] ground force on each foot, world frame;
        contact_point (N, 4, 3) [m]; non_foot_contact (N,) bool (a link other than a foot
        touches the ground).

    Scalars (over the metric window, see the module docstring):
        rms [m] tracking error; fell, fall_time [s] | None, fall_reason | None;
        support_polygon (m, 2) [m]: hull of the stance feet's contact points at t[0] (drawn in
        the figures; the margins use each sample's own polygon);
        body_rotation [rad] RMS rotation from R_b[0]; slip [m] largest stance-foot horizontal
        displacement; involvement [rad] joint path length of the legs not in the task
        (:func:`wbj.metrics.legs_not_in_task`); max_zmp_com_distance [m] over valid ZMP samples
        (``inf`` if none); min_stability_margin, min_zmp_margin [m] (``-inf`` if no valid ZMP);
        end_index: number of samples in the window; fall_options: the thresholds passed to
        :func:`wbj.metrics.detect_fall` (empty = its defaults); torque_limit (12,) [N m] of the
        servos; peak_torque_hip_roll, _hip_pitch, _knee [-]: the largest |tau| / tau_max of that
        joint over the four legs in the window; contact_events: every stance-foot unloading and
        swing-foot touchdown of the whole log (:func:`wbj.metrics.contact_events`), which never
        end the metric window; squeeze_mean, squeeze_end [N]: the stance feet's internal
        horizontal squeeze (:func:`wbj.metrics.internal_squeeze`), its mean over the window and
        over the window's last 100 ms.
    """

    case_name: str
    controller: str
    stance: tuple[str, ...]
    tracked: str
    duration: float
    t: np.ndarray
    desired: np.ndarray
    actual: np.ndarray
    com: np.ndarray
    com_ground: np.ndarray
    zmp: np.ndarray
    zmp_valid: np.ndarray
    stability_margin: np.ndarray
    zmp_margin: np.ndarray
    q_a: np.ndarray
    q_cmd: np.ndarray
    tau: np.ndarray
    x_b: np.ndarray
    body_height: np.ndarray
    R_b: np.ndarray
    contact_force: np.ndarray
    contact_point: np.ndarray
    non_foot_contact: np.ndarray
    support_polygon: np.ndarray
    rms: float
    fell: bool
    fall_time: float | None
    fall_reason: str | None
    body_rotation: float
    slip: float
    involvement: float
    max_zmp_com_distance: float
    min_stability_margin: float
    min_zmp_margin: float
    peak_torque_hip_roll: float
    peak_torque_hip_pitch: float
    peak_torque_knee: float
    squeeze_mean: float
    squeeze_end: float
    end_index: int
    torque_limit: tuple[float, ...]
    contact_events: tuple[metrics.ContactEvent, ...]
    fall_options: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        t = as_array(self.t, "t", (None,))
        n = len(t)
        if n == 0:
            raise ValueError("a SimResult needs at least one sample")
        for name, (shape, _) in _SERIES.items():
            full = (n, *shape)
            if name in _BOOL_SERIES:
                arr = as_bool_array(getattr(self, name), name, full).copy()
            else:
                arr = as_array(getattr(self, name), name, full).copy()
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        poly = as_array(self.support_polygon, "support_polygon", (None, 2)).copy()
        poly.setflags(write=False)
        object.__setattr__(self, "support_polygon", poly)
        object.__setattr__(self, "stance", tuple(self.stance))
        object.__setattr__(self, "fall_options", dict(self.fall_options))
        limit = tuple(float(v) for v in self.torque_limit)
        if len(limit) != 12 or not all(math.isfinite(v) and v > 0 for v in limit):
            raise ValueError(f"torque_limit must be 12 finite values > 0 [N m], got {limit}")
        object.__setattr__(self, "torque_limit", limit)
        object.__setattr__(
            self, "contact_events", tuple(metrics.ContactEvent(*e) for e in self.contact_events)
        )
        if not 1 <= int(self.end_index) <= n:
            raise ValueError(f"end_index must be in 1..{n}, got {self.end_index}")
        if bool(self.fell) != (self.fall_time is not None):
            raise ValueError("fall_time must be given exactly when fell is True")

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_logs(
        cls,
        case: Case,
        controller: str,
        *,
        t: np.ndarray,
        desired: np.ndarray,
        actual: np.ndarray,
        com: np.ndarray,
        q_a: np.ndarray,
        q_cmd: np.ndarray,
        tau: np.ndarray,
        x_b: np.ndarray,
        body_height: np.ndarray,
        R_b: np.ndarray,
        contact_force: np.ndarray,
        contact_point: np.ndarray,
        non_foot_contact: np.ndarray,
        torque_limit: Sequence[float],
        fall_options: Mapping[str, float] | None = None,
    ) -> SimResult:
        """Compute every derived series and metric from the raw logs of a run of ``case``.

        Shapes as in the class docstring; ``desired`` is the absolute desired position of the
        tracked point (start point + ``case.trajectory(t)``). ``fall_options`` are keyword
        thresholds for :func:`wbj.metrics.detect_fall`.
        """
        return cls(
            **metrics_from_logs(
                case_name=case.name,
                controller=controller,
                stance=case.stance,
                tracked=case.tracked,
                duration=case.duration,
                t=t,
                desired=desired,
                actual=actual,
                com=com,
                q_a=q_a,
                q_cmd=q_cmd,
                tau=tau,
                x_b=x_b,
                body_height=body_height,
                R_b=R_b,
                contact_force=contact_force,
                contact_point=contact_point,
                non_foot_contact=non_foot_contact,
                torque_limit=torque_limit,
                fall_options=fall_options,
            )
        )

    def recomputed(self) -> SimResult:
        """A new result with every metric recomputed from this result's raw logs."""
        raw = ("t", "desired", "actual", "com", "q_a", "q_cmd", "tau", "x_b", "body_height", "R_b")
        raw += ("contact_force", "contact_point", "non_foot_contact", "torque_limit")
        return SimResult(
            **metrics_from_logs(
                case_name=self.case_name,
                controller=self.controller,
                stance=self.stance,
                tracked=self.tracked,
                duration=self.duration,
                fall_options=self.fall_options,
                **{k: getattr(self, k) for k in raw},
            )
        )

    # ------------------------------------------------------------------ tables
    def summary_row(self) -> dict[str, Any]:
        """One row of the summary table: identification and scalar metrics, units in the keys."""
        return {
            "case": self.case_name,
            "controller": self.controller,
            "rms_m": self.rms,
            "fell": self.fell,
            "fall_time_s": self.fall_time,
            "fall_reason": self.fall_reason,
            "body_rotation_rms_rad": self.body_rotation,
            "max_stance_slip_m": self.slip,
            "involvement_rad": self.involvement,
            "max_zmp_com_distance_m": self.max_zmp_com_distance,
            "min_com_margin_m": self.min_stability_margin,
            "min_zmp_margin_m": self.min_zmp_margin,
            **{f"peak_torque_{g}": getattr(self, f"peak_torque_{g}") for g in JOINT_GROUPS},
            "squeeze_mean_N": self.squeeze_mean,
            "squeeze_end_N": self.squeeze_end,
            "contact_events": metrics.contact_events_text(self.contact_events),
        }

    # ------------------------------------------------------------------ files
    @staticmethod
    def sidecar_path(path: str | os.PathLike[str]) -> Path:
        """The JSON sidecar that goes with CSV ``path``: same name, suffix ``.json``."""
        return Path(path).with_suffix(".json")

    def to_csv(self, path: str | os.PathLike[str]) -> None:
        """Write the time series to CSV ``path`` and the scalars to its ``.json`` sidecar.

        CSV: one row per sample, the columns of ``_SERIES`` (e.g. ``t_s``, ``desired_x_m``,
        ``q_a_FL_knee_rad``, ``R_b_01``, ``contact_force_BR_z_N``; booleans as 0/1), floats in
        shortest round-trip form so :meth:`from_csv` gives back the same bits. Each file is
        written to a temporary file in its directory and moved into place with ``os.replace``:
        a failure leaves no partial file (an existing file is kept as it was).
        """
        csv_path = Path(path)
        meta = self._meta()
        text_json = json.dumps(meta, indent=2, allow_nan=True) + "\n"
        text_csv = self._csv_text()
        write_text(self.sidecar_path(csv_path), text_json)
        write_text(csv_path, text_csv)

    def to_html(
        self,
        path: str | os.PathLike[str],
        fps: float = 30.0,
        *,
        engine: str | None = None,
        robot: str | None = None,
    ) -> Path:
        """Write a self-contained 3D replay of this run to HTML ``path``, ``fps`` frames per
        second of robot time; ``engine``, ``robot`` name them in its caption. A thin door to
        :func:`wbj.replay.to_html` (imported here, on use: the replay module reads results)."""
        from wbj.replay import to_html

        return to_html(self, path, fps, engine=engine, robot=robot)

    @classmethod
    def from_csv(cls, path: str | os.PathLike[str]) -> SimResult:
        """Read a result written by :meth:`to_csv` (the CSV and its JSON sidecar)."""
        csv_path = Path(path)
        meta = json.loads(cls.sidecar_path(csv_path).read_text())
        if meta.get("format_version") != FORMAT_VERSION:
            raise ValueError(
                f"{csv_path}: format_version {meta.get('format_version')!r}, "
                f"expected {FORMAT_VERSION}"
            )
        frame = pd.read_csv(csv_path)
        expected = [c for _, cols in _SERIES.values() for c in cols]
        if list(frame.columns) != expected:
            missing = sorted(set(expected) - set(frame.columns))
            extra = sorted(set(frame.columns) - set(expected))
            raise ValueError(f"{csv_path}: unexpected columns (missing {missing}, extra {extra})")
        n = len(frame)
        arrays: dict[str, np.ndarray] = {}
        for name, (shape, cols) in _SERIES.items():
            values = frame[cols].to_numpy(dtype=float)
            if name in _BOOL_SERIES:
                arrays[name] = as_bool_array(values[:, 0], name, (n,))
            else:
                arrays[name] = values.reshape((n, *shape))
        scalars = {k: float(meta[k]) for k in _SCALARS}
        return cls(
            case_name=meta["case_name"],
            controller=meta["controller"],
            stance=tuple(meta["stance"]),
            tracked=meta["tracked"],
            duration=float(meta["duration"]),
            support_polygon=np.array(meta["support_polygon"], dtype=float).reshape(-1, 2),
            fell=bool(meta["fell"]),
            fall_time=None if meta["fall_time"] is None else float(meta["fall_time"]),
            fall_reason=meta["fall_reason"],
            end_index=int(meta["end_index"]),
            fall_options=meta.get("fall_options", {}),
            torque_limit=tuple(meta["torque_limit"]),
            contact_events=tuple(tuple(e) for e in meta["contact_events"]),
            **scalars,
            **arrays,
        )

    def _csv_text(self) -> str:
        """The CSV text of :meth:`_frame`, formatted column by column with ``repr`` (the shortest
        round-trip form, as pandas writes it, at about half of ``DataFrame.to_csv``'s cost)."""
        frame = self._frame()
        cells = [
            list(map(str, col.tolist())) if col.dtype == np.int8 else list(map(repr, col.tolist()))
            for col in (frame[c].to_numpy() for c in frame.columns)
        ]
        rows = map(",".join, zip(*cells, strict=True))
        return ",".join(frame.columns) + "\n" + "\n".join(rows) + "\n"

    def _frame(self) -> pd.DataFrame:
        n = len(self.t)
        columns: dict[str, np.ndarray] = {}
        for name, (_, cols) in _SERIES.items():
            arr = np.asarray(getattr(self, name)).reshape(n, len(cols))
            if name in _BOOL_SERIES:
                arr = arr.astype(np.int8)
            for j, col in enumerate(cols):
                columns[col] = arr[:, j]
        return pd.DataFrame(columns)

    def _meta(self) -> dict[str, Any]:
        meta: dict[str, Any] = {
            "format_version": FORMAT_VERSION,
            "case_name": self.case_name,
            "controller": self.controller,
            "stance": list(self.stance),
            "tracked": self.tracked,
            "duration": self.duration,
            "fell": bool(self.fell),
            "fall_time": self.fall_time,
            "fall_reason": self.fall_reason,
            "end_index": int(self.end_index),
            "support_polygon": self.support_polygon.tolist(),
            "fall_options": dict(self.fall_options),
            "torque_limit": list(self.torque_limit),
            "contact_events": [list(e) for e in self.contact_events],
            "units": {
                "torque_limit": "N m",
                "contact_events": "leg, kind, start s, duration s, peak normal force N",
                "duration": "s",
                "fall_time": "s",
                "rms": "m",
                "body_rotation": "rad",
                "slip": "m",
                "involvement": "rad",
                "max_zmp_com_distance": "m",
                "min_stability_margin": "m",
                "min_zmp_margin": "m",
                "support_polygon": "m",
                "squeeze_mean": "N",
                "squeeze_end": "N",
            },
        }
        meta.update({k: float(getattr(self, k)) for k in _SCALARS})
        return meta


def metrics_from_logs(
    *,
    case_name: str,
    controller: str,
    stance: Sequence[str],
    tracked: str,
    duration: float,
    t: np.ndarray,
    desired: np.ndarray,
    actual: np.ndarray,
    com: np.ndarray,
    q_a: np.ndarray,
    q_cmd: np.ndarray,
    tau: np.ndarray,
    x_b: np.ndarray,
    body_height: np.ndarray,
    R_b: np.ndarray,
    contact_force: np.ndarray,
    contact_point: np.ndarray,
    non_foot_contact: np.ndarray,
    torque_limit: Sequence[float],
    fall_options: Mapping[str, float] | None = None,
) -> dict[str, Any]:
    """Every field of a :class:`SimResult`, computed from the raw logs (shapes: see the class).

    Steps: fall = :func:`~wbj.metrics.detect_fall` (tilt, non-foot contact, body height);
    contact events of the stance and swing feet on ``contact_force[..., 2]`` (they do not end
    the window); window ``k = end_index(t, fall.time, duration)``; ZMP =
    centre of pressure of all four feet; margins of the COM projection and the ZMP to the
    support polygon of the feet down at each sample (``support_polygon``, the stance feet's hull
    at ``t[0]``, is kept for the figures); then rms, body rotation, slip, involvement, peak
    torque ratios and the internal squeeze on ``[:k]``.
    """
    idx = metrics.stance_indices(list(stance))
    legs = tuple(LEGS[i] for i in idx)
    ts = as_array(t, "t", (None,))
    n = len(ts)
    des = as_array(desired, "desired", (n, 3))
    act = as_array(actual, "actual", (n, 3))
    com_ = as_array(com, "com", (n, 3))
    qa = as_array(q_a, "q_a", (n, 12))
    R = as_array(R_b, "R_b", (n, 3, 3))
    f = as_array(contact_force, "contact_force", (n, 4, 3))
    c = as_array(contact_point, "contact_point", (n, 4, 3))
    nfc = as_bool_array(non_foot_contact, "non_foot_contact", (n,))
    torque = as_array(tau, "tau", (n, 12))
    height = as_array(body_height, "body_height", (n,))
    limit = np.asarray(torque_limit, dtype=float)
    if limit.shape != (12,) or not np.all(limit > 0):
        raise ValueError(f"torque_limit must be 12 values > 0 [N m], got {torque_limit}")
    options = dict(fall_options or {})

    fall = metrics.detect_fall(ts, R, nfc, height, **options)
    k = metrics.end_index(ts, fall.time, duration)
    events = metrics.contact_events(ts, f[:, :, 2], legs)
    ratio = np.abs(torque[:k]) / limit  # (k, 12)
    peak = {f"peak_torque_{g}": float(ratio[:, j::3].max()) for j, g in enumerate(JOINT_GROUPS)}

    cop = metrics.center_of_pressure(f, c)
    com_ground = com_[:, :2].copy()
    poly = metrics.support_polygon(c[0, idx, :2])
    margin = metrics.stability_margin_series(com_ground, f, c)
    zmp_margin = metrics.stability_margin_series(cop.xy, f, c)
    squeeze_mean, squeeze_end = metrics.squeeze_summary(ts, metrics.internal_squeeze(f, idx), k)

    valid = cop.valid[:k]
    if valid.any():
        dist = np.linalg.norm(cop.xy[:k][valid] - com_ground[:k][valid], axis=1)
        max_dist = float(dist.max())
        min_zmp_margin = float(zmp_margin[:k][valid].min())
    else:
        max_dist, min_zmp_margin = math.inf, -math.inf

    return {
        "case_name": case_name,
        "controller": controller,
        "stance": legs,
        "tracked": tracked,
        "duration": float(duration),
        "t": ts,
        "desired": des,
        "actual": act,
        "com": com_,
        "com_ground": com_ground,
        "zmp": cop.xy,
        "zmp_valid": cop.valid,
        "stability_margin": margin,
        "zmp_margin": zmp_margin,
        "q_a": qa,
        "q_cmd": q_cmd,
        "tau": torque,
        "x_b": x_b,
        "body_height": height,
        "R_b": R,
        "contact_force": f,
        "contact_point": c,
        "non_foot_contact": nfc,
        "support_polygon": poly,
        "rms": metrics.rms_error(des[:k], act[:k]),
        "fell": fall.fell,
        "fall_time": fall.time,
        "fall_reason": fall.reason,
        "body_rotation": metrics.body_rotation_rms(R[:k], R[0]),
        "slip": metrics.stance_slip(c[:k], legs),
        "involvement": metrics.involvement(qa[:k], metrics.legs_not_in_task(legs, tracked)),
        "max_zmp_com_distance": max_dist,
        "min_stability_margin": float(margin[:k].min()),
        "min_zmp_margin": min_zmp_margin,
        **peak,
        "squeeze_mean": squeeze_mean,
        "squeeze_end": squeeze_end,
        "end_index": k,
        "torque_limit": tuple(float(v) for v in limit),
        "contact_events": events,
        "fall_options": options,
    }
