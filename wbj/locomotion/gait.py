"""The crawl: leg sequence, timing, where the COM goes before a swing, the swing path, touchdown.

One step of the crawl (:class:`GaitParams` holds every number):

1. **COM shift, four feet down.** The COM moves into the support triangle of the three feet that
   stay down, to the point of that triangle's *inner triangle* (the triangle shrunk by
   ``margin`` [m], :func:`inset_triangle`) nearest the centroid of the four feet
   (:func:`com_target`): the smallest move that gives the stated static stability margin, biased
   to stay central. The path is minimum-jerk over ``shift_time``, then held ``shift_hold``.
2. **Swing, three feet down.** The swing foot follows a lift - move - lower path
   (:class:`SwingPath`): straight up to ``clearance`` above the highest ground under its path,
   across to above the foothold, and down to ``overshoot`` below it, each segment minimum-jerk.
3. **Touchdown** is detected from the contact force (:class:`TouchdownDetector`): the swing foot's
   normal force above ``touchdown_force`` [N] for ``touchdown_samples`` control periods, armed
   in the lower segment (before it only on a terrain top face: an early touchdown; a contact on
   an edge is a stub and the path goes on). If the lowering ends without touchdown, the foot
   keeps descending at ``search_speed`` for at most ``search_depth``; then the step fails
   ("no touchdown").
4. **Load transfer, three feet still controlled**: after touchdown the foot keeps being pressed
   down at ``search_speed`` until it carries ``load_share`` of the robot's static share per
   foot (``m g / 4``), for at most ``load_time``: a foot that has just touched down carries
   almost nothing, and the next COM shift would make it slide.
5. **Settle, four feet down** for ``settle_time``: the COM is held, and the new foot where the
   load transfer left it (the three-feet tick still holds it), so it keeps its load into the
   next COM shift.

**Speed** (:func:`gait_for_speed`): for a forward speed ``V`` [m/s] the stride is
:func:`stride_for_speed` and every duration of the default gait is scaled by one factor ``k``,
chosen so that a step *as the walk runs it* takes the step time ``T``:

* ``T = D / (n V)`` for a walk of ``n`` steps from a stand, ``D`` = :func:`planned_distance`:
  the COM's forward travel from the four feet's centroid (where it stands after the initial
  stand) to the last step's COM goal, on the footholds the walk will use (``walk`` passes its
  planner's); ``T = stride / (4 V)`` in the steady state (a quarter stride per step).
* A step as the walk runs it (:func:`walked_step_time`) is shorter than the sum of its phases
  (:attr:`GaitParams.step_time`): the swing ends at touchdown, :func:`touchdown_fraction`
  (0.619) of the way through the lowering (it aims ``overshoot`` below the foothold), and the
  load transfer ends once the foot is loaded, :data:`LOAD_TYPICAL` (27 ms) rather than
  ``load_time``. Counting every phase in full (the rule before) left the walks 6-8 % shorter
  in time than planned.

The walk's measured speed (:mod:`wbj.locomotion.measures`) is the same quantity: the COM's
forward travel from the first shift's first sample to the last settle's last sample, over the
time between them (the initial stand excluded, like ``D``). On flat ground the hybrid's
completed walks measure ``V`` within 0.2 % over 16 steps (2 and 4 cm/s) and 8 steps (2 cm/s),
1.5 % over 4 steps at 2 cm/s; what is left is the spread of the load transfer (19-45 ms) and
of the touchdown, and the COM's tracking error at the end. A walk too fast for the robot's
COM tracking misses by more (4 steps at 4 cm/s, steps of 0.41 s: the COM ends 2.3 cm beyond
the last goal, +54 %), and no timing rule fixes that.

The sequence :data:`CRAWL_SEQUENCE` is the regular crawl, each hind leg followed by the front
leg on its side (BR, FR, BL, FL), so a swing foot always lands before the next one lifts and the
COM never has to cross the whole polygon.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, fields, replace

import numpy as np

from wbj.protocol import minimum_jerk

__all__ = [
    "CRAWL_SEQUENCE",
    "DEFAULT_GAIT",
    "DEFAULT_SPEEDS",
    "LOAD_TYPICAL",
    "SCALED_DURATIONS",
    "GaitParams",
    "SpeedTable",
    "SwingPath",
    "TouchdownDetector",
    "closest_point_in_triangle",
    "com_target",
    "gait_for_speed",
    "inset_triangle",
    "planned_distance",
    "stride_for_speed",
    "touchdown_fraction",
    "triangle_margin",
    "walked_step_time",
]

CRAWL_SEQUENCE: tuple[str, ...] = ("BR", "FR", "BL", "FL")
"""The order in which the legs swing: the regular crawl (hind leg, then the front leg of the
same side)."""


@dataclass(frozen=True)
class GaitParams:
    """Every number of the crawl; one instance for every controller (SI units)."""

    stride: float = (
        0.08  # [m] forward advance of each foot per cycle (the COM: stride / 4 per step)
    )
    margin: float = 0.025  # [m] static stability margin of the COM target in the next triangle
    shift_time: float = 0.6  # [s] minimum-jerk COM shift, four feet down
    shift_hold: float = 0.1  # [s] COM held on four feet before the lift
    lift_time: float = 0.15  # [s] swing foot straight up
    move_time: float = 0.30  # [s] swing foot across, at the clearance height
    lower_time: float = 0.20  # [s] swing foot straight down towards the foothold
    clearance: float = 0.025  # [m] swing-foot centre above the highest ground under its path
    overshoot: float = 0.01  # [m] the lowering aims this far below the foothold
    search_speed: float = 0.05  # [m/s] descent after the lowering, until touchdown
    search_depth: float = 0.03  # [m] the deepest such a descent goes before the step fails
    touchdown_force: float = 1.5  # [N] normal force that counts as touchdown
    touchdown_samples: int = 3  # [-] consecutive control periods above touchdown_force
    settle_time: float = 0.15  # [s] four feet down after touchdown, COM held
    load_share: float = 0.6  # [-] load transfer ends when the foot carries this of m g / 4
    load_time: float = 0.1  # [s] longest load transfer
    # the potential option (wbj.locomotion.potential): COM moved until its margin reaches
    # `margin`, then free; the shift phase ends after at most this long
    shift_timeout: float = 2.0  # [s]

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"gait parameter {f.name} must be finite and > 0, got {value}")

    @property
    def swing_time(self) -> float:
        """[s] nominal duration of the lift - move - lower path."""
        return self.lift_time + self.move_time + self.lower_time

    @property
    def step_time(self) -> float:
        """[s] nominal duration of one step: shift, hold, swing, load transfer, settle."""
        return (
            self.shift_time + self.shift_hold + self.swing_time + self.load_time + self.settle_time
        )

    @property
    def speed(self) -> float:
        """[m/s] nominal forward speed: a quarter stride per :attr:`step_time` (every phase in
        full; the walk's steps are shorter, :func:`walked_step_time`, so a gait of
        :func:`gait_for_speed` ``V`` has ``speed < V``)."""
        return self.stride / 4 / self.step_time


DEFAULT_GAIT = GaitParams()

SCALED_DURATIONS: tuple[str, ...] = (
    "shift_time",
    "shift_hold",
    "lift_time",
    "move_time",
    "lower_time",
    "load_time",
    "settle_time",
)
"""The durations :func:`gait_for_speed` scales (the touchdown rule and the search stay)."""

MIN_STRIDE = 0.08  # [m] the default stride, kept up to SLOW_SPEED
MAX_STRIDE = 0.10  # [m] the longest stride: the feet move ±5 cm about the hips
SLOW_SPEED = 0.02  # [m/s] up to this speed the stride stays MIN_STRIDE
FAST_SPEED = 0.04  # [m/s] from this speed on the stride is MAX_STRIDE (linear in between)
MAX_SPEED = 0.2  # [m/s] the fastest speed a gait is made for
LOAD_TYPICAL = 0.027  # [s] a load transfer's typical length on flat ground: the walk ends it
# once the foot has held 60 % of m g / 4 for 20 ms (wbj.locomotion.step), so it lasts 19 ms
# plus the time the load takes to build; measured 19-45 ms (mean 27 ms) over the hybrid's flat
# walks of 4-16 steps at 2 and 4 cm/s


@dataclass(frozen=True)
class SpeedTable:
    """The numbers of the speed-timed gait (:func:`stride_for_speed`, :func:`gait_for_speed`),
    LittleDog's by default: the module's constants. :func:`wbj.locomotion.scale.crawl_scale`
    scales them to another robot (strides ``· l``, speeds ``· l/t``, the load transfer's typical
    length ``· t``), so that a robot asked for ``V`` walks ``l`` times the stride LittleDog
    walks at ``V / (l/t)``.

    Attributes:
        min_stride, max_stride: [m] the stride up to ``slow_speed`` and from ``fast_speed`` on.
        slow_speed, fast_speed: [m/s] where the stride starts and stops rising (linearly).
        max_speed: [m/s] the fastest speed a gait is made for.
        load_typical: [s] a load transfer's typical length (:data:`LOAD_TYPICAL`).
    """

    min_stride: float = MIN_STRIDE
    max_stride: float = MAX_STRIDE
    slow_speed: float = SLOW_SPEED
    fast_speed: float = FAST_SPEED
    max_speed: float = MAX_SPEED
    load_typical: float = LOAD_TYPICAL

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"speed table {f.name} must be finite and > 0, got {value}")
        if not (self.min_stride <= self.max_stride and self.slow_speed < self.fast_speed):
            raise ValueError("speed table needs min_stride <= max_stride and slow_speed < "
                             f"fast_speed, got {self}")  # fmt: skip


DEFAULT_SPEEDS = SpeedTable()
"""LittleDog's speed table: the module constants."""


