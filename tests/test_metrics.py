"""Metrics on known and random signals: RMS, CoP, hull, margins, falls, rotation, slip."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from wbj import cases, metrics
from wbj.metrics import (
    body_rotation_rms,
    center_of_pressure,
    detect_fall,
    end_index,
    involvement,
    legs_not_in_task,
    polygon_centroid,
    rms_error,
    rotation_angle,
    stability_margin,
    stability_margin_series,
    stance_slip,
    stance_slip_rms,
    support_polygon,
    truncate_at_fall,
)
from wbj.metrics.support import SUPPORT_FORCE

FAST = settings(max_examples=60, deadline=None, derandomize=True)
MARGIN_RTOL = 1e-14  # [-] a few ulp: vectorised against per-row support margins
MARGIN_ATOL = 1e-14  # [m] a few ulp of the tests' largest coordinates (10 m): zero margins
finite = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)


def rot(axis: str, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
    R = np.eye(3)
    R[i, i] = R[j, j] = c
    R[i, j], R[j, i] = -s, s
    return R


# ------------------------------------------------------------------------ rms
def test_rms_constant_offset_is_its_norm():
    d = np.zeros((50, 3))
    a = d + np.array([0.003, -0.004, 0.0])
    assert rms_error(d, a) == pytest.approx(0.005, rel=1e-15)


def test_rms_of_sine_is_amplitude_over_sqrt2():
    t = np.linspace(0.0, 1.0, 10_001)[:-1]  # whole periods
    a = np.zeros((t.size, 3))
    a[:, 0] = 0.01 * np.sin(2 * np.pi * 3 * t)
    assert rms_error(np.zeros_like(a), a) == pytest.approx(0.01 / math.sqrt(2), rel=1e-12)


@FAST
@given(arrays(float, (7, 3), elements=finite), arrays(float, (7, 3), elements=finite))
def test_rms_properties(d, a):
    r = rms_error(d, a)
    assert r >= 0
    assert r == pytest.approx(rms_error(a, d))
    err = np.linalg.norm(d - a, axis=1)
    assert err.min() - 1e-12 <= r <= err.max() + 1e-12
    assert rms_error(d + 0.5, a + 0.5) == pytest.approx(r, abs=1e-12)  # translation invariant


def test_rms_bad_inputs():
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        rms_error(np.zeros((4, 2)), np.zeros((4, 2)))
    with pytest.raises(ValueError, match="same number of samples"):
        rms_error(np.zeros((4, 3)), np.zeros((5, 3)))
    with pytest.raises(ValueError, match="non-finite"):
        rms_error(np.full((2, 3), np.nan), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="at least one sample"):
        rms_error(np.zeros((0, 3)), np.zeros((0, 3)))


# ------------------------------------------------------------------------ centre of pressure
# The nominal feet on the ground (z = 0), from the model: a rectangle symmetric about the origin.
FEET = cases.nominal_feet_body() * np.array([1.0, 1.0, 0.0])


def test_cop_symmetric_forces_is_centre():
    f = np.zeros((3, 4, 3))
    f[:, :, 2] = 6.7
    f[:, :, 0] = [[1.0, -1.0, 2.0, 0.3]] * 3  # tangential forces do not move the CoP
    cop = center_of_pressure(f, np.broadcast_to(FEET, (3, 4, 3)))
    np.testing.assert_allclose(cop.xy, 0.0, atol=1e-15)
    assert cop.valid.all()
    np.testing.assert_allclose(cop.normal_force, 26.8)


def test_cop_weighted_and_negative_force_clamped():
    f = np.zeros((1, 4, 3))
    f[0, :, 2] = [3.0, 1.0, 0.0, -5.0]  # BR "pulls": clamped to 0
    cop = center_of_pressure(f, FEET[None])
    np.testing.assert_allclose(cop.xy[0], (3 * FEET[0, :2] + FEET[1, :2]) / 4)
    assert cop.normal_force[0] == 4.0


def test_cop_no_force_is_flagged_not_nan():
    f = np.zeros((2, 4, 3))
    f[1, 0, 2] = 10.0
    cop = center_of_pressure(f, np.broadcast_to(FEET, (2, 4, 3)))
    assert cop.valid.tolist() == [False, True]
    assert np.all(np.isfinite(cop.xy))
    np.testing.assert_allclose(cop.xy[0], FEET[:, :2].mean(axis=0))
    np.testing.assert_allclose(cop.xy[1], FEET[0, :2])


def test_cop_bad_inputs():
    with pytest.raises(ValueError, match=r"contact_force must have shape \(N, 4, 3\)"):
        center_of_pressure(np.zeros((2, 3, 3)), np.zeros((2, 4, 3)))
    with pytest.raises(ValueError, match="same N"):
        center_of_pressure(np.zeros((2, 4, 3)), np.zeros((3, 4, 3)))
    with pytest.raises(ValueError, match="non-finite"):
        center_of_pressure(np.full((1, 4, 3), np.inf), np.zeros((1, 4, 3)))


# ------------------------------------------------------------------------ hull and margin
points = arrays(float, st.tuples(st.integers(3, 12), st.just(2)), elements=finite)


def _area(poly):
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)


def test_hull_of_square_with_interior_points_ccw():
    pts = np.array([[1, 1], [0, 0], [1, 0], [0.5, 0.5], [0, 1], [0.5, 0]], dtype=float)
    hull = support_polygon(pts)
    assert hull.tolist() == [[0, 0], [1, 0], [1, 1], [0, 1]]
    assert _area(hull) == pytest.approx(1.0)
    assert stability_margin(np.array([0.5, 0.5]), hull) == pytest.approx(0.5)
    assert stability_margin(np.array([0.5, 0.9]), hull) == pytest.approx(0.1)
    assert stability_margin(np.array([2.0, 0.5]), hull) == pytest.approx(-1.0)
    assert stability_margin(np.array([2.0, 2.0]), hull) == pytest.approx(-math.sqrt(2))
    np.testing.assert_allclose(polygon_centroid(hull), [0.5, 0.5])


def test_margin_vectorised_matches_scalar():
    hull = support_polygon(FEET[[0, 2, 3], :2])
    p = np.array([[0.0, 0.0], [-0.05, 0.05], [0.1, 0.0], [-0.0222, 0.0245]])
    vec = stability_margin(p, hull)
    assert vec.shape == (4,)
    np.testing.assert_allclose(vec, [stability_margin(q, hull) for q in p])


def test_degenerate_hulls():
    seg = support_polygon(np.array([[0.0, 0.0], [1.0, 1.0], [0.5, 0.5]]))
    assert seg.tolist() == [[0.0, 0.0], [1.0, 1.0]]
    assert stability_margin(np.array([0.5, 0.5]), seg) == 0.0
    assert stability_margin(np.array([1.0, 0.0]), seg) == pytest.approx(-math.sqrt(0.5))
    pt = support_polygon(np.array([[0.2, 0.3], [0.2, 0.3]]))
    assert pt.shape == (1, 2)
    assert stability_margin(np.array([0.2, 1.3]), pt) == pytest.approx(-1.0)


def test_nearly_collinear_feet_are_a_segment():
    # Three feet whose orientation test says "left turn" but whose hull's shoelace area rounds to
    # 0.0 (found by a seeded search): the hull is their segment, and every margin is finite
    # (before, stability_margin refused the zero-area hull and a run's metrics raised).
    feet = np.array([[0.09186217857197765, -0.1297377517589764],
                     [0.23713374751193228, -0.1131532636593397],
                     [0.13540179514030348, -0.12476718347703952]])  # fmt: skip
    hull = support_polygon(feet)
    assert hull.tolist() == [feet[0].tolist(), feet[1].tolist()]
    p = np.array([[0.15, -0.12], [0.0, 0.0]])
    margins = stability_margin(p, hull)
    assert np.all(np.isfinite(margins)) and np.all(margins <= 0.0)
    force = np.zeros((2, 4, 3))
    force[:, :3, 2] = 5.0  # three feet down
    point = np.zeros((2, 4, 3))
    point[:, :3, :2] = feet
    series = stability_margin_series(p, force, point)
    _assert_same_margins(series, margins)


def test_clockwise_polygon_refused():
    with pytest.raises(ValueError, match="counter-clockwise"):
        stability_margin(np.zeros(2), np.array([[0, 0], [0, 1], [1, 1], [1, 0]], dtype=float))


@FAST
@given(points)
def test_hull_properties(pts):
    hull = support_polygon(pts)
    if len(hull) < 3:
        return
    assert _area(hull) > 0  # counter-clockwise
    # every input point is inside or on the hull; vertices have zero margin
    assert np.all(stability_margin(pts, hull) >= -1e-9)
    np.testing.assert_allclose(stability_margin(hull, hull), 0.0, atol=1e-12)
    # hull vertices are input points
    assert all(any(np.array_equal(v, p) for p in pts) for v in hull)
    # convex combinations of the vertices are inside; the centroid strictly
    w = np.random.default_rng(0).dirichlet(np.ones(len(hull)), size=20)
    assert np.all(stability_margin(w @ hull, hull) >= -1e-9)
    if _area(hull) > 1e-6:
        assert stability_margin(polygon_centroid(hull), hull) > 0


@FAST
@given(points, st.floats(0.01, 2.0))
def test_margin_outside_is_negative_distance(pts, d):
    hull = support_polygon(pts)
    if len(hull) < 3 or _area(hull) < 1e-6:
        return
    # a point pushed out along an edge normal from the edge midpoint is at distance d outside
    a, b = hull[0], hull[1]
    e = (b - a) / np.linalg.norm(b - a)
    out = 0.5 * (a + b) + d * np.array([e[1], -e[0]])
    m = stability_margin(out, hull)
    assert m < 0
    assert m >= -d - 1e-9


def test_support_bad_inputs():
    with pytest.raises(ValueError, match=r"points_xy must have shape \(N, 2\)"):
        support_polygon(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="at least one point"):
        support_polygon(np.zeros((0, 2)))
    with pytest.raises(ValueError, match="non-finite"):
        stability_margin(np.array([np.nan, 0.0]), np.eye(3)[:, :2])


def _assert_same_margins(got, want):
    """The vectorised margins against the per-row path: the same arithmetic, so equal to a few
    ulp on any x86-64 CPU (bitwise on the machine they were written on); two code paths, so
    compared within that tolerance [m], not bit for bit."""
    np.testing.assert_allclose(got, want, rtol=MARGIN_RTOL, atol=MARGIN_ATOL)


def _margin_series_reference(p, force, point):
    """stability_margin_series row by row: the margin to the hull of the feet down, or, airborne,
    minus the distance to the nearest foot's ground point (its docstring)."""
    out = np.empty(len(p))
    for i in range(len(p)):
        down = force[i, :, 2] >= SUPPORT_FORCE
        if down.any():
            out[i] = stability_margin(p[i], support_polygon(point[i, down, :2]))
        else:
            out[i] = -np.linalg.norm(point[i, :, :2] - p[i], axis=1).min()
    return out


