"""SimResult: metrics from synthetic logs, truncation at a fall, CSV/JSON round trip, atomicity."""

from __future__ import annotations

import json
import math
import os

import numpy as np
import pytest

from wbj import cases, metrics, model
from wbj.results import SimResult


def _rot_y(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def synthetic_logs(case, n=401, seed=0, fall_at=None):
    """Logs of a made-up run: tracking with a small noisy error; optional tilt-over at fall_at."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, case.duration, n)
    start = np.array([*cases.nominal_support_centroid(case.stance), 0.13])
    p, _ = case.desired(t)
    desired = start + p
    actual = desired + 0.002 * rng.standard_normal((n, 3))
    feet = cases.nominal_feet_body() + np.array([0.0, 0.0, 0.146])
    contact_point = np.broadcast_to(feet, (n, 4, 3)).copy()
    contact_point[:, :, :2] += 1e-4 * rng.standard_normal((n, 4, 2))
    contact_force = np.zeros((n, 4, 3))
    idx = [cases.LEGS.index(leg) for leg in case.stance]
    contact_force[:, idx, 2] = 27.0 / len(idx) + 0.1 * rng.standard_normal((n, len(idx)))
    R = np.array([_rot_y(0.01 * math.sin(ti)) for ti in t])
    if fall_at is not None:
        late = t > fall_at
        R[late] = [_rot_y(3.0 * (ti - fall_at)) for ti in t[late]]
        fallen = t > fall_at + metrics.MAX_TILT / 3.0  # tilted past 45°
        actual[fallen] += np.array([0.5, 0.0, -0.1])  # a huge error once fallen
    q_a = 0.1 * rng.standard_normal((n, 12)).cumsum(axis=0) / n
    return {
        "t": t,
        "desired": desired,
        "actual": actual,
        "com": actual if case.tracked == "com" else np.tile([*start[:2], 0.13], (n, 1)),
        "q_a": q_a,
        "q_cmd": q_a + 1e-3,
        "tau": 0.3 * np.sin(t)[:, None] * np.linspace(0.5, 1.0, 12),
        "x_b": actual + np.array([0.0, 0.0, 0.01]),
        "body_height": actual[:, 2] + 0.01,
        "torque_limit": tuple(model.TORQUE_LIMIT),
        "R_b": R,
        "contact_force": contact_force,
        "contact_point": contact_point,
        "non_foot_contact": np.zeros(n, dtype=bool),
    }


@pytest.fixture(scope="module")
def result():
    case = cases.paper_case(2)
    return SimResult.from_logs(case, "hybrid", **synthetic_logs(case))


def test_from_logs_metrics(result):
    assert result.case_name == "case2" and result.controller == "hybrid"
    assert not result.fell and result.fall_time is None and result.fall_reason is None
    assert result.end_index == len(result.t)
    assert result.rms == pytest.approx(0.002 * math.sqrt(3), rel=0.1)
    assert result.rms == metrics.rms_error(result.desired, result.actual)
    assert result.support_polygon.shape == (3, 2)
    assert result.zmp.shape == (len(result.t), 2) and result.zmp_valid.all()
    assert result.stability_margin.shape == (len(result.t),)
    assert result.min_stability_margin > 0.01
    assert 0 < result.body_rotation < 0.01
    assert 0 < result.slip < 1e-3
    # COM task with a raised foot: involvement = path length of the FR leg's joints
    fr = result.q_a[:, 3:6]
    assert result.involvement == pytest.approx(np.abs(np.diff(fr, axis=0)).sum())
    # ZMP at the centroid of equal-ish forces vs the COM path: a few cm at most
    assert 0 < result.max_zmp_com_distance < 0.05
    with pytest.raises((AttributeError, TypeError)):
        result.rms = 0.0  # frozen
    with pytest.raises(ValueError):
        result.t[0] = 1.0  # read-only arrays


def test_four_feet_com_task_has_zero_involvement():
    case = cases.paper_case(1)
    r = SimResult.from_logs(case, "partial-ik", **synthetic_logs(case, n=101))
    assert r.involvement == 0.0
    assert r.support_polygon.shape == (4, 2)


def test_metrics_stop_at_the_fall():
    case = cases.paper_case(3)
    logs = synthetic_logs(case, n=1001, fall_at=0.6)
    r = SimResult.from_logs(case, "centering", **logs)
    assert r.fell and "tilt" in r.fall_reason
    assert 0.6 < r.fall_time < 0.6 + metrics.MAX_TILT / 3.0 + 2e-3
    k = r.end_index
    assert r.t[k] == r.fall_time  # the window stops just before the fall
    assert r.rms == metrics.rms_error(logs["desired"][:k], logs["actual"][:k])
    assert r.rms < 0.01  # the 0.5 m error after the fall is not averaged in
    assert r.summary_row()["fell"] is True


def test_summary_row(result):
    row = result.summary_row()
    assert row["case"] == "case2" and row["controller"] == "hybrid"
    assert row["rms_m"] == result.rms and row["fall_time_s"] is None
    assert all(isinstance(k, str) for k in row)


def _bits_equal(a: np.ndarray, b: np.ndarray) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype == bool or b.dtype == bool:
        return a.dtype == b.dtype and np.array_equal(a, b)
    return a.shape == b.shape and np.array_equal(a.view(np.uint64), b.view(np.uint64))


ARRAY_FIELDS = (
    "t desired actual com com_ground zmp zmp_valid stability_margin zmp_margin q_a q_cmd tau x_b "
    "body_height R_b contact_force contact_point non_foot_contact support_polygon"
).split()
SCALAR_FIELDS = (
    "case_name controller stance tracked duration rms fell fall_time fall_reason body_rotation "
    "slip involvement max_zmp_com_distance min_stability_margin min_zmp_margin end_index "
    "peak_torque_hip_roll peak_torque_hip_pitch peak_torque_knee torque_limit contact_events"
).split()


@pytest.mark.parametrize("fall_at", [None, 0.5])
def test_csv_round_trip_is_bitwise(tmp_path, fall_at):
    case = cases.paper_case(3)
    r = SimResult.from_logs(case, "hybrid", **synthetic_logs(case, n=257, fall_at=fall_at))
    path = tmp_path / "case3_hybrid.csv"
    r.to_csv(path)
    assert sorted(os.listdir(tmp_path)) == ["case3_hybrid.csv", "case3_hybrid.json"]
    header = path.read_text().splitlines()[0].split(",")
    assert header[:4] == ["t_s", "desired_x_m", "desired_y_m", "desired_z_m"]
    assert "contact_force_BR_z_N" in header and "q_a_FL_knee_rad" in header
    back = SimResult.from_csv(path)
    for name in ARRAY_FIELDS:
        assert _bits_equal(getattr(r, name), getattr(back, name)), name
    for name in SCALAR_FIELDS:
        assert getattr(r, name) == getattr(back, name), name
    # the metrics recomputed from the saved trajectories match the saved ones exactly
    again = back.recomputed()
    for name in SCALAR_FIELDS:
        assert getattr(again, name) == getattr(r, name), name
    meta = json.loads(path.with_suffix(".json").read_text())
    assert meta["units"]["rms"] == "m" and meta["rms"] == r.rms


def test_csv_write_is_atomic(tmp_path, monkeypatch, result):
    path = tmp_path / "run.csv"

    def broken_fsync(fd):
        raise OSError("disk full")

    monkeypatch.setattr(os, "fsync", broken_fsync)
    with pytest.raises(OSError, match="disk full"):
        result.to_csv(path)
    assert os.listdir(tmp_path) == []  # no partial file, no temporary left behind
    monkeypatch.undo()
    result.to_csv(path)
    before = path.read_bytes()
    monkeypatch.setattr(os, "fsync", broken_fsync)
    with pytest.raises(OSError):
        result.to_csv(path)
    assert path.read_bytes() == before  # an existing file is kept whole
    assert sorted(os.listdir(tmp_path)) == ["run.csv", "run.json"]


def test_from_csv_rejects_foreign_files(tmp_path, result):
    path = tmp_path / "r.csv"
    result.to_csv(path)
    text = path.read_text().replace("zmp_valid", "zmp_ok", 1)
    path.write_text(text)
    with pytest.raises(ValueError, match="unexpected columns"):
        SimResult.from_csv(path)
    meta = json.loads(path.with_suffix(".json").read_text())
    meta["format_version"] = 99
    path.with_suffix(".json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="format_version"):
        SimResult.from_csv(path)


def test_from_logs_bad_inputs():
    case = cases.paper_case(2)
    logs = synthetic_logs(case, n=11)
    bad = dict(logs, actual=logs["actual"][:, :2])
    with pytest.raises(ValueError, match=r"actual must have shape \(11, 3\)"):
        SimResult.from_logs(case, "hybrid", **bad)
    bad = dict(logs, q_a=np.full((11, 12), np.nan))
    with pytest.raises(ValueError, match="q_a has 132 non-finite"):
        SimResult.from_logs(case, "hybrid", **bad)
    bad = dict(logs, t=logs["t"][::-1].copy())
    with pytest.raises(ValueError, match="strictly increasing"):
        SimResult.from_logs(case, "hybrid", **bad)


# ------------------------------------------------------------------ margins by hand
def test_margins_use_the_feet_down_at_each_sample():
    """Corrected rule (issue 18): the COM and ZMP margins are against the polygon of the feet
    that carry load at that sample, not the stance feet at t = 0. On four feet with the BR
    foot unloaded for a while, the COM's margin there is its distance to the FL-FR-BL triangle's
    nearest edge (negative if the COM lies outside it), smaller than the rectangle's."""
    case = cases.paper_case(1)
    n = 101
    logs = synthetic_logs(case, n=n)
    feet = cases.nominal_feet_body() + np.array([0.0, 0.0, 0.14])
    logs["contact_point"] = np.broadcast_to(feet, (n, 4, 3)).copy()
    force = np.zeros((n, 4, 3))
    force[:, :, 2] = model.TOTAL_MASS * 9.81 / 4
    force[40:60, 3, 2] = 0.0  # BR unloaded
    logs["contact_force"] = force
    com = np.zeros((n, 3))
    com[:, 0] = np.linspace(-0.03, 0.03, n)  # along x through the centre
    com[:, 1] = -0.01
    logs["com"] = com
    r = SimResult.from_logs(case, "hybrid", **logs)
    rect = metrics.support_polygon(feet[:, :2])
    tri = metrics.support_polygon(feet[:3, :2])
    for k in (10, 90):  # four feet down
        assert r.stability_margin[k] == pytest.approx(metrics.stability_margin(com[k, :2], rect))
    for k in range(40, 60):  # BR up: the triangle FL, FR, BL
        assert r.stability_margin[k] == pytest.approx(metrics.stability_margin(com[k, :2], tri))
        assert r.stability_margin[k] < metrics.stability_margin(com[k, :2], rect)
    assert r.min_stability_margin == pytest.approx(r.stability_margin[40:60].min())
    assert r.min_stability_margin < 0  # the COM at y = -1 cm is outside FL-FR-BL there


def _triangle_logs(weights, swing_force=None, fall_at=None):
    """Logs on the case-2 stance (FL, BL, BR) with the feet fixed and the stance feet's normal
    forces in proportion to ``weights`` (N, 3): the ZMP is then the weighted mean of the feet,
    whose barycentric coordinates are the weights themselves."""
    case = cases.paper_case(2)
    n = len(weights)
    logs = synthetic_logs(case, n=n, fall_at=fall_at)
    feet = cases.nominal_feet_body() + np.array([0.0, 0.0, 0.14])
    logs["contact_point"] = np.broadcast_to(feet, (n, 4, 3)).copy()
    force = np.zeros((n, 4, 3))
    force[:, [0, 2, 3], 2] = model.TOTAL_MASS * 9.81 * np.asarray(weights)
    if swing_force is not None:
        force[:, 1, 2] = swing_force
    logs["contact_force"] = force
    return case, logs, feet[[0, 2, 3], :2]


def _altitudes(tri):
    """Distance of each vertex of a triangle (3, 2) to the opposite edge [m]: 2 area / edge."""
    a, b, c = tri
    area2 = abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
    opposite = [np.linalg.norm(c - b), np.linalg.norm(a - c), np.linalg.norm(b - a)]
    return np.array([area2 / e for e in opposite])


def test_zmp_margin_against_the_hand_computed_triangle():
    """A point with barycentric coordinates (w_1, w_2, w_3) in a triangle lies w_i h_i from the
    edge opposite vertex i (h_i its altitude), so the ZMP margin is min_i w_i h_i, and the run's
    min_zmp_margin is the smallest of these over the window."""
    rng = np.random.default_rng(4)
    w = rng.dirichlet([8.0, 8.0, 8.0], size=60)
    w[17] = [0.05, 0.5, 0.45]  # one sample close to the BL-BR edge
    case, logs, tri = _triangle_logs(w)
    r = SimResult.from_logs(case, "hybrid", **logs)
    assert not r.fell and r.end_index == len(w)
    np.testing.assert_allclose(r.support_polygon[np.lexsort(r.support_polygon.T)],
                               tri[np.lexsort(tri.T)], atol=1e-15)  # fmt: skip
    np.testing.assert_allclose(r.zmp, w @ tri, atol=1e-14)
    expected = (w * _altitudes(tri)).min(axis=1)
    np.testing.assert_allclose(r.zmp_margin, expected, atol=1e-12)
    assert r.min_zmp_margin == pytest.approx(expected[17], abs=1e-12)
    assert r.min_zmp_margin == pytest.approx(expected.min(), abs=1e-12)
    assert r.min_zmp_margin < np.median(expected)  # the smallest, not a typical value


def test_zmp_margin_window_leaves_out_the_fall_and_invalid_samples():
    """A load on the raised foot (FR) makes it a support: the margin is then against the four
    feet's polygon; after the fall, or with almost no load, no sample counts."""
    n = 201
    w = np.full((n, 3), 1.0 / 3.0)
    swing = np.zeros(n)
    swing[190:] = 40.0  # [N] after the fall below: outside the window
    case, logs, tri = _triangle_logs(w, swing_force=swing, fall_at=0.5)
    r = SimResult.from_logs(case, "hybrid", **logs)
    assert r.fell and r.t[r.end_index - 1] < 0.5 + metrics.MAX_TILT / 3.0
    quad = metrics.support_polygon(logs["contact_point"][195, :, :2])
    assert r.zmp_margin[195] == pytest.approx(metrics.stability_margin(r.zmp[195], quad), abs=1e-12)
    centroid_margin = (_altitudes(tri) / 3.0).min()
    assert r.min_zmp_margin == pytest.approx(centroid_margin, abs=1e-12)
    # samples whose total normal force is below MIN_TOTAL_NORMAL_FORCE do not count either
    w2 = np.full((n, 3), 1.0 / 3.0)
    w2[50] = [0.0, 0.0, 1e-4]  # 2.7 mN, all on BR: a vertex, margin 0, but invalid
    case, logs, tri = _triangle_logs(w2)
    r = SimResult.from_logs(case, "hybrid", **logs)
    assert not r.zmp_valid[50] and r.zmp_valid.sum() == n - 1
    assert r.min_zmp_margin == pytest.approx(centroid_margin, abs=1e-12)
    # no valid sample at all: -inf, and the ZMP-COM distance is +inf
    case, logs, _ = _triangle_logs(np.full((5, 3), 1e-3))
    r = SimResult.from_logs(case, "hybrid", **logs)
    assert r.min_zmp_margin == -math.inf and r.max_zmp_com_distance == math.inf


def test_com_margin_against_the_hand_computed_triangle():
    """The COM margin (min_stability_margin) of a COM moving from the centroid toward the FL
    vertex: the distance to the far edge BL-BR grows, the margin is set by the nearer edges."""
    n = 101
    case, logs, tri = _triangle_logs(np.full((n, 3), 1.0 / 3.0))
    s = np.linspace(0.0, 0.9, n)[:, None]  # barycentric path: (1+2s, 1-s, 1-s) / 3
    lam = np.hstack([1 + 2 * s, 1 - s, 1 - s]) / 3.0
    com = np.hstack([lam @ tri, np.full((n, 1), 0.13)])
    logs["com"] = com
    logs["actual"] = com
    r = SimResult.from_logs(case, "hybrid", **logs)
    expected = (lam * _altitudes(tri)).min(axis=1)
    np.testing.assert_allclose(r.stability_margin, expected, atol=1e-12)
    assert r.min_stability_margin == pytest.approx(expected[-1], abs=1e-12)
    assert r.min_stability_margin < expected[0]


# ------------------------------------------------------------------ tables and files, exactly
SUMMARY_KEYS = [
    "case", "controller", "rms_m", "fell", "fall_time_s", "fall_reason", "body_rotation_rms_rad",
    "max_stance_slip_m", "involvement_rad", "max_zmp_com_distance_m", "min_com_margin_m",
    "min_zmp_margin_m", "peak_torque_hip_roll", "peak_torque_hip_pitch", "peak_torque_knee",
    "squeeze_mean_N", "squeeze_end_N", "contact_events",
]  # fmt: skip
UNITS = {
    "torque_limit": "N m", "contact_events": "leg, kind, start s, duration s, peak normal force N",
    "duration": "s", "fall_time": "s", "rms": "m", "body_rotation": "rad", "slip": "m",
    "involvement": "rad", "max_zmp_com_distance": "m", "min_stability_margin": "m",
    "min_zmp_margin": "m", "support_polygon": "m", "squeeze_mean": "N", "squeeze_end": "N",
}  # fmt: skip


def _with_events(case, n=301, fall_options=None):
    """Synthetic logs with a 30 ms touchdown of the raised foot (FR) and a BR unloading."""
    logs = synthetic_logs(case, n=n)
    logs["contact_force"][100:131, 1, 2] = 12.0  # FR touches down with 12 N
    logs["contact_force"][200:221, 3, 2] = 0.0  # BR unloads
    return SimResult.from_logs(case, "hybrid", fall_options=fall_options, **logs)


def test_summary_row_has_every_documented_key(result):
    row = result.summary_row()
    assert list(row) == SUMMARY_KEYS
    assert row["fall_reason"] is None and row["body_rotation_rms_rad"] == result.body_rotation
    assert row["max_stance_slip_m"] == result.slip and row["involvement_rad"] == result.involvement
    assert row["max_zmp_com_distance_m"] == result.max_zmp_com_distance
    assert row["min_com_margin_m"] == result.min_stability_margin
    assert row["min_zmp_margin_m"] == result.min_zmp_margin
    for g in ("hip_roll", "hip_pitch", "knee"):
        assert row[f"peak_torque_{g}"] == getattr(result, f"peak_torque_{g}")
    assert row["contact_events"] == ""


def test_contact_events_and_fall_options_survive_the_files(tmp_path):
    case = cases.paper_case(2)
    r = _with_events(case, fall_options={"max_tilt": 0.6})
    kinds = [(e.leg, e.kind) for e in r.contact_events]
    assert kinds == [("FR", "touchdown"), ("BR", "unload")]
    fr = r.contact_events[0]
    assert fr.start == pytest.approx(r.t[100]) and fr.duration == pytest.approx(r.t[130] - r.t[100])
    assert fr.peak_force == 12.0
    text = r.summary_row()["contact_events"]
    assert "FR touchdown" in text and "BR unload" in text and "; " in text
    path = tmp_path / "ev.csv"
    r.to_csv(path)
    raw = path.with_suffix(".json").read_text()
    assert raw.startswith('{\n  "format_version"')  # indented by two spaces
    meta = json.loads(raw)
    assert meta["units"] == UNITS
    assert meta["fall_options"] == {"max_tilt": 0.6}
    assert meta["torque_limit"] == list(model.TORQUE_LIMIT)
    assert path.read_text().count("\r") == 0  # one "\n" per row
    lines = path.read_text().splitlines()
    col = lines[0].split(",").index("non_foot_contact")
    assert {ln.split(",")[col] for ln in lines[1:]} == {"0"}  # booleans as 0/1
    back = SimResult.from_csv(path)
    assert back.contact_events == r.contact_events
    assert back.fall_options == {"max_tilt": 0.6} and back.recomputed().fall_options == {
        "max_tilt": 0.6
    }
    assert back.torque_limit == r.torque_limit
    assert back.support_polygon.shape == (3, 2)
    np.testing.assert_array_equal(back.support_polygon, r.support_polygon)
    assert back.non_foot_contact.dtype == bool and back.zmp_valid.dtype == bool


def test_fall_options_change_the_verdict_and_are_kept_when_recomputed():
    case = cases.paper_case(3)
    logs = synthetic_logs(case, n=401, fall_at=0.5)
    default = SimResult.from_logs(case, "hybrid", **logs)
    strict = SimResult.from_logs(case, "hybrid", fall_options={"max_tilt": 0.3}, **logs)
    assert strict.fall_time < default.fall_time
    assert strict.recomputed().fall_time == strict.fall_time


def test_infinite_metrics_survive_the_files(tmp_path):
    """No valid ZMP sample: the ZMP-COM distance is +inf and the ZMP margin -inf, written as
    JSON Infinity and read back."""
    case = cases.paper_case(2)
    logs = synthetic_logs(case, n=21)
    logs["contact_force"][:] = 0.0
    logs["contact_force"][:, 0, 2] = 0.5  # [N] below MIN_TOTAL_NORMAL_FORCE
    r = SimResult.from_logs(case, "hybrid", **logs)
    assert r.max_zmp_com_distance == math.inf and r.min_zmp_margin == -math.inf
    path = tmp_path / "inf.csv"
    r.to_csv(path)
    assert "Infinity" in path.with_suffix(".json").read_text()
    back = SimResult.from_csv(path)
    assert back.max_zmp_com_distance == math.inf and back.min_zmp_margin == -math.inf


def test_foreign_files_are_named_in_the_message(tmp_path, result):
    path = tmp_path / "r.csv"
    result.to_csv(path)
    text = path.read_text().replace("zmp_valid", "zmp_ok", 1)
    path.write_text(text)
    with pytest.raises(ValueError, match=r"missing \['zmp_valid'\], extra \['zmp_ok'\]"):
        SimResult.from_csv(path)
    meta = json.loads(path.with_suffix(".json").read_text())
    meta["format_version"] = 99
    path.with_suffix(".json").write_text(json.dumps(meta))
    with pytest.raises(ValueError, match=r"format_version 99, expected \d+"):
        SimResult.from_csv(path)


# ------------------------------------------------------------------ derived metrics by definition
def test_peak_torque_ratio_per_joint_group():
    """peak_torque_<group> = max over the window and the four legs of |tau| / tau_max."""
    case = cases.paper_case(2)
    logs = synthetic_logs(case, n=101)
    tau = np.zeros((101, 12))
    limit = np.array(model.TORQUE_LIMIT)
    tau[10, 0] = -0.3 * limit[0]  # FL hip roll
    tau[20, 4] = 0.6 * limit[4]  # FR hip pitch
    tau[30, 11] = -0.9 * limit[11]  # BR knee
    tau[40, 8] = 0.2 * limit[8]  # BL knee: smaller than BR's
    logs["tau"] = tau
    r = SimResult.from_logs(case, "hybrid", **logs)
    assert r.peak_torque_hip_roll == pytest.approx(0.3)
    assert r.peak_torque_hip_pitch == pytest.approx(0.6)
    assert r.peak_torque_knee == pytest.approx(0.9)
    with pytest.raises(ValueError, match="torque_limit must be 12 values > 0"):
        SimResult.from_logs(case, "hybrid", **(logs | {"torque_limit": (1.0,) * 11}))
    with pytest.raises(ValueError, match="torque_limit must be 12 values > 0"):
        SimResult.from_logs(case, "hybrid", **(logs | {"torque_limit": (1.0,) * 11 + (0.0,)}))


def test_the_window_ends_at_the_commanded_duration_and_starts_the_references_at_t0():
    """Samples after the case's duration (the settling a run may log) are not in the metrics;
    the support polygon and the rotation reference are those of the first sample."""
    case = cases.paper_case(3)  # 1 s
    n = 301
    logs = synthetic_logs(case, n=n)
    t = np.linspace(0.0, 1.5, n)
    logs["t"] = t
    late = t > case.duration
    logs["actual"] = logs["actual"].copy()
    logs["actual"][late] += np.array([0.3, 0.0, 0.0])  # a huge error after the duration
    a = 0.05
    Rx = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    logs["R_b"] = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    logs["R_b"][1:] = Rx  # every sample after the first turned by 0.05 rad
    logs["contact_point"] = logs["contact_point"].copy()
    logs["contact_point"][1:, :, :2] += 0.01  # the feet "move" after the first sample
    r = SimResult.from_logs(case, "hybrid", **logs)
    k = r.end_index
    assert t[k - 1] <= case.duration < t[k]
    assert r.rms < 0.01
    assert r.body_rotation == pytest.approx(a * math.sqrt((k - 1) / k), rel=1e-9)
    stance = [cases.LEGS.index(leg) for leg in case.stance]
    first = logs["contact_point"][0, stance, :2]
    np.testing.assert_allclose(np.sort(r.support_polygon, axis=0), np.sort(first, axis=0))


@pytest.mark.parametrize(
    "name", ["t", "desired", "com", "R_b", "contact_force", "contact_point", "tau", "body_height"]
)
def test_every_log_is_named_when_it_is_not_finite(name):
    case = cases.paper_case(2)
    logs = synthetic_logs(case, n=11)
    bad = np.array(logs[name], dtype=float, copy=True)
    bad.reshape(-1)[0] = np.nan
    with pytest.raises(ValueError, match=f"{name} has 1 non-finite"):
        SimResult.from_logs(case, "hybrid", **(logs | {name: bad}))
    with pytest.raises(ValueError, match="non_foot_contact must be boolean"):
        SimResult.from_logs(case, "hybrid", **(logs | {"non_foot_contact": np.full(11, 3.0)}))