def stride_for_speed(speed: float, table: SpeedTable = DEFAULT_SPEEDS) -> float:
    """[m] the stride for a forward speed ``speed`` [m/s]: ``table.min_stride``
    (:data:`MIN_STRIDE`) up to ``table.slow_speed`` (:data:`SLOW_SPEED`), rising linearly to
    ``table.max_stride`` (:data:`MAX_STRIDE`) at ``table.fast_speed`` (:data:`FAST_SPEED`), then
    held (a longer stride buys speed without shortening every phase, up to the workspace)."""
    if not (math.isfinite(speed) and 0 < speed <= table.max_speed):
        raise ValueError(f"speed must be in (0, {table.max_speed:.4g}] m/s, got {speed}")
    s = min(max((speed - table.slow_speed) / (table.fast_speed - table.slow_speed), 0.0), 1.0)
    return table.min_stride + s * (table.max_stride - table.min_stride)


def planned_distance(
    steps: int,
    stride: float,
    margin: float,
    stance_xy: np.ndarray,
    footholds: Callable[[str, int], np.ndarray] | None = None,
) -> float:
    """[m] how far forward (x) the crawl's planned COM goes in ``steps`` steps from a stand on
    the feet ``stance_xy`` (4, 2) [m, LEGS order]: from the four feet's centroid (where the COM
    stands at the start) to the COM goal of the last step (:func:`com_target`, as
    :func:`wbj.locomotion.step.plan_step` places it, for the feet where they stand before that
    step's swing).

    The feet go down on ``footholds(leg, k)`` (2,) [m], leg ``leg``'s ``k``-th foothold
    (``k >= 1``; :meth:`wbj.locomotion.footholds.FootholdPlanner.foothold`'s ground point, as
    :func:`wbj.locomotion.walk.walk` passes); without it, on the nominal pattern, each swing
    foot one ``stride`` [m] ahead of where it stood.

    In the steady state the COM advances a quarter stride per step, but a walk from a stand
    falls short of ``steps * stride / 4``: the COM starts at the centroid, and it ends at the
    last step's goal, placed for that step's swing and not at the centroid (with the default
    stance, 10 cm stride and 2.5 cm margin, 16 steps cover 3.70 strides, not 4)."""
    if int(steps) != steps or steps < 1:
        raise ValueError(f"steps must be a whole number >= 1, got {steps}")
    feet = np.array(stance_xy, dtype=float)
    if feet.shape != (4, 2) or not np.all(np.isfinite(feet)):
        raise ValueError(f"stance_xy must be a finite (4, 2) array [m], got shape {feet.shape}")
    start = float(feet[:, 0].mean())
    legs = ("FL", "FR", "BL", "BR")  # wbj.model.LEGS (no import: the gait is model-free)
    goal = np.array([start, 0.0])
    for n in range(int(steps)):
        leg = CRAWL_SEQUENCE[n % 4]
        swing = legs.index(leg)
        support = feet[[j for j in range(4) if j != swing]]
        goal = com_target(support, feet, margin)
        if footholds is None:
            feet[swing, 0] += stride
        else:
            feet[swing] = np.asarray(footholds(leg, n // 4 + 1), dtype=float)[:2]
    return float(goal[0] - start)


def touchdown_fraction(clearance: float, overshoot: float) -> float:
    """[-] the share of the lowering's time at which the foot meets flat ground: the lowering
    goes minimum-jerk from ``clearance`` [m] above the foothold's foot centre to ``overshoot``
    [m] below it, so the foot touches at the blend value ``clearance / (clearance +
    overshoot)`` (0.619 for the default 2.5 cm and 1 cm). Bisection to 1e-12."""
    if not (clearance > 0 and overshoot > 0):
        raise ValueError(f"clearance and overshoot must be > 0 [m], got {clearance}, {overshoot}")
    target = clearance / (clearance + overshoot)
    lo, hi = 0.0, 1.0
    while hi - lo > 1e-12:  # the blend rises monotonically on [0, 1]
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if minimum_jerk(mid)[0] < target else (lo, mid)
    return 0.5 * (lo + hi)


def walked_step_time(gait: GaitParams, load_typical: float = LOAD_TYPICAL) -> float:
    """[s] how long a step of ``gait`` lasts as the walk runs it on flat ground: the shift,
    hold, lift, move and settle take their durations, but the swing ends at touchdown, a
    :func:`touchdown_fraction` of the way through the lowering, and the load transfer ends
    once the foot has held its load ``load_typical`` [s] (:data:`LOAD_TYPICAL`; a robot's:
    :attr:`SpeedTable.load_typical`) after touchdown (at most ``load_time``). Shorter than
    :attr:`GaitParams.step_time` (the default gait: 1.451 s instead of 1.6 s).
    """
    lowered = touchdown_fraction(gait.clearance, gait.overshoot) * gait.lower_time
    return (
        gait.shift_time
        + gait.shift_hold
        + gait.lift_time
        + gait.move_time
        + lowered
        + min(gait.load_time, load_typical)
        + gait.settle_time
    )


def gait_for_speed(
    speed: float,
    base: GaitParams = DEFAULT_GAIT,
    steps: int | None = None,
    stance_xy: np.ndarray | None = None,
    footholds: Callable[[str, int], np.ndarray] | None = None,
    table: SpeedTable = DEFAULT_SPEEDS,
) -> GaitParams:
    """The gait for a forward speed ``speed`` [m/s]: stride :func:`stride_for_speed` (of
    ``table``, LittleDog's by default; a robot's, :attr:`wbj.locomotion.scale.CrawlScale.speeds`,
    with its scaled gait as ``base``), and every duration of :data:`SCALED_DURATIONS` of
    ``base`` times one factor ``k``. The touchdown rule (force, samples), the search (speed,
    depth), the clearance and margins stay ``base``'s. (``LOAD_TYPICAL`` below is
    ``table.load_typical``.)

    ``k`` is chosen so that a step as the walk runs it (:func:`walked_step_time`: the swing
    ends at touchdown, the load transfer once the foot is loaded) takes the step time ``T``:

    * Without ``steps`` (the steady state): ``T = stride / (4 speed)`` (the COM advances a
      quarter stride per step).
    * With ``steps`` and the start stance ``stance_xy`` (4, 2) [m] (and the ``footholds`` the
      walk will use, (leg, k) -> (2,) [m], :func:`planned_distance`), a walk of ``steps`` steps
      from a stand covers :func:`planned_distance` in ``steps`` step times at ``speed``: ``T =
      planned_distance(steps, stride, margin, stance_xy, footholds) / (steps speed)``, shorter
      than the steady state's (16 steps at 4 cm/s on the nominal pattern: 0.578 s instead of
      0.625 s), because the start and the stop cost distance that the steady state does not
      count. This is what a walk's measured speed (the COM's forward travel from the first
      shift's first sample to the last settle's last sample over the time between them,
      :mod:`wbj.locomotion.measures`) compares with.

    ``walked_step_time`` is ``k A + min(k L, LOAD_TYPICAL)`` (``A`` the base's phases with the
    swing cut at touchdown, ``L`` the base's ``load_time``), continuous and rising in ``k``: so
    ``k = T / (A + L)`` if that gives ``k L <= LOAD_TYPICAL``, else ``k = (T - LOAD_TYPICAL) /
    A``.
    The gait's nominal :attr:`GaitParams.step_time` (every phase in full) is then longer than
    ``T``.
    """
    stride = stride_for_speed(speed, table)
    step_time = stride / (4 * speed)
    if steps is not None:
        if stance_xy is None:
            raise ValueError("a gait timed for a number of steps needs the start stance_xy")
        distance = planned_distance(steps, stride, base.margin, stance_xy, footholds)
        step_time = distance / (steps * speed)
        if not step_time > 0:
            raise ValueError(f"{steps} steps plan no forward COM travel")
    typical = table.load_typical  # [s] LittleDog's LOAD_TYPICAL
    cut = walked_step_time(replace(base, load_time=typical), typical) - typical  # A at k = 1
    k = step_time / (cut + base.load_time)
    if k * base.load_time > typical:
        k = (step_time - typical) / cut
    if not k > 0:
        raise ValueError(f"a step time of {step_time:.4f} s is shorter than the load transfer")
    scaled = {name: getattr(base, name) * k for name in SCALED_DURATIONS}
    return replace(base, stride=stride, **scaled)


# ---------------------------------------------------------------------------- COM placement
def _check_triangle(triangle: np.ndarray) -> np.ndarray:
    tri = np.asarray(triangle, dtype=float)
    if tri.shape != (3, 2) or not np.isfinite(tri).all():
        raise ValueError(f"triangle must be a finite (3, 2) array [m], got shape {tri.shape}")
    return tri


def incircle(triangle: np.ndarray) -> tuple[np.ndarray, float]:
    """Incentre (2,) [m] and inradius [m] of a triangle (3, 2) [m] (the point of largest margin)."""
    tri = _check_triangle(triangle)
    a = np.linalg.norm(tri[1] - tri[2])
    b = np.linalg.norm(tri[2] - tri[0])
    c = np.linalg.norm(tri[0] - tri[1])
    perimeter = a + b + c
    if perimeter <= 0:
        raise ValueError("degenerate triangle: all three vertices coincide")
    centre = (a * tri[0] + b * tri[1] + c * tri[2]) / perimeter
    u, v = tri[1] - tri[0], tri[2] - tri[0]
    area = 0.5 * abs(u[0] * v[1] - u[1] * v[0])
    return centre, float(2 * area / perimeter)


def inset_triangle(triangle: np.ndarray, margin: float) -> np.ndarray:
    """(3, 2) [m] the points of ``triangle`` (3, 2) [m] at least ``margin`` [m] inside its edges.

    The inner triangle is similar to the outer one about the incentre, scaled by
    ``(r - margin) / r`` (``r`` the inradius). ``ValueError`` if ``margin >= r``: no point of
    the triangle has that margin.
    """
    centre, r = incircle(triangle)
    if not (math.isfinite(margin) and 0 <= margin < r):
        raise ValueError(f"margin {margin} m must be in [0, inradius {r:.4f} m) of the triangle")
    tri = _check_triangle(triangle)
    return centre + (tri - centre) * ((r - margin) / r)


def _clip01(x: float) -> float:
    """``float(np.clip(x, 0.0, 1.0))`` without numpy's wrapper (~4 µs): ``x`` unless it lies
    below 0 or above 1; a NaN and ``-0.0`` come back unchanged, as from numpy."""
    if x < 0.0:
        return 0.0
    if x > 1.0:
        return 1.0
    return x


def closest_point_in_triangle(point: np.ndarray, triangle: np.ndarray) -> np.ndarray:
    """(2,) [m] the point of ``triangle`` (3, 2) [m] (edges and inside) nearest ``point`` (2,)."""
    tri = _check_triangle(triangle)
    p = np.asarray(point, dtype=float)
    if p.shape != (2,) or not np.isfinite(p).all():
        raise ValueError(f"point must be a finite (2,) array [m], got shape {p.shape}")
    px, py = p.tolist()  # the inside test in floats (the same operations as on numpy scalars)
    corners = tri.tolist()
    sign = []
    for i in range(3):
        (ax, ay), (bx, by) = corners[i], corners[(i + 1) % 3]
        sign.append((bx - ax) * (py - ay) - (by - ay) * (px - ax))
    if min(sign) >= 0 or max(sign) <= 0:  # inside (either orientation)
        return p.copy()
    best, best_d = p, math.inf
    for i in range(3):
        a, b = tri[i], tri[(i + 1) % 3]
        ab = b - a
        s = _clip01(float(np.dot(p - a, ab) / max(float(np.dot(ab, ab)), 1e-300)))
        q = a + s * ab
        d = float(np.linalg.norm(p - q))
        if d < best_d:
            best, best_d = q, d
    return np.array(best, dtype=float)


def triangle_margin(point: np.ndarray, triangle: np.ndarray) -> float:
    """[m] the smallest signed distance from ``point`` (2,) [m] to the lines of the edges of
    ``triangle`` (3, 2) [m], positive inside: inside the triangle it is the static stability
    margin (:func:`wbj.metrics.support.stability_margin`); outside it is negative."""
    tri = _check_triangle(triangle)
    px, py = float(point[0]), float(point[1])
    corners = tri.tolist()  # in floats: the same operations as on numpy scalars, cheaper
    (x0, y0), (x1, y1), (x2, y2) = corners
    orientation = 1.0 if (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0) > 0 else -1.0
    best = math.inf
    for i in range(3):
        ax, ay = corners[i]
        bx, by = corners[(i + 1) % 3]
        length = math.hypot(bx - ax, by - ay)
        d = orientation * ((bx - ax) * (py - ay) - (by - ay) * (px - ax)) / length
        best = min(best, d)
    return best


def com_target(next_support_xy: np.ndarray, feet_xy: np.ndarray, margin: float) -> np.ndarray:
    """(2,) [m] where the COM goes before a swing: the point of the next support triangle
    (3, 2) [m] with margin ``margin`` [m] nearest the centroid of the four feet (4, 2) [m]."""
    feet = np.asarray(feet_xy, dtype=float)
    if feet.shape != (4, 2):
        raise ValueError(f"feet_xy must be (4, 2) [m], got shape {feet.shape}")
    return closest_point_in_triangle(feet.mean(axis=0), inset_triangle(next_support_xy, margin))


# ---------------------------------------------------------------------------- swing
class SwingPath:
    """Lift - move - lower path of the swing-foot centre, each segment minimum-jerk.

    Args:
        start: (3,) [m] the foot centre when the swing starts.
        goal: (3,) [m] the foothold's foot centre.
        top: [m] height of the move segment (the clearance height).
        gait: the timing and the overshoot below ``goal``.
    """

    def __init__(self, start: np.ndarray, goal: np.ndarray, top: float, gait: GaitParams) -> None:
        self.start = np.asarray(start, dtype=float).copy()
        self.goal = np.asarray(goal, dtype=float).copy()
        if self.start.shape != (3,) or self.goal.shape != (3,):
            raise ValueError("start and goal must be (3,) arrays [m]")
        if not top >= max(self.start[2], self.goal[2]):
            raise ValueError(f"top {top} m must be at or above start and goal")
        self.gait = gait
        up = np.array([self.start[0], self.start[1], top])
        above = np.array([self.goal[0], self.goal[1], top])
        below = self.goal - np.array([0.0, 0.0, gait.overshoot])
        # (start time [s], duration [s], start point, its move to the end point) per segment
        self._segments = (
            (0.0, gait.lift_time, self.start, up - self.start),
            (gait.lift_time, gait.move_time, up, above - up),
            (gait.lift_time + gait.move_time, gait.lower_time, above, below - above),
        )
        self.end = below
        self.lower_start = gait.lift_time + gait.move_time  # [s] touchdown is armed from here

    @property
    def duration(self) -> float:
        """[s] time of the three segments."""
        return self.gait.swing_time

    def at(self, t: float) -> np.ndarray:
        """(6,) [m, m/s] position and velocity of the foot centre ``t`` [s] into the swing.

        After the lowering, the path goes on down at ``search_speed`` to ``search_depth`` below
        its end, then stops."""
        for t0, length, a, move in self._segments:
            if t < t0 + length:
                s, ds = minimum_jerk((t - t0) / length)
                return np.concatenate([a + s * move, ds / length * move])
        extra = (t - self.duration) * self.gait.search_speed
        if extra >= self.gait.search_depth:
            return np.concatenate([self.end - [0.0, 0.0, self.gait.search_depth], np.zeros(3)])
        return np.concatenate([self.end - [0.0, 0.0, extra], [0.0, 0.0, -self.gait.search_speed]])

    @property
    def give_up_time(self) -> float:
        """[s] into the swing: no touchdown by then is a failed step."""
        return self.duration + self.gait.search_depth / self.gait.search_speed + 0.05


class TouchdownDetector:
    """Touchdown from the contact force: normal force above ``force`` [N] for ``samples``
    consecutive control periods (the first of them is the touchdown time)."""

    def __init__(self, force: float, samples: int) -> None:
        if not (math.isfinite(force) and force > 0) or samples < 1:
            raise ValueError(
                f"touchdown needs force > 0 N and samples >= 1, got {force}, {samples}"
            )
        self.force = float(force)
        self.samples = int(samples)
        self._count = 0
        self.first_time: float | None = None

    def update(self, t: float, normal_force: float) -> bool:
        """Feed one period's normal force [N] at time ``t`` [s]; ``True`` once touchdown holds."""
        if normal_force > self.force:
            if self._count == 0:
                self.first_time = t
            self._count += 1
        else:
            self._count = 0
            self.first_time = None
        return self._count >= self.samples
