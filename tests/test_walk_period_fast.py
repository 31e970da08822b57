"""The cheaper forms of a walk's per-period and after-walk Python give the same bits as the forms
they replaced: the walk's static margins (all samples at once, not row by row), and the input
checks of :mod:`wbj.validation`."""

from __future__ import annotations

import numpy as np
import pytest

from wbj import validation
from wbj.locomotion.log import PHASES, WalkTrace
from wbj.locomotion.measures import static_margins
from wbj.locomotion.walk import walk
from wbj.metrics.support import stability_margin, support_polygon

DT = 0.001  # [s] the walk's control period
# The vectorised margins against the per-row ones: two code paths, and CI runs on other x86-64
# CPUs, so within a few ulps (as tests/test_metrics.py); on this machine they are bitwise equal
MARGIN_RTOL = 1e-14  # [-]
MARGIN_ATOL = 1e-14  # [m]


def _per_row_margins(trace: WalkTrace, period: float) -> tuple[np.ndarray, np.ndarray]:
    """``static_margins`` as it was: one support polygon and one margin per sampled row."""
    n = len(trace.t)
    every = max(1, round(period / float(trace.t[1] - trace.t[0])))
    idx = np.arange(0, n, every)
    margins = np.empty(len(idx))
    for j, k in enumerate(idx):
        feet = trace.contact_point[k, trace.stance[k], :2]
        margins[j] = stability_margin(trace.com[k, :2], support_polygon(feet))
    return trace.t[idx], margins


def _random_trace(n: int, seed: int) -> WalkTrace:
    """``n`` samples of feet scattered about a stance rectangle, three or four of them down, and a
    COM anywhere near the polygon (inside and outside)."""
    rng = np.random.default_rng(seed)
    corners = np.array([[0.1, 0.08], [0.1, -0.08], [-0.1, 0.08], [-0.1, -0.08]])  # [m] LEGS
    feet = np.zeros((n, 4, 3))
    feet[:, :, :2] = corners + rng.normal(0.0, 0.02, (n, 4, 2))
    feet[:, :, 2] = rng.uniform(0.0, 0.025, (n, 4))
    stance = np.ones((n, 4), dtype=bool)
    up = rng.integers(-1, 4, n)  # -1: four feet down, else the leg in the air
    stance[np.flatnonzero(up >= 0), up[up >= 0]] = False
    com = np.zeros((n, 3))
    com[:, :2] = rng.uniform(-0.15, 0.15, (n, 2))
    return WalkTrace(
        t=np.arange(n) * DT, com=com, com_ref=com.copy(), x_b=com.copy(),
        R_b=np.repeat(np.eye(3)[None], n, 0), body_height=np.full(n, 0.14), contact_point=feet,
        normal_force=np.full((n, 4), 6.7), stance=stance,
        phase=np.full(n, PHASES.index("shift")), step=np.zeros(n, dtype=int),
        non_foot_contact=np.zeros(n, dtype=bool),
    )  # fmt: skip


def test_static_margins_equal_the_per_row_polygon_margins_on_random_feet():
    trace = _random_trace(4000, seed=7)
    t_ref, ref = _per_row_margins(trace, DT)
    t, got = static_margins(trace, period=DT)
    assert np.array_equal(t, t_ref)
    assert (ref < 0).any() and (ref > 0).any()  # both inside and outside were checked
    np.testing.assert_allclose(got, ref, rtol=MARGIN_RTOL, atol=MARGIN_ATOL)


def test_static_margins_equal_the_per_row_polygon_margins_on_a_rough_walk():
    trace = walk("rough", seed=1, steps=2, controller="hybrid").trace
    t_ref, ref = _per_row_margins(trace, DT)  # every sample, not only every 5 ms
    t, got = static_margins(trace, period=DT)
    assert np.array_equal(t, t_ref)
    np.testing.assert_allclose(got, ref, rtol=MARGIN_RTOL, atol=MARGIN_ATOL)
    # and the walk's own sampling (every 5 ms) is a subset of the same (one code path: bitwise)
    t5, got5 = static_margins(trace)
    every = round(0.005 / DT)
    assert got5.tobytes() == got[::every].tobytes()
    assert np.array_equal(t5, t_ref[::every])


def _old_rotation_ok(R: np.ndarray, tol: float) -> bool:
    """The verdict of ``validation.rotation`` as it was (numpy's ``det``)."""
    return not (np.abs(R.T @ R - np.eye(3)).max() > tol or np.linalg.det(R) < 0)


def test_rotation_check_gives_the_old_verdict_and_returns_its_input():
    rng = np.random.default_rng(3)
    verdicts = []
    for k in range(3000):
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))  # orthonormal, det +1 or -1
        scale = (1e-8, 3e-7, 1e-6, 3e-6, 1e-3)[k % 5]
        R = q + rng.normal(0.0, scale, (3, 3))  # some within the tolerance, some not
        expected = _old_rotation_ok(R, 1e-6)
        verdicts.append(expected)
        if expected:
            assert validation.rotation(R) is R  # a float array passes through unchanged
        else:
            with pytest.raises(ValueError, match="rotation matrix"):
                validation.rotation(R)
    assert any(verdicts) and not all(verdicts)  # both verdicts were met


@pytest.mark.parametrize(
    "bad", [np.full((3, 3), np.nan), np.eye(3)[:2], "R", np.diag([1.0, 1.0, -1.0])]
)
def test_rotation_check_still_refuses_what_it_refused(bad):
    with pytest.raises(ValueError):
        validation.rotation(bad)


