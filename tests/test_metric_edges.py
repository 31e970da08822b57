"""The metrics at their edges: every argument named in its error message, thresholds strict or
inclusive as documented, degenerate polygons, rotation matrices a rounding step outside their
domain. (Gaps found by the mutation run: docs/development.md.)"""

from __future__ import annotations

import math

import numpy as np
import pytest

from wbj import metrics
from wbj.metrics import (
    body_rotation_rms,
    body_tilt,
    center_of_pressure,
    detect_fall,
    end_index,
    involvement,
    legs_not_in_task,
    polygon_centroid,
    rms_error,
    rotation_angle,
    stability_margin,
    stance_indices,
    stance_slip,
    stance_slip_series,
    support_polygon,
    truncate_at_fall,
)

NAN3 = np.full((2, 3), np.nan)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: rms_error(NAN3, np.zeros((2, 3))), "desired has 6 non-finite"),
        (lambda: rms_error(np.zeros((2, 3)), NAN3), "actual has 6 non-finite"),
        (lambda: rms_error(np.zeros((0, 3)), np.zeros((0, 3))),
         "rms_error needs at least one sample, got N = 0"),
        (lambda: center_of_pressure(np.zeros((1, 4, 3)), np.full((1, 4, 3), np.inf)),
         "contact_point has 12 non-finite"),
        (lambda: center_of_pressure(np.zeros((1, 4, 3)), np.zeros((1, 4, 3)), 0.0),
         r"min_total_normal_force must be > 0 \[N\], got 0.0"),
        (lambda: stability_margin(np.zeros((2, 3)), np.eye(3)[:, :2]),
         r"point must have shape \(N, 2\)"),
        (lambda: stability_margin(np.zeros(2), np.zeros((3, 3))), r"polygon must have shape"),
        (lambda: stability_margin(np.zeros(2), np.zeros((0, 2))),
         "polygon needs at least one vertex, got m = 0"),
        (lambda: polygon_centroid(np.zeros((0, 2))),
         "polygon needs at least one vertex, got m = 0"),
        (lambda: polygon_centroid(np.zeros((2, 3))), r"polygon must have shape"),
        (lambda: stance_slip(np.full((2, 4, 3), np.nan), ("FL",)), "contact_point has 24"),
        (lambda: stance_slip(np.zeros((0, 4, 3)), ("FL",)),
         "stance slip needs at least one sample, got N = 0"),
        (lambda: stance_indices([0, 4]), "stance"),
        (lambda: stance_indices([-1]), "stance"),
        (lambda: stance_indices([]), "stance"),
        (lambda: stance_indices(np.zeros((2, 2), dtype=int)), "stance"),
        (lambda: rotation_angle(np.full((1, 3, 3), np.nan), np.eye(3)), "R_b has 9 non-finite"),
        (lambda: rotation_angle(np.eye(3)[None], 2 * np.eye(3)), "R_0 is not a rotation"),
        (lambda: rotation_angle(2 * np.eye(3)[None], np.eye(3)), "R_b is not a rotation"),
        (lambda: body_tilt(np.zeros((2, 3))), r"R_b must have shape \(N, 3, 3\)"),
        (lambda: end_index(np.zeros(0)), "t has no samples"),
        (lambda: end_index(np.array([1.0, 1.1]), duration=0.5),
         r"no sample at or before t = 0.5 s \(t starts at 1.0\)"),
        (lambda: involvement(np.zeros((2, 12)), ("XX",)), "unknown leg"),
        (lambda: involvement(np.zeros((0, 12)), ("FL",)), "at least one sample"),
        (lambda: legs_not_in_task(("FL", "XX", "BR"), "com"), "unknown leg"),
        (lambda: legs_not_in_task(("FL", "BL", "BR"), "nose"), "tracked must be 'com' or"),
    ],
)  # fmt: skip
def test_bad_input_is_named(call, match):
    with pytest.raises(ValueError, match=match):
        call()


# ------------------------------------------------------------------------ falls
def _logs(n=11):
    t = np.arange(n) * 0.1
    return t, np.broadcast_to(np.eye(3), (n, 3, 3)).copy(), np.zeros(n, bool), np.full(n, 0.14)


@pytest.mark.parametrize(
    ("which", "match"),
    [(0, "t has 1 non-finite"), (1, "R_b has 1 non-finite"), (3, "body_height has 1 non-")],
)
def test_detect_fall_names_its_arguments(which, match):
    args = list(_logs())
    args[which] = args[which].copy()
    args[which].reshape(-1)[0] = np.nan
    with pytest.raises(ValueError, match=match):
        detect_fall(*args)


def test_detect_fall_checks_lengths_times_and_thresholds():
    t, R, nfc, h = _logs()
    for k in range(4):
        args = [t, R, nfc, h]
        args[k] = args[k][:-1]
        with pytest.raises(ValueError, match="same number of samples"):
            detect_fall(*args)
    with pytest.raises(ValueError, match="detect_fall needs at least one sample, got N = 0"):
        detect_fall(t[:0], R[:0], nfc[:0], h[:0])
    t2 = t.copy()
    t2[5] = t2[4]  # a repeated time is not increasing
    with pytest.raises(ValueError, match="t must be strictly increasing"):
        detect_fall(t2, R, nfc, h)
    with pytest.raises(ValueError, match="max_tilt must be finite and > 0"):
        detect_fall(t, R, nfc, h, max_tilt=0.0)
    with pytest.raises(ValueError, match="min_body_height must be finite and > 0"):
        detect_fall(t, R, nfc, h, min_body_height=math.inf)


