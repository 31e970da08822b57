"""Support polygon (convex hull of the stance feet) and the signed stability margin."""

from __future__ import annotations

import numpy as np

from wbj.metrics._validate import as_array


def support_polygon(points_xy: np.ndarray) -> np.ndarray:
    """Convex hull of ground-contact points, counter-clockwise, shape (m, 2) [m].

    Andrew's monotone chain with exact floating-point orientation tests (no tolerance: a
    tolerance on the cross product is not scale-invariant and can drop true vertices). Vertices
    start at the lowest-x (then lowest-y) point; collinear and repeated points are dropped, so
    ``m <= k``; nearly collinear points whose hull's area rounds to zero or below count as
    collinear, so a hull of m >= 3 always has a positive area. Degenerate inputs give a
    degenerate polygon: all points equal → m = 1, all collinear → m = 2 (the segment's ends);
    :func:`stability_margin` treats those as having no interior.

    Args:
        points_xy: horizontal contact points (x, y) [m], shape (k, 2), k >= 1.
    """
    p = as_array(points_xy, "points_xy", (None, 2))
    if len(p) == 0:
        raise ValueError("support_polygon needs at least one point, got k = 0")
    pts = np.unique(p, axis=0)  # sorted by x then y, duplicates removed
    if len(pts) <= 2:
        return pts.copy()

    def cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
        return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))

    lower: list[np.ndarray] = []
    for q in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], q) <= 0.0:
            lower.pop()
        lower.append(q)
    upper: list[np.ndarray] = []
    for q in pts[::-1]:
        while len(upper) >= 2 and cross(upper[-2], upper[-1], q) <= 0.0:
            upper.pop()
        upper.append(q)
    hull = np.array(lower[:-1] + upper[:-1])
    # All collinear: keep the two extreme points. So also when the turns are exact but the hull's
    # area rounds to <= 0 (nearly collinear points): the polygon has no interior either way.
    if len(hull) < 3 or _signed_area(hull) <= 0.0:
        return np.array([pts[0], pts[-1]])
    return hull


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance (N, m) from points p (N, 2) to segments a–b: (m, 2) each (every point to every
    segment) or (N, m, 2) each (every point to its own m segments); a segment of equal ends is
    its point."""
    ab = b - a  # (m, 2) or (N, m, 2)
    ap = p[:, None, :] - a  # (N, m, 2)
    denom = np.sum(ab * ab, axis=-1)  # (m,) or (N, m)
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where(denom > 0, np.sum(ap * ab, axis=-1) / np.where(denom > 0, denom, 1), 0)
    s = np.clip(s, 0.0, 1.0)
    closest = a + s[..., None] * ab
    return np.linalg.norm(p[:, None, :] - closest, axis=-1)


def stability_margin(point: np.ndarray, polygon: np.ndarray) -> float | np.ndarray:
    """Signed distance [m] from point(s) to the boundary of a convex polygon, positive inside.

    Inside, the distance to the nearest edge (the static stability margin of a COM projection,
    or the ZMP margin); outside, minus the distance to the nearest point of the boundary; zero on
    the boundary. A degenerate polygon (m = 1 or 2, see :func:`support_polygon`) has no
    interior: the margin is minus the distance to the point or segment.

    Args:
        point: (x, y) [m], shape (2,) → returns a float; or shape (N, 2) → returns shape (N,).
        polygon: convex polygon vertices, counter-clockwise, shape (m, 2), m >= 1, as returned by
            :func:`support_polygon`. A clockwise polygon (negative area) is refused.
    """
    pts = np.asarray(point, dtype=float)
    single = pts.ndim == 1
    p = as_array(pts[None] if single else pts, "point", (None, 2))
    poly = as_array(polygon, "polygon", (None, 2))
    m = len(poly)
    if m == 0:
        raise ValueError("polygon needs at least one vertex, got m = 0")
    if m == 1:
        out = -np.linalg.norm(p - poly[0], axis=1)
    elif m == 2:
        out = -_segment_distance(p, poly[:1], poly[1:])[:, 0]
    else:
        a, b = poly, np.roll(poly, -1, axis=0)
        edge = b - a
        if _signed_area(poly) <= 0:
            raise ValueError("polygon must be counter-clockwise with positive area")
        length = np.linalg.norm(edge, axis=1)
        if np.any(length == 0):
            raise ValueError("polygon has repeated consecutive vertices")
        rel = p[:, None, :] - a[None]
        line = (edge[None, :, 0] * rel[..., 1] - edge[None, :, 1] * rel[..., 0]) / length
        inside = np.all(line >= 0.0, axis=1)
        out = np.where(inside, line.min(axis=1), -_segment_distance(p, a, b).min(axis=1))
    return float(out[0]) if single else out


def _signed_area(poly: np.ndarray) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def polygon_centroid(polygon: np.ndarray) -> np.ndarray:
    """Area centroid (x, y) [m], shape (2,), of a polygon (m, 2); the vertex mean if m <= 2."""
    poly = as_array(polygon, "polygon", (None, 2))
    if len(poly) == 0:
        raise ValueError("polygon needs at least one vertex, got m = 0")
    if len(poly) <= 2:
        return poly.mean(axis=0)
    x, y = poly[:, 0], poly[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    c = x * yn - xn * y
    area = 0.5 * c.sum()
    if area == 0:
        return poly.mean(axis=0)
    return np.array([np.sum((x + xn) * c), np.sum((y + yn) * c)]) / (6.0 * area)


SUPPORT_FORCE = 0.5  # [N]
"""A foot supports the robot at a sample when its normal force is at least this [N]: the
threshold of a stance foot unloading (:data:`wbj.metrics.contact_events.UNLOAD_FORCE`)."""


def _convex_margin(p: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Signed distance (n,) [m] of points p (n, 2) to convex counter-clockwise polygons
    (n, m, 2), one polygon per point, positive inside (as :func:`stability_margin`)."""
    a, b = poly, np.roll(poly, -1, axis=1)
    edge = b - a  # (n, m, 2)
    length = np.linalg.norm(edge, axis=2)
    rel = p[:, None, :] - a
    line = (edge[..., 0] * rel[..., 1] - edge[..., 1] * rel[..., 0]) / length  # (n, m)
    denom = np.sum(edge * edge, axis=2)
    s = np.clip(np.sum(rel * edge, axis=2) / denom, 0.0, 1.0)
    closest = a + s[..., None] * edge
    outside = np.linalg.norm(p[:, None, :] - closest, axis=2).min(axis=1)
    return np.where(np.all(line >= 0.0, axis=1), line.min(axis=1), -outside)