def _series_inputs(p, xy, fz):
    """(p, contact_force, contact_point) from points p (n, 2) [m], feet xy (n, 4, 2) [m] and
    normal forces fz (n, 4) [N]."""
    force = np.zeros((len(p), 4, 3))
    force[..., 2] = fz
    force[..., 0] = 0.3  # tangential components do not decide support
    point = np.concatenate([xy, np.full((len(p), 4, 1), 0.01)], axis=2)
    return p, force, point


# Normal forces [N] around the support threshold (exactly at it counts as down).
support_fz = st.sampled_from([0.0, 0.2, SUPPORT_FORCE, 1.0, 7.0])
# Dyadic lattice coordinates [m]: orientation tests are exact, so feet repeat, are collinear and
# points fall exactly on vertices and edges (the point lattice is twice as fine: edge midpoints).
lattice_feet = st.integers(-3, 3).map(lambda v: 0.25 * v)
lattice_point = st.integers(-7, 7).map(lambda v: 0.125 * v)


@settings(max_examples=150, deadline=None, derandomize=True)
@given(st.integers(1, 40).flatmap(lambda n: st.tuples(
    arrays(float, (n, 2), elements=lattice_point),
    arrays(float, (n, 4, 2), elements=lattice_feet),
    arrays(float, (n, 4), elements=support_fz),
)))  # fmt: skip
def test_margin_series_matches_per_row_reference_on_lattice(data):
    """0-4 feet down, repeated and collinear feet, points on vertices and edges."""
    args = _series_inputs(*data)
    got = stability_margin_series(*args)
    assert got.shape == (len(data[0]),)
    _assert_same_margins(got, _margin_series_reference(*args))