def test_fall_thresholds_are_strict():
    """A body exactly at the tilt or height threshold has not fallen; the reasons say which."""
    t, R, nfc, h = _logs()
    a = 0.6
    R[3:] = [[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]]
    tilt = float(body_tilt(R)[3])
    assert not detect_fall(t, R, nfc, h, max_tilt=tilt).fell
    fall = detect_fall(t, R, nfc, h, max_tilt=0.999 * tilt)
    assert fall.index == 3 and fall.reason.startswith("body tilt 34.4°")
    h[6:] = 0.05
    level = np.broadcast_to(np.eye(3), R.shape)
    assert not detect_fall(t, level, nfc, h, min_body_height=0.05).fell
    fall = detect_fall(t, level, nfc, h)
    assert fall.index == 6 and fall.reason == "body height 0.050 m < 0.07 m"
    nfc[8] = True
    fall = detect_fall(t, level, nfc, np.full(11, 0.14))
    assert fall.index == 8
    assert fall.reason == "non-foot contact (with the ground or the robot itself)"
    assert fall.time == pytest.approx(0.8)


def test_body_tilt_survives_rounding_outside_the_unit_interval():
    R = np.broadcast_to(np.eye(3), (2, 3, 3)).copy()
    R[0, 2, 2] = np.nextafter(1.0, 2.0)  # a rounding step above 1
    R[1, 2, 2] = -np.nextafter(1.0, 2.0)  # and below -1
    np.testing.assert_array_equal(body_tilt(R), [0.0, math.pi])


# ------------------------------------------------------------------------ window
def test_end_index_edges():
    t = np.arange(5) * 0.25  # 0 .. 1
    assert end_index(t, fall_time=0.5) == 2  # the sample at the fall time is left out
    assert end_index(t, fall_time=0.6) == 3
    assert end_index(t, duration=0.5) == 3  # the sample at the duration is kept
    tt, a = truncate_at_fall(t, None, np.arange(5), duration=0.5)
    assert tt.tolist() == [0.0, 0.25, 0.5] and a.tolist() == [0, 1, 2]


# ------------------------------------------------------------------------ polygons
def test_centroids_of_degenerate_and_off_centre_polygons():
    np.testing.assert_allclose(polygon_centroid(np.array([[0.0, 0.0], [2.0, 4.0]])), [1.0, 2.0])
    np.testing.assert_allclose(polygon_centroid(np.array([[3.0, -1.0]])), [3.0, -1.0])
    # collinear points: zero area, the vertex mean
    line = np.array([[0.0, 0.0], [1.0, 1.0], [3.0, 3.0], [2.0, 2.0]])
    np.testing.assert_allclose(polygon_centroid(line), [1.5, 1.5])
    # an L-shaped hexagon (counter-clockwise): area-weighted centroid, not the vertex mean
    ell = np.array([[0, 0], [4, 0], [4, 1], [1, 1], [1, 3], [0, 3]], dtype=float)
    # 4x1 bar (centre (2, 0.5), area 4) and 1x2 bar (centre (0.5, 2), area 2)
    np.testing.assert_allclose(polygon_centroid(ell), [(8 + 1) / 6, (2 + 4) / 6], atol=1e-15)
    rect = support_polygon(np.array([[1.0, 2.0], [3.0, 2.0], [3.0, 7.0], [1.0, 7.0]]))
    np.testing.assert_allclose(polygon_centroid(rect), [2.0, 4.5])
    assert stability_margin(np.array([2.0, 4.5]), rect) == pytest.approx(1.0)
    assert stability_margin(np.array([2.0, 9.0]), rect) == pytest.approx(-2.0)


def test_cop_threshold_is_inclusive_and_the_placeholder_is_per_sample():
    f = np.zeros((2, 4, 3))
    f[0, 0, 2] = metrics.MIN_TOTAL_NORMAL_FORCE  # exactly the threshold: valid
    c = np.zeros((2, 4, 3))
    c[0, :, :2] = [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]]
    c[1, :, :2] = [[5.0, 5.0], [7.0, 5.0], [7.0, 9.0], [5.0, 9.0]]  # no force: placeholder
    cop = center_of_pressure(f, c)
    assert cop.valid.tolist() == [True, False]
    np.testing.assert_allclose(cop.xy, [[1.0, 0.0], [6.0, 7.0]])


def test_stance_indices_accepts_names_numbers_and_masks():
    assert stance_indices(("BR", "FL")).tolist() == [0, 3]
    assert stance_indices(np.array([3, 0])).tolist() == [0, 3]
    assert stance_indices(np.array([True, False, False, True])).tolist() == [0, 3]
    c = np.zeros((3, 4, 3))
    c[:, 2, 1] = [0.0, 0.002, -0.001]
    np.testing.assert_allclose(stance_slip_series(c, ("BL",)), [[0.0], [0.002], [0.001]])


def test_rotation_rms_and_angle_against_the_start():
    a = np.array([0.1, -0.2, 0.3])
    R = np.array([[[1, 0, 0], [0, math.cos(x), -math.sin(x)], [0, math.sin(x), math.cos(x)]]
                  for x in a])  # fmt: skip
    np.testing.assert_allclose(rotation_angle(R, np.eye(3)), np.abs(a), atol=1e-15)
    np.testing.assert_allclose(rotation_angle(R, R[0]), np.abs(a - a[0]), atol=1e-15)
    assert body_rotation_rms(R, np.eye(3)) == pytest.approx(math.sqrt(np.mean(a**2)))