def _pair_distance(p: np.ndarray, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
    """Distance (n,) [m] from points p (n, 2) [m] to the support polygon of each pair of points
    q0, q1 (n, 2) [m]: ``-stability_margin(p[i], support_polygon([q0[i], q1[i]]))`` for every i,
    in :func:`_segment_distance`'s arithmetic with the ends ordered as :func:`support_polygon`
    orders them (``np.unique``: lexicographic in x then y; equal points give the point)."""
    swap = (q1[:, 0] < q0[:, 0]) | ((q1[:, 0] == q0[:, 0]) & (q1[:, 1] < q0[:, 1]))
    a = np.where(swap[:, None], q1, q0)  # the lexicographically smaller end
    b = np.where(swap[:, None], q0, q1)
    return _segment_distance(p, a[:, None], b[:, None])[:, 0]


def stability_margin_series(
    point: np.ndarray,
    contact_force: np.ndarray,
    contact_point: np.ndarray,
    min_force: float = SUPPORT_FORCE,
) -> np.ndarray:
    """Signed margin (N,) [m] of ``point`` (N, 2) [m] against the support polygon of the feet
    actually down at each sample: the hull of the contact points (N, 4, 3) of the feet whose
    normal force (``contact_force`` (N, 4, 3) [N], z) is at least ``min_force`` [N].

    As :func:`stability_margin`: positive inside; with one or two feet down the polygon has no
    interior (minus the distance to the point or segment); with none (airborne), minus the
    distance to the nearest foot's ground point (finite, and never positive).
    """
    p = as_array(point, "point", (None, 2))
    n = len(p)
    f = as_array(contact_force, "contact_force", (n, 4, 3))
    c = as_array(contact_point, "contact_point", (n, 4, 3))[:, :, :2]
    if not (np.isfinite(min_force) and min_force > 0):
        raise ValueError(f"min_force must be > 0 [N], got {min_force}")
    down = f[:, :, 2] >= min_force  # (N, 4)
    code = down @ (1 << np.arange(4))
    out = np.zeros(n)
    for mask in np.unique(code):
        rows = np.flatnonzero(code == mask)
        legs = [i for i in range(4) if mask >> i & 1]
        pts = c[rows][:, legs]  # (r, k, 2)
        if len(legs) == 0:
            out[rows] = -np.linalg.norm(c[rows] - p[rows, None, :], axis=2).min(axis=1)
            continue
        if len(legs) == 1:  # the polygon is the point (as stability_margin with m = 1)
            out[rows] = -np.linalg.norm(p[rows] - pts[:, 0], axis=1)
            continue
        if len(legs) == 2:
            out[rows] = -_pair_distance(p[rows], pts[:, 0], pts[:, 1])
            continue
        # order each sample's points counter-clockwise about their mean
        centre = pts.mean(axis=1, keepdims=True)
        angle = np.arctan2(pts[..., 1] - centre[..., 1], pts[..., 0] - centre[..., 0])
        poly = np.take_along_axis(pts, np.argsort(angle, axis=1)[..., None], axis=1)
        e = np.roll(poly, -1, axis=1) - poly
        e_next = np.roll(e, -1, axis=1)
        turn = e[..., 0] * e_next[..., 1] - e[..., 1] * e_next[..., 0]
        convex = np.all(turn > 0.0, axis=1)
        if convex.any():
            out[rows[convex]] = _convex_margin(p[rows[convex]], poly[convex])
        for r in np.flatnonzero(~convex):  # a foot inside the others' hull, or collinear feet
            out[rows[r]] = stability_margin(p[rows[r]], support_polygon(pts[r]))
    return out
