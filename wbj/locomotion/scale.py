"""The crawl on any robot: every LittleDog number of :mod:`wbj.locomotion`, scaled by one rule
(:func:`crawl_scale`).

**The rule** is :mod:`wbj.robots.scales`' similarity: a LittleDog number of dimension ``M^a L^b
T^c`` becomes ``value · m^a l^b t^c`` for a robot, ``m`` its mass ratio, ``l`` its leg ratio and
``t = √l`` (time in units of ``√(leg / g)``). So every length of the crawl (stride, margin,
clearance, overshoot, search depth, the foothold rules' margins and grid, the swing leg's
clearance, the terrain's blocks) is ``· l``, every duration (the gait's phases, the settle before
the first step, the coast after a fall, the time budget's slack, the load transfer's hold) ``· t``
(a count of 1 ms control periods is rounded), the search speed ``· l/t``, the touchdown force
``· m l/t² = · m``. Ratios of like quantities (the load share, the extension and joint-limit
margins in rad, the body's pitch limit, the time budget's factor) stay. :data:`GAIT_DIMENSIONS`
lists each gait number's ``(a, b, c)``.

Three numbers are measured from the robot instead, each where LittleDog's was:

* **the start pad**: the blocks begin as far ahead of the robot's front feet as LittleDog's do of
  its own (3.3 cm), ``· l``; a pad ``ROUGH_START_X · l`` from the body origin would put solo12's
  front feet (19.5 cm ahead of its origin, 18.3 cm by the rule) on the blocks;
* **the COM's offset**: the gait aims each COM goal at the feet's centroid plus the offset at
  which the robot's COM stands from it (A1's 3.4 cm behind the centre of its foot rectangle;
  LittleDog's on it: its goals aim at the centroid itself, as before), so the body keeps its
  standing place over the feet; the planners place the body from the robot's own COM, and its
  legs' reach and clearance from its own chain and collision shapes
  (:class:`~wbj.locomotion.robot_leg.RobotLegs`);
* **the block height**: a robot's rough terrain has block tops uniform in ``[0,``
  :data:`ROBOT_BLOCK_SHARE` ``· leg length]`` (issue 28), seeded as LittleDog's
  (``numpy.random.default_rng(seed)``, whole millimetres). LittleDog's own 2.5 cm is 14 % of its
  leg; its committed walks keep it (the rule would give it 2.5 cm, the issue 4.4 cm).

The flight of stairs and the speed-timed gait follow the same rule: the stairs' rise, tread and
landing ``· l`` (the incline, rise over tread, stays), their first rise as far ahead of the
robot's front feet as LittleDog's is of its own (8.3 cm) ``· l``, like the start pad; the
speed-timed gait's stride table (:class:`~wbj.locomotion.gait.SpeedTable`: strides ``· l``,
speeds ``· l/t``, the load transfer's typical length ``· t``), so that a robot asked for the
speed ``V`` walks ``l`` times the stride LittleDog walks at ``V / (l/t)``, its durations timed
by :func:`~wbj.locomotion.gait.gait_for_speed` from its own scaled gait and footholds.

For LittleDog (``robot=None``) :func:`crawl_scale` returns the module constants themselves (no
arithmetic), so every LittleDog walk is bit for bit what it was (``tests/test_walk_robot.py``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from types import MappingProxyType
from typing import TYPE_CHECKING

from wbj.locomotion.footholds import DEFAULT_FOOTHOLD_LENGTHS, FootholdLengths
from wbj.locomotion.gait import DEFAULT_GAIT, DEFAULT_SPEEDS, GaitParams, SpeedTable
from wbj.locomotion.leg import AXIS_SPACING, LITTLEDOG_LEGS, LegGeometry
from wbj.locomotion.step import DEFAULT_STEP_LENGTHS, StepLengths
from wbj.locomotion.terrain import (
    BLOCK_DEPTH,
    BLOCK_SIZE,
    HALF_WIDTH,
    MAX_BLOCK_HEIGHT,
    ROUGH_END_X,
    ROUGH_START_X,
    STAIR_LANDING,
    STAIR_RISE,
    STAIR_START_X,
    STAIR_STEPS,
    STAIR_TREAD,
    BlockTerrain,
    FlatTerrain,
    StairTerrain,
    make_terrain,
)
from wbj.robots.scales import Ratios, ratios

if TYPE_CHECKING:
    from wbj.robots import Robot

__all__ = [
    "GAIT_DIMENSIONS",
    "LITTLEDOG_CRAWL",
    "ROBOT_BLOCK_SHARE",
    "CrawlScale",
    "crawl_scale",
    "scaled_gait",
]

SETTLE_TIME = 0.5  # [s] LittleDog's stand on four feet before the first step
AFTER_FALL = 0.2  # [s] simulated after a fall, command held
TIME_SLACK = 2.0  # [s] the time budget's slack beyond TIME_BUDGET times the nominal duration
ROBOT_BLOCK_SHARE = 0.25  # [-] a robot's highest block top over its leg length (issue 28)

GAIT_DIMENSIONS: Mapping[str, tuple[int, int, int]] = MappingProxyType({
    "stride": (0, 1, 0), "margin": (0, 1, 0), "shift_time": (0, 0, 1), "shift_hold": (0, 0, 1),
    "lift_time": (0, 0, 1), "move_time": (0, 0, 1), "lower_time": (0, 0, 1),
    "clearance": (0, 1, 0), "overshoot": (0, 1, 0), "search_speed": (0, 1, -1),
    "search_depth": (0, 1, 0), "touchdown_force": (1, 1, -2), "touchdown_samples": (0, 0, 1),
    "settle_time": (0, 0, 1), "load_share": (0, 0, 0), "load_time": (0, 0, 1),
    "shift_timeout": (0, 0, 1),
})  # fmt: skip
"""``(a, b, c)`` of each :class:`~wbj.locomotion.gait.GaitParams` number, ``M^a L^b T^c``
(``touchdown_samples`` counts 1 ms periods: a duration, rounded)."""


def scaled_gait(gait: GaitParams, r: Ratios) -> GaitParams:
    """``gait`` (LittleDog's numbers) scaled by the ratios ``r`` (:data:`GAIT_DIMENSIONS`)."""
    missing = {f.name for f in fields(gait)} - set(GAIT_DIMENSIONS)
    if missing:
        raise ValueError(f"gait parameters without a dimension: {sorted(missing)}")
    out = {}
    for name, dims in GAIT_DIMENSIONS.items():
        value = getattr(gait, name) * r.of(*dims)
        out[name] = max(1, round(value)) if name == "touchdown_samples" else value
    return replace(gait, **out)


@dataclass(frozen=True)
class CrawlScale:
    """Every robot-dependent number of the crawl (SI units; module docstring: the rule).

    Attributes:
        name: the robot's name (``"littledog"``).
        ratios: the robot's :class:`~wbj.robots.scales.Ratios` to LittleDog.
        gait: the crawl's :class:`~wbj.locomotion.gait.GaitParams`.
        footholds: the foothold rules' lengths.
        step: the step's lengths and counts.
        legs: the legs' IK and clearance for the planners.
        settle_time: [s] standing before the first step.
        after_fall: [s] simulated after a fall.
        time_slack: [s] the time budget's slack.
        block_size: [m] side of a rough terrain's square block.
        max_block_height: [m] a rough terrain's highest block top.
        rough_start_x, rough_end_x: [m] where the blocks begin and end along x.
        half_width: [m] the blocks cover ``|y| <=`` this.
        block_depth: [m] how far a block reaches below the plane.
        speeds: the speed-timed gait's stride table (:func:`~wbj.locomotion.gait.
            gait_for_speed`).
        stair_rise, stair_tread, stair_landing: [m] the flight of stairs' rise, tread and
            landing.
        stair_start_x, stair_end_x: [m] where the stairs' block grid begins (the first rise)
            and ends along x.
        com_offset: (2,) [m] the standing COM's offset from the feet's centroid, body x and y
            (:class:`~wbj.locomotion.footholds.FootholdPlanner`'s; ``None``: LittleDog's, whose
            COM the gait aims at the centroid itself).
    """

    name: str
    ratios: Ratios
    gait: GaitParams
    footholds: FootholdLengths
    step: StepLengths
    legs: LegGeometry
    settle_time: float
    after_fall: float
    time_slack: float
    block_size: float
    max_block_height: float
    rough_start_x: float
    rough_end_x: float
    half_width: float
    block_depth: float
    speeds: SpeedTable
    stair_rise: float
    stair_tread: float
    stair_landing: float
    stair_start_x: float
    stair_end_x: float
    com_offset: tuple[float, float] | None = None

    def terrain(self, kind: str, seed: int = 0,
                max_height: float | None = None) -> FlatTerrain | BlockTerrain:  # fmt: skip
        """The terrain ``kind`` (``"flat"``, ``"rough"`` of ``seed``, blocks up to
        ``max_height`` [m], default :attr:`max_block_height`, or ``"stairs"``, ``max_height``
        ``None``) for this robot; LittleDog's is :func:`~wbj.locomotion.terrain.make_terrain`'s."""
        if self.name == "littledog":
            return make_terrain(kind, seed, max_height)
        if kind == "flat":
            return FlatTerrain()
        if kind == "rough":
            height = self.max_block_height if max_height is None else float(max_height)
            return BlockTerrain(seed=int(seed), max_height=height, block_size=self.block_size,
                                x_start=self.rough_start_x, x_end=self.rough_end_x,
                                half_width=self.half_width, depth=self.block_depth)  # fmt: skip
        if kind == "stairs":
            if max_height is not None:
                raise ValueError("max_height applies to the rough terrain, not to the stairs")
            return StairTerrain(max_height=STAIR_STEPS * self.stair_rise,
                                block_size=self.block_size, x_start=self.stair_start_x,
                                x_end=self.stair_end_x, half_width=self.half_width,
                                depth=self.block_depth, rise=self.stair_rise,
                                tread=self.stair_tread, landing=self.stair_landing)  # fmt: skip
        return make_terrain(kind)  # ValueError naming the terrains


LITTLEDOG_CRAWL = CrawlScale(
    name="littledog", ratios=Ratios(), gait=DEFAULT_GAIT, footholds=DEFAULT_FOOTHOLD_LENGTHS,
    step=DEFAULT_STEP_LENGTHS, legs=LITTLEDOG_LEGS, settle_time=SETTLE_TIME,
    after_fall=AFTER_FALL, time_slack=TIME_SLACK, block_size=BLOCK_SIZE,
    max_block_height=MAX_BLOCK_HEIGHT, rough_start_x=ROUGH_START_X, rough_end_x=ROUGH_END_X,
    half_width=HALF_WIDTH, block_depth=BLOCK_DEPTH, speeds=DEFAULT_SPEEDS,
    stair_rise=STAIR_RISE, stair_tread=STAIR_TREAD, stair_landing=STAIR_LANDING,
    stair_start_x=STAIR_START_X, stair_end_x=ROUGH_END_X,
)  # fmt: skip
"""LittleDog's crawl: the module constants, unscaled (its stairs' grid ends where the rough
terrain's does, :func:`~wbj.locomotion.terrain.make_terrain`)."""


def _front_feet_x(robot: Robot | None) -> float:
    """[m] the front feet's x in the body frame, standing posture (LittleDog's: 0.0667 m)."""
    if robot is None:
        from wbj.kinematics import feet_body
        from wbj.model import Q_NOMINAL

        return float(feet_body(Q_NOMINAL)[:2, 0].max())
    return float(robot.kinematics.feet_body(robot.q_nominal)[:2, 0].max())


_cache: dict[str, CrawlScale] = {}


def crawl_scale(robot: Robot | None = None) -> CrawlScale:
    """The :class:`CrawlScale` of ``robot`` (``None``: :data:`LITTLEDOG_CRAWL`, LittleDog's
    constants themselves)."""
    if robot is None:
        return LITTLEDOG_CRAWL
    cached = _cache.get(robot.model_hash)
    if cached is not None:
        return cached
    from wbj.locomotion.robot_leg import RobotLegs
    from wbj.robots.scales import scales

    s = scales(robot)
    r = ratios(robot)
    ll, t = r.length, r.time  # l and t of the rule
    f = DEFAULT_FOOTHOLD_LENGTHS
    footholds = FootholdLengths(
        edge_margin=f.edge_margin * ll, tall_edge_margin=f.tall_edge_margin * ll,
        tall_step=f.tall_step * ll, leg_clearance=f.leg_clearance * ll,
        body_spread=f.body_spread * ll, foot_gap=f.foot_gap * ll,
        pose_heights=tuple(dz * ll for dz in f.pose_heights), grid_step=f.grid_step * ll,
    )  # fmt: skip
    d = DEFAULT_STEP_LENGTHS
    step = StepLengths(
        swing_leg_clearance=d.swing_leg_clearance * ll,
        max_extra_clearance=d.max_extra_clearance * ll, raise_step=d.raise_step * ll,
        path_spacing=d.path_spacing * ll, top_face_tolerance=d.top_face_tolerance * ll,
        ground_pad=d.ground_pad * ll, ground_spacing=d.ground_spacing * ll,
        potential_extra=d.potential_extra * ll, load_held=max(1, round(d.load_held * t)),
    )  # fmt: skip
    front, front_ld = _front_feet_x(robot), _front_feet_x(None)
    start = front + (ROUGH_START_X - front_ld) * ll
    stairs = front + (STAIR_START_X - front_ld) * ll
    v = DEFAULT_SPEEDS
    speeds = SpeedTable(
        min_stride=v.min_stride * ll, max_stride=v.max_stride * ll,
        slow_speed=v.slow_speed * ll / t, fast_speed=v.fast_speed * ll / t,
        max_speed=v.max_speed * ll / t, load_typical=v.load_typical * t,
    )  # fmt: skip
    q = robot.q_nominal
    offset = robot.kinematics.com_body(q)[:2] - robot.kinematics.feet_body(q)[:, :2].mean(axis=0)
    out = CrawlScale(
        name=robot.name, ratios=r, gait=scaled_gait(DEFAULT_GAIT, r), footholds=footholds,
        step=step, legs=RobotLegs(robot, s.joint_lower, s.joint_upper, AXIS_SPACING * ll),
        settle_time=SETTLE_TIME * t, after_fall=AFTER_FALL * t, time_slack=TIME_SLACK * t,
        block_size=BLOCK_SIZE * ll,
        max_block_height=round(ROBOT_BLOCK_SHARE * robot.leg_length, 3),
        rough_start_x=start, rough_end_x=start + (ROUGH_END_X - ROUGH_START_X) * ll,
        half_width=HALF_WIDTH * ll, block_depth=BLOCK_DEPTH * ll, speeds=speeds,
        stair_rise=STAIR_RISE * ll, stair_tread=STAIR_TREAD * ll,
        stair_landing=STAIR_LANDING * ll, stair_start_x=stairs,
        stair_end_x=stairs + (ROUGH_END_X - STAIR_START_X) * ll,
        com_offset=(float(offset[0]), float(offset[1])),
    )  # fmt: skip
    _cache[robot.model_hash] = out
    return out