# Any coordinates [m], with a few shared values (repeated feet, equal x or y, signed zeros).
any_coordinate = st.one_of(finite, st.sampled_from([0.0, -0.0, 0.5, -0.25, 1e-300]))
# Feet-down patterns with at most two feet (bit i: leg i down), airborne included.
few_feet = st.sampled_from([m for m in range(16) if bin(m).count("1") <= 2])


@settings(max_examples=150, deadline=None, derandomize=True)
@given(st.integers(1, 40).flatmap(lambda n: st.tuples(
    arrays(float, (n, 2), elements=any_coordinate),
    arrays(float, (n, 4, 2), elements=any_coordinate),
    arrays(np.int64, (n,), elements=few_feet),
)))  # fmt: skip
def test_margin_series_one_or_two_feet_matches_reference(data):
    """With one or two feet down (or none) any floats give the per-row reference's margins."""
    p, xy, mask = data
    fz = np.where(mask[:, None] >> np.arange(4) & 1, 2.0, 0.0)
    args = _series_inputs(p, xy, fz)
    _assert_same_margins(stability_margin_series(*args), _margin_series_reference(*args))


def test_margin_series_seeded_segments_and_repeats():
    """Seeded: 0-2 feet down over several scales, points exactly on a foot, on (rounded) segment
    points and on a segment's line, repeated feet; and 3-4 feet in general position."""
    rng = np.random.default_rng(20261221)
    n = 4000
    xy = rng.normal(size=(n, 4, 2)) * rng.choice([1e-3, 0.1, 10.0], size=(n, 1, 1))
    p = rng.normal(scale=0.1, size=(n, 2))
    w = rng.uniform(-0.5, 1.5, size=(n, 1))
    on_line = rng.random(n) < 0.3
    p[on_line] = (xy[:, 0] + w * (xy[:, 1] - xy[:, 0]))[on_line]
    on_foot = rng.random(n) < 0.1
    p[on_foot] = xy[on_foot, 1]
    repeat = rng.random(n) < 0.2
    xy[repeat, 1] = xy[repeat, 0]
    fz = rng.choice([0.0, 3.0], size=(n, 4), p=[0.4, 0.6])
    fz[: n // 2, 2:] = 0.0  # the first half: at most two feet (0 and 1) down
    args = _series_inputs(p, xy, fz)
    counts = np.bincount((fz >= SUPPORT_FORCE).sum(axis=1), minlength=5)
    assert np.all(counts > 100)
    _assert_same_margins(stability_margin_series(*args), _margin_series_reference(*args))


# ------------------------------------------------------------------------ falls
def _logs(n=1001, dt=1e-3):
    t = np.arange(n) * dt
    R = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    nfc = np.zeros(n, dtype=bool)
    height = np.full(n, 0.136)  # [m] standing
    return t, R, nfc, height


def test_no_fall():
    fall = detect_fall(*_logs())
    assert fall == metrics.Fall(fell=False)
    assert fall.time is None and fall.reason is None


@pytest.mark.parametrize("axis", ["x", "y"])
def test_fall_by_tilt(axis):
    t, R, nfc, h = _logs()
    for i in range(t.size):
        R[i] = rot(axis, 1.2 * t[i])  # roll or pitch rate 1.2 rad/s
    fall = detect_fall(t, R, nfc, h)
    assert fall.fell and "tilt" in fall.reason
    first = np.flatnonzero(1.2 * t > metrics.MAX_TILT)[0]
    assert fall.index == first and fall.time == t[first]
    # a stricter threshold triggers earlier
    assert detect_fall(t, R, nfc, h, max_tilt=0.2).time < fall.time


def test_yaw_is_not_a_tilt():
    t, R, nfc, h = _logs()
    for i in range(t.size):
        R[i] = rot("z", 3.0 * t[i])  # a full turn about the vertical, body level
    assert not detect_fall(t, R, nfc, h).fell


def test_fall_by_non_foot_contact():
    t, R, nfc, h = _logs()
    nfc[700:] = True
    fall = detect_fall(t, R, nfc, h)
    assert fall.fell and fall.time == pytest.approx(0.7) and "non-foot" in fall.reason


def test_fall_by_collapse():
    t, R, nfc, h = _logs()
    h[600:] = metrics.MIN_BODY_HEIGHT - 1e-3
    fall = detect_fall(t, R, nfc, h)
    assert fall.fell and fall.time == pytest.approx(0.6) and "body height" in fall.reason
    h[600:] = metrics.MIN_BODY_HEIGHT + 1e-3  # just above: standing low, not fallen
    assert not detect_fall(t, R, nfc, h).fell


def test_fall_earliest_criterion_wins():
    t, R, nfc, h = _logs()
    nfc[800:] = True
    h[200:] = 0.01
    fall = detect_fall(t, R, nfc, h)
    assert fall.time == pytest.approx(0.2) and "body height" in fall.reason


def test_fall_bad_inputs():
    t, R, nfc, h = _logs(5)
    with pytest.raises(ValueError, match="strictly increasing"):
        detect_fall(t[::-1], R, nfc, h)
    with pytest.raises(ValueError, match="same number of samples"):
        detect_fall(t, R[:4], nfc, h)
    with pytest.raises(ValueError, match="non_foot_contact must be boolean"):
        detect_fall(t, R, np.full(5, 2.0), h)
    with pytest.raises(ValueError, match="max_tilt"):
        detect_fall(t, R, nfc, h, max_tilt=-1.0)
    with pytest.raises(ValueError, match="min_body_height"):
        detect_fall(t, R, nfc, h, min_body_height=0.0)


# ------------------------------------------------------------------------ window
def test_end_index_and_truncate():
    t = np.arange(11) * 0.1  # 0.0 .. 1.0
    assert end_index(t) == 11
    assert end_index(t, fall_time=t[3]) == 3  # drops the fall sample itself
    assert end_index(t, fall_time=0.0) == 1  # fallen from the start: one sample kept
    assert end_index(t, duration=0.5) == 6
    assert end_index(t, fall_time=0.8, duration=0.5) == 6
    tt, a = truncate_at_fall(t, t[3], np.arange(11))
    assert tt.tolist() == pytest.approx([0.0, 0.1, 0.2]) and a.tolist() == [0, 1, 2]
    with pytest.raises(ValueError, match="no sample"):
        end_index(t + 1.0, duration=0.5)
    with pytest.raises(ValueError, match="does not match"):
        truncate_at_fall(t, None, np.arange(3))


# ------------------------------------------------------------------------ rotation
def test_rotation_angle_of_known_rotations():
    R0 = rot("z", 0.7)
    angles = np.array([0.0, 1e-9, 0.1, 1.0, math.pi - 1e-6, math.pi])
    axis = np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5])
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    Rs = np.array([R0 @ (np.eye(3) + math.sin(a) * K + (1 - math.cos(a)) * K @ K) for a in angles])
    np.testing.assert_allclose(rotation_angle(Rs, R0), angles, atol=1e-12)
    assert body_rotation_rms(Rs[:4], R0) == pytest.approx(
        math.sqrt(np.mean(angles[:4] ** 2)), rel=1e-9
    )