def _old_leg_clearance(terrain, leg, q, x_b, R_b) -> float:
    """``leg_clearance`` as it was: each cylinder's points and terrain look-up on their own."""
    import math

    from wbj.locomotion.leg import _RING, AXIS_SPACING, link_frames
    from wbj.model import LEG_CYLINDERS

    frames = link_frames(leg, q)
    best = math.inf
    for shape in LEG_CYLINDERS[leg]:
        origin, rot = frames[shape.link]
        a, b = np.array(shape.start), np.array(shape.end)
        n = max(2, math.ceil(float(np.linalg.norm(b - a)) / AXIS_SPACING) + 1)
        s = np.linspace(0.0, 1.0, n)[:, None]
        points = x_b + (origin + (a + s * (b - a)) @ rot.T) @ R_b.T
        ring = shape.radius * _RING
        xs = points[:, :1] + ring[None, :, 0]
        ys = points[:, 1:2] + ring[None, :, 1]
        tops = terrain.heights_at(xs, ys).max(axis=1)
        best = min(best, float(np.min(points[:, 2] - shape.radius - tops)))
    return best


@pytest.mark.parametrize("kind", ["rough", "stairs", "flat"])
def test_leg_clearance_equals_the_per_cylinder_form_bit_for_bit(kind):
    from wbj.locomotion.body_pose import pitch_rotation
    from wbj.locomotion.leg import leg_clearance
    from wbj.locomotion.terrain import make_terrain
    from wbj.model import LEGS, Q_NOMINAL, leg_slice

    terrain = make_terrain(kind, 1)
    rng = np.random.default_rng(11)
    values = []
    for k in range(400):
        leg = LEGS[k % 4]
        q = Q_NOMINAL[leg_slice(leg)] + rng.normal(0.0, 0.3, 3)
        x_b = np.array([rng.uniform(0.0, 0.6), rng.uniform(-0.05, 0.05), rng.uniform(0.1, 0.2)])
        R_b = pitch_rotation(rng.uniform(-0.3, 0.3))
        got = leg_clearance(terrain, leg, q, x_b, R_b)
        assert got.hex() == _old_leg_clearance(terrain, leg, q, x_b, R_b).hex()
        values.append(got)
    assert min(values) < 0 < max(values)  # legs in the terrain and above it


def test_unmoved_is_numpy_allclose_with_its_tolerances():
    from wbj.locomotion.footholds import _unmoved

    rng = np.random.default_rng(5)
    for _ in range(20000):
        p = rng.uniform(-0.7, 0.7, 2)
        q = p + rng.choice([0.0, 1e-13, 1e-12, 1e-9, 1e-6, 1e-3], 2) * rng.choice([-1, 1], 2)
        q[rng.random(2) < 0.1] *= 1 + 1e-5  # at the relative tolerance
        assert _unmoved(p, q) == np.allclose(p, q, atol=1e-12)


def _old_closest_point_in_triangle(p: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """``closest_point_in_triangle`` as it was (the inside test on numpy scalars)."""
    import math

    sign = []
    for i in range(3):
        a, b = tri[i], tri[(i + 1) % 3]
        sign.append((b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]))
    if min(sign) >= 0 or max(sign) <= 0:
        return p.copy()
    best, best_d = p, math.inf
    for i in range(3):
        a, b = tri[i], tri[(i + 1) % 3]
        ab = b - a
        s = float(np.clip(np.dot(p - a, ab) / max(float(np.dot(ab, ab)), 1e-300), 0.0, 1.0))
        q = a + s * ab
        d = float(np.linalg.norm(p - q))
        if d < best_d:
            best, best_d = q, d
    return np.array(best, dtype=float)


def _old_triangle_margin(point: np.ndarray, tri: np.ndarray) -> float:
    """``triangle_margin`` as it was (on numpy scalars)."""
    import math

    px, py = float(point[0]), float(point[1])
    u, v = tri[1] - tri[0], tri[2] - tri[0]
    orientation = 1.0 if u[0] * v[1] - u[1] * v[0] > 0 else -1.0
    best = math.inf
    for i in range(3):
        ax, ay = tri[i]
        bx, by = tri[(i + 1) % 3]
        length = math.hypot(bx - ax, by - ay)
        d = orientation * ((bx - ax) * (py - ay) - (by - ay) * (px - ax)) / length
        best = min(best, d)
    return best


def test_triangle_point_and_margin_equal_their_numpy_scalar_forms_bit_for_bit():
    from wbj.locomotion.gait import closest_point_in_triangle, triangle_margin

    rng = np.random.default_rng(9)
    inside = 0
    for k in range(5000):
        tri = rng.uniform(-0.15, 0.15, (3, 2))
        if k % 7 == 0:  # a point on an edge's line, where the sign is decided by rounding
            s = rng.random()
            p = tri[0] + s * (tri[1] - tri[0])
        else:
            p = rng.uniform(-0.2, 0.2, 2)
        got = closest_point_in_triangle(p, tri)
        assert got.tobytes() == _old_closest_point_in_triangle(p, tri).tobytes()
        assert float(triangle_margin(p, tri)).hex() == float(_old_triangle_margin(p, tri)).hex()
        inside += bool(np.array_equal(got, p))
    assert 0 < inside < 5000  # points inside and outside


def test_clip01_is_numpy_clip_to_the_bit():
    from wbj.locomotion.gait import _clip01

    values = [-0.0, 0.0, np.nan, -np.inf, np.inf, 0.5, 1.0, -1.0, 2.0, 5e-324, 1 - 1e-16]
    values += list(np.random.default_rng(2).normal(0.5, 1.0, 2000))
    for x in values:
        assert np.float64(_clip01(float(x))).tobytes() == np.clip(np.float64(x), 0.0, 1.0).tobytes()