@FAST
@given(st.floats(-3.0, 3.0), st.sampled_from("xyz"))
def test_rotation_angle_single_axis(a, axis):
    assert rotation_angle(rot(axis, a)[None], np.eye(3))[0] == pytest.approx(abs(a), abs=1e-12)


def test_rotation_bad_inputs():
    with pytest.raises(ValueError, match="not a rotation matrix at sample 1"):
        rotation_angle(np.array([np.eye(3), 2 * np.eye(3)]), np.eye(3))
    with pytest.raises(ValueError, match="not a rotation"):
        rotation_angle(np.eye(3)[None], np.diag([1.0, 1.0, -1.0]))  # reflection
    with pytest.raises(ValueError, match=r"R_0 must have shape \(3, 3\)"):
        body_rotation_rms(np.eye(3)[None], np.eye(2))


# ------------------------------------------------------------------------ slip
def test_stance_slip():
    n = 5
    c = np.broadcast_to(FEET, (n, 4, 3)).copy()
    c[:, 1, 0] += np.linspace(0, 0.05, n)  # FR (swing) moves a lot: ignored
    c[:, 3, :] += np.array([0.003, 0.004, 0.02]) * np.linspace(0, 1, n)[:, None]  # BR slips 5 mm
    assert stance_slip(c, ("FL", "BL", "BR")) == pytest.approx(0.005)  # z ignored
    assert stance_slip(c, [0, 2, 3]) == stance_slip(c, np.array([1, 0, 1, 1], dtype=bool))
    expected_rms = math.sqrt(np.sum((0.005 * np.linspace(0, 1, n)) ** 2) / (3 * n))
    assert stance_slip_rms(c, ("FL", "BL", "BR")) == pytest.approx(expected_rms)
    with pytest.raises(ValueError, match="unknown leg"):
        stance_slip(c, ("FL", "XX"))


# ------------------------------------------------------------------------ involvement
def test_legs_not_in_task():
    assert legs_not_in_task(("FL", "BL", "BR"), "FR") == ("FL", "BL", "BR")
    assert legs_not_in_task(("FL", "BL", "BR"), "com") == ("FR",)
    assert legs_not_in_task(("FL", "FR", "BL", "BR"), "com") == ()
    with pytest.raises(ValueError, match="in the stance"):
        legs_not_in_task(("FL", "FR", "BL"), "FR")


def test_involvement_path_length():
    t = np.linspace(0, 1, 1001)
    q = np.zeros((t.size, 12))
    q[:, 3] = 0.2 * np.sin(2 * np.pi * t)  # FR hip roll: path length 0.8 rad
    q[:, 8] = t  # BL knee: 1 rad
    assert involvement(q, ("FR",)) == pytest.approx(0.8, rel=1e-6)
    assert involvement(q, ("FR", "BL")) == pytest.approx(1.8, rel=1e-6)
    assert involvement(q, ()) == 0.0
    with pytest.raises(ValueError, match=r"q_a must have shape \(N, 12\)"):
        involvement(q[:, :11], ("FR",))
