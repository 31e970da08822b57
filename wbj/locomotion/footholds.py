"""Footholds on the known terrain map (no perception): where each swing foot is put down.

How a foothold is chosen (:class:`FootholdPlanner`):

1. **Nominal pattern.** Leg ``i``'s ``k``-th foothold is its start position moved ``k`` strides
   forward: ``p_i,k = p_i,0 + k L x̂`` (``L`` the stride [m]), so every leg advances one stride
   per gait cycle and the stance keeps its shape.
2. **On a block top, away from its edges.** On a :class:`~wbj.locomotion.terrain.BlockTerrain`,
   a foothold lies at least ``edge_margin`` inside the edges of the block under it (so the foot
   lands on the top face, never on an edge or a side), and :data:`TALL_EDGE_MARGIN` inside an
   edge whose neighbour is :data:`TALL_STEP` higher (the shin leans over that edge); on the
   flat pad, as far from a block's side. The foothold height is that block's top (the ground
   plane on the pad).
3. **The whole leg, not the foot point** (with ``com_height`` given). The leg's collision
   cylinders (:data:`wbj.model.LEG_CYLINDERS`) must stay :data:`LEG_CLEARANCE` above the
   terrain, and the leg inside its workspace (a closed-form IK solution on the nominal knee
   branch, every joint :data:`LIMIT_MARGIN` inside its limits, the foot within
   :data:`MAX_EXTENSION` of the leg's full length from the hip), for every body pose the foot
   will stand under: the body of each support polygon the foothold belongs to, from its
   touchdown to its next lift-off: the gait's COM goal of each of those steps for the nominal
   feet, ±``BODY_SPREAD`` along x, with the body pose :meth:`FootholdPlanner.pose_for`
   chooses. Candidates are taken on a 5 mm grid around the nominal point, nearest first; the
   first that passes wins. If none passes, the candidate with the largest
   worst-case clearance is taken (and ``Foothold.fits`` is ``False``).
4. **Apart from the other foot of its side.** A foothold keeps :data:`FOOT_GAP` along x from
   the foothold of the same side's other leg that is down when it lands (a hind foot behind,
   a front foot ahead), unless only a candidate nearer fits: the hind swing foot otherwise
   meets the front leg's lower leg when both are pushed towards one block.
5. **Foot centre.** The target of the swing-foot task is the foot-sphere centre: the foothold
   point plus the foot radius up.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from wbj.locomotion.body_pose import MAX_PITCH, BodyPose, body_pose, pitch_rotation
from wbj.locomotion.gait import CRAWL_SEQUENCE, com_target
from wbj.locomotion.leg import LITTLEDOG_LEGS, LegGeometry
from wbj.model import FOOT_RADIUS, LEGS

__all__ = [
    "BODY_SPREAD",
    "DEFAULT_FOOTHOLD_LENGTHS",
    "EDGE_MARGIN",
    "FOOT_GAP",
    "INCLINE_PITCH_SHARE",
    "INCLINE_POSE_HEIGHTS",
    "LEG_CLEARANCE",
    "LIMIT_MARGIN",
    "MAX_EXTENSION",
    "POSE_HEIGHTS",
    "REACH_EXTENSION",
    "TALL_EDGE_MARGIN",
    "TALL_STEP",
    "Foothold",
    "FootholdLengths",
    "FootholdPlanner",
]

EDGE_MARGIN = 0.012  # [m] a foothold lies at least this far inside its block's edges
TALL_EDGE_MARGIN = 0.02  # [m] and this far inside an edge whose neighbour is TALL_STEP higher
TALL_STEP = 0.01  # [m] a neighbour this much higher than the foothold's block is "tall"
LEG_CLEARANCE = 0.006  # [m] the leg's cylinders stay this far above the terrain (surface)
LIMIT_MARGIN = 0.15  # [rad] every joint of a planned leg posture stays this far inside its limits
MAX_EXTENSION = 0.95  # [-] a planned foot stays within this share of the leg's full length
REACH_EXTENSION = 0.97  # [-] the body pose is lowered for a leg stretched beyond this share
BODY_SPREAD = 0.01  # [m] the COB is checked this far ahead and behind each planned COM goal
FOOT_GAP = 0.02  # [m] a foothold keeps this far along x from the same side's other foot
POSE_HEIGHTS = (0.0, -0.005, -0.01, -0.015, -0.02, -0.025, -0.03)
"""[m] offsets of the body height from the rule's, tried in this order by
:meth:`FootholdPlanner.pose_for`, down to the rule's rise above the lowest foot."""
INCLINE_PITCH_SHARE = 0.5  # [-] on an inclined terrain the pitch is clipped to this share of
# the incline (0.19 rad on the 4 cm / 10 cm stairs) instead of MAX_PITCH. The feet's slope swings
# between 0 and 0.5 rad from one step to the next as the pairs land on different treads; at the
# whole incline (0.38 rad) a COM shift turns the body by up to 0.2 rad and the hips move +-2 cm
# under a trailing front leg (its shin met the riser in the task-priority walk); at MAX_PITCH
# the hind legs on the landing fold under a body pitched too little on the way down. Chosen on
# the stairs walk: 0.15 and 0.2 rad walk the flight with hybrid and task-priority, 0.1 and 0.38 not.
INCLINE_POSE_HEIGHTS = tuple(
    sorted({*POSE_HEIGHTS, *(-dz for dz in POSE_HEIGHTS)}, key=lambda d: (abs(d), d))
)
"""[m] on an inclined terrain (a flight of stairs, ``terrain.incline > 0``), the offsets
:meth:`FootholdPlanner.pose_for` tries next when none of :data:`POSE_HEIGHTS` passes: as far
below the rule's height and as far above it, nearest first, past the floor of the lowest foot.
A flight puts up to two rises (8 cm) under one stance: climbing, a front foot left on a tread
below the next riser trails under a body raised by the feet already higher, stretched, its shin
on the riser's edge (unless the body comes down below that floor); descending, a hind foot on
the landing folds under a body lowered for the feet already below (unless it rises above the
rule). Random blocks have no incline: their poses never reach these."""
_GRID_STEP = 0.005  # [m] spacing of the candidate footholds around the nominal point
_GRID_X = 8  # candidates up to _GRID_X steps ahead and behind (4 cm)
_GRID_Y = 3  # and _GRID_Y steps to either side (1.5 cm)


@dataclass(frozen=True)
class FootholdLengths:
    """The lengths [m] of the foothold rules (module docstring), LittleDog's by default: the
    module's constants. :func:`wbj.locomotion.scale.crawl_scale` scales them to another robot
    (``· l``); a planner uses its instance's, never the constants directly."""

    edge_margin: float = EDGE_MARGIN
    tall_edge_margin: float = TALL_EDGE_MARGIN
    tall_step: float = TALL_STEP
    leg_clearance: float = LEG_CLEARANCE
    body_spread: float = BODY_SPREAD
    foot_gap: float = FOOT_GAP
    pose_heights: tuple[float, ...] = POSE_HEIGHTS
    grid_step: float = _GRID_STEP

    def __post_init__(self) -> None:
        for name in ("edge_margin", "tall_edge_margin", "tall_step", "leg_clearance",
                     "body_spread", "foot_gap", "grid_step"):  # fmt: skip
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"foothold length {name} must be finite and >= 0 [m], got {value}")
        if not self.grid_step > 0:
            raise ValueError(f"foothold grid_step must be > 0 [m], got {self.grid_step}")

    @property
    def incline_pose_heights(self) -> tuple[float, ...]:
        """[m] :data:`INCLINE_POSE_HEIGHTS` of these :attr:`pose_heights` (LittleDog's: that
        constant's values): each offset below the rule's height and as far above it, nearest
        first."""
        return tuple(
            sorted({*self.pose_heights, *(-dz for dz in self.pose_heights)},
                   key=lambda d: (abs(d), d))
        )  # fmt: skip


DEFAULT_FOOTHOLD_LENGTHS = FootholdLengths()


def _in_workspace(pose) -> bool:
    """The workspace rule: joints :data:`LIMIT_MARGIN` inside their limits, the foot within
    :data:`MAX_EXTENSION` of the leg's length."""
    return pose.limit_margin >= LIMIT_MARGIN and pose.extension <= MAX_EXTENSION


def _unmoved(p: np.ndarray, q: np.ndarray) -> bool:
    """``np.allclose(p, q, atol=1e-12)`` (its default ``rtol`` 1e-5) for two finite (2,) points
    [m], in plain floats: ``|p - q| <= atol + rtol |q|`` per coordinate, the same IEEE operations
    in the same order (numpy's wrapper costs ~20 µs a call)."""
    pairs = zip(p.tolist(), q.tolist(), strict=True)
    return all(abs(a - b) <= 1e-12 + 1e-05 * abs(b) for a, b in pairs)


class Foothold(NamedTuple):
    """A chosen foothold (world frame, SI units)."""

    leg: str
    index: int  # k: the k-th foothold of this leg (0 = where it started)
    nominal_xy: np.ndarray  # (2,) [m] the nominal pattern's point
    ground: np.ndarray  # (3,) [m] the contact point on the terrain's top surface
    foot_centre: np.ndarray  # (3,) [m] the swing-foot target: ground + foot radius up
    moved: float  # [m] horizontal distance from the nominal point to the chosen one
    clearance: float  # [m] worst-case leg clearance over the stance (inf: not checked)
    fits: bool  # clearance and workspace rules met (True when not checked)


class FootholdPlanner:
    """Chooses footholds on ``terrain`` for a crawl of stride ``stride`` [m] along +x.

    Args:
        terrain: any object with ``height_at(x, y)``; a ``block_at(x, y)`` method (as
            :class:`~wbj.locomotion.terrain.BlockTerrain` has) enables the on-the-block-top rule.
        start_xy: (4, 2) [m] the feet's start points, ``LEGS`` order.
        stride: [m] forward advance of each foot per gait cycle, > 0.
        edge_margin: [m] see :data:`EDGE_MARGIN`.
        foot_radius: [m] radius of the foot sphere.
        com_height: [m] the COM's height above the mean foot height (the body pose rule); with
            it, every foothold is checked for the whole leg (rule 3), without it only rule 2.
        com_margin: [m] the gait's static margin of the COM goals (``GaitParams.margin``).
        lengths: the rules' lengths (:class:`FootholdLengths`; default LittleDog's); its
            ``edge_margin`` unless ``edge_margin`` is given.
        legs: the legs' inverse kinematics and clearance (:class:`~wbj.locomotion.leg.
            LegGeometry`; default LittleDog's, :data:`~wbj.locomotion.leg.LITTLEDOG_LEGS`).
        com_offset: (2,) [m] where the COM stands relative to the centroid of the feet in the
            robot's standing posture: the COM goals aim at the feet's centroid plus it
            (:meth:`com_aim`; ``None``, LittleDog's, at the centroid itself).
    """

    def __init__(
        self,
        terrain,
        start_xy: np.ndarray,
        stride: float,
        edge_margin: float | None = None,
        foot_radius: float = FOOT_RADIUS,
        com_height: float | None = None,
        com_margin: float = 0.025,
        *,
        lengths: FootholdLengths = DEFAULT_FOOTHOLD_LENGTHS,
        legs: LegGeometry = LITTLEDOG_LEGS,
        com_offset: np.ndarray | None = None,
    ) -> None:
        if edge_margin is None:
            edge_margin = lengths.edge_margin
        start = np.asarray(start_xy, dtype=float)
        if start.shape != (4, 2) or not np.all(np.isfinite(start)):
            raise ValueError(f"start_xy must be a finite (4, 2) array [m], got shape {start.shape}")
        if not (math.isfinite(stride) and stride > 0):
            raise ValueError(f"stride must be finite and > 0 [m], got {stride}")
        if not (math.isfinite(edge_margin) and edge_margin >= 0):
            raise ValueError(f"edge_margin must be finite and >= 0 [m], got {edge_margin}")
        self.terrain = terrain
        self.start_xy = start
        self.stride = float(stride)
        self.edge_margin = float(edge_margin)
        self.foot_radius = float(foot_radius)
        self.com_height = None if com_height is None else float(com_height)
        self.com_margin = float(com_margin)
        # [rad] a flight of stairs' incline (0 on flat ground and blocks): the body's pitch may
        # follow the feet further (INCLINE_PITCH_SHARE of it, not MAX_PITCH) and its height
        # search goes on past the floor (INCLINE_POSE_HEIGHTS; a robot's, of its scaled
        # pose_heights: FootholdLengths.incline_pose_heights)
        self.incline = float(getattr(terrain, "incline", 0.0))
        if not (math.isfinite(self.incline) and 0.0 <= self.incline < math.pi / 2):
            raise ValueError(f"terrain incline must be in [0, pi/2) [rad], got {self.incline}")
        self.max_pitch = max(MAX_PITCH, INCLINE_PITCH_SHARE * self.incline)  # [rad] pose_for's
        self.lengths = lengths
        self._incline_heights = lengths.incline_pose_heights  # [m] INCLINE_POSE_HEIGHTS's
        self.legs = legs
        self.com_offset = None if com_offset is None else np.array(com_offset, dtype=float)
        if self.com_offset is not None and (
            self.com_offset.shape != (2,) or not np.all(np.isfinite(self.com_offset))
        ):
            raise ValueError(f"com_offset must be a finite (2,) array [m], got {com_offset!r}")
        self._cob_from_com = -legs.nominal_com  # (3,) [m] body frame, nominal posture
        self._cache: dict[tuple[str, int], Foothold] = {}
        self._goal_poses: dict[tuple[int, bool], tuple[np.ndarray, BodyPose]] = {}

    def com_aim(self, feet_xy: np.ndarray) -> np.ndarray:
        """(4, 2) [m] the feet ``feet_xy`` (4, 2) whose centroid the COM goals aim at: the feet
        themselves (LittleDog), or moved by :attr:`com_offset` (the robot's COM stands off the
        centre of its feet: A1's 3.4 cm behind it), so that the body keeps its standing place
        over the feet."""
        if self.com_offset is None:
            return feet_xy
        return np.asarray(feet_xy, dtype=float) + self.com_offset

    def nominal_xy(self, leg: str, index: int) -> np.ndarray:
        """(2,) [m] leg ``leg``'s ``index``-th point of the nominal pattern."""
        return self.start_xy[LEGS.index(leg)] + np.array([index * self.stride, 0.0])

    def _nominal_feet(self, steps_done: int) -> np.ndarray:
        """(4, 3) [m] the nominal ground points of the four feet after ``steps_done`` steps."""
        feet = np.zeros((4, 3))
        for j, leg in enumerate(LEGS):
            pos = CRAWL_SEQUENCE.index(leg)
            swings = (steps_done - pos + 3) // 4 if steps_done > pos else 0
            xy = self.on_block_top(self.nominal_xy(leg, swings))
            feet[j] = (xy[0], xy[1], self.terrain.height_at(float(xy[0]), float(xy[1])))
        return feet

    def pose_for(
        self, feet_ground: np.ndarray, com_xy: np.ndarray, before: np.ndarray | None = None
    ) -> BodyPose:
        """The body pose for the feet ``feet_ground`` (4, 3) [m] with the COM over ``com_xy``
        (2,) [m]: :func:`~wbj.locomotion.body_pose.body_pose`'s height and pitch if every leg
        is then within :data:`REACH_EXTENSION` of its length, :data:`LIMIT_MARGIN` inside its
        joint limits and :data:`LEG_CLEARANCE` above the terrain (with
        ``before`` (4, 3) [m], the feet before the step's swing, too: the body reaches this
        pose during the COM shift, the swing foot still where it was), else
        the nearest pose that is (:data:`POSE_HEIGHTS` below the rule's height, each with the
        pitch, half of it and none, heights nearest the rule's first, down to the mean foot
        height's rise above the lowest foot). A COM raised by the mean foot height stretches
        a leg whose foot stayed low (a front foot on the ground with the other on a 5 cm
        block), so the body comes down until that leg reaches; with level feet the rule's
        height is kept (a 10 cm stride on flat ground walks at it, not 5 mm lower). If no
        candidate passes, the one with the least over-extension (then the largest clearance)
        is taken.

        On an inclined terrain (a flight of stairs: ``terrain.incline`` [rad] > 0) the pitch is
        clipped to :data:`INCLINE_PITCH_SHARE` of that incline instead of :data:`MAX_PITCH`
        (when that is larger), and if no height of
        :data:`POSE_HEIGHTS` down to the floor passes, the heights of
        :data:`INCLINE_POSE_HEIGHTS` below the floor and above the rule are tried next (the
        least bad of all is still the fallback). With no incline (flat ground, blocks) neither
        applies."""
        feet = np.asarray(feet_ground, dtype=float)
        pose = body_pose(feet, self.com_height, self.max_pitch)
        best, best_key = None, None
        raised = float(feet[:, 2].mean() - feet[:, 2].min())  # [m] the rule's rise over the
        # lowest foot: the body comes down by at most that (on level feet, never)
        heights = [dz for dz in self.lengths.pose_heights if dz >= -raised - 1e-12]
        if self.incline > 0.0:  # a flight: then past the floor and above the rule
            heights += [dz for dz in self._incline_heights if dz not in heights]
        for dz in heights:
            for pitch in dict.fromkeys((pose.pitch, 0.5 * pose.pitch, 0.0)):
                trial = BodyPose(pose.com_z + dz, pitch, pitch_rotation(pitch))
                clearance, worst = self._legs_clearance(feet, com_xy, trial)
                if before is not None:
                    c_before, w_before = self._legs_clearance(before, com_xy, trial)
                    worst = max(worst, w_before)
                    clearance = None if worst > 0 else min(clearance, c_before)
                if clearance is not None and clearance >= self.lengths.leg_clearance:
                    return trial
                key = (worst, -(clearance if clearance is not None else -math.inf))
                if best_key is None or key < best_key:
                    best, best_key = trial, key
        return best

    def _legs_clearance(
        self, feet: np.ndarray, com_xy: np.ndarray, pose: BodyPose, strict: bool = False
    ):
        """``(clearance, excess)``: [m] the smallest clearance of the four legs in ``pose``
        (``None`` if a leg is outside the workspace rule), and [-] how far the worst leg is
        outside that rule (0 inside; its extension over :data:`REACH_EXTENSION`, or with
        ``strict`` :data:`MAX_EXTENSION`, plus its joints' excess over :data:`LIMIT_MARGIN`
        [rad]; 10 if out of reach)."""
        x_b = self.body_at(np.array([com_xy[0], com_xy[1], pose.com_z]), pose.R_b)
        legs, excess = [], 0.0
        for j, leg in enumerate(LEGS):
            centre = feet[j] + np.array([0.0, 0.0, self.foot_radius])
            leg_pose = self.legs.ik(leg, pose.R_b.T @ (centre - x_b))
            if leg_pose is None:
                return None, 10.0
            over = max(0.0, leg_pose.extension - (MAX_EXTENSION if strict else REACH_EXTENSION))
            over += max(0.0, LIMIT_MARGIN - leg_pose.limit_margin)
            excess = max(excess, over)
            legs.append((leg, leg_pose))
        if excess > 0:
            return None, excess
        worst = math.inf
        for leg, leg_pose in legs:
            worst = min(worst, self.legs.clearance(self.terrain, leg, leg_pose.q, x_b, pose.R_b))
        return worst, 0.0

    def _com_goal(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """``(com_xy, feet)``: where the gait puts the COM before the swing of step ``n`` (the
        nominal feet after ``n`` steps, :func:`~wbj.locomotion.gait.com_target`), and those
        feet (4, 3) [m]."""
        feet = self._nominal_feet(n)
        swing = LEGS.index(CRAWL_SEQUENCE[n % 4])
        support = feet[[j for j in range(4) if j != swing], :2]
        return com_target(support, self.com_aim(feet[:, :2]), self.com_margin), feet

    def _goal_pose(self, n: int, landing: bool) -> tuple[np.ndarray, BodyPose]:
        """``(com_xy, pose)``: step ``n``'s COM goal (2,) [m] (:meth:`_com_goal`) and the body
        pose there (:meth:`pose_for`, the feet before the swing as ``before``) for the nominal
        feet before the swing or, with ``landing``, with step ``n``'s swing foot already down
        on its next nominal point. Both depend on ``n`` and ``landing`` alone (the planner's
        terrain and numbers are fixed), so each is computed once and shared by the footholds
        that stand under it (read-only arrays)."""
        key = (n, landing)
        if key not in self._goal_poses:
            com_xy, before = self._com_goal(n)
            feet = before.copy()
            if landing:  # the swing foot is down after this step's swing
                j = LEGS.index(CRAWL_SEQUENCE[n % 4])
                feet[j] = self._nominal_feet(n + 1)[j]
            pose = self.pose_for(feet, com_xy, before)
            com_xy.setflags(write=False)
            pose.R_b.setflags(write=False)
            self._goal_poses[key] = (com_xy, pose)
        return self._goal_poses[key]

    def _stance_bodies(self, leg: str, index: int) -> list[tuple[np.ndarray, np.ndarray]]:
        """The body poses ``(x_b, R_b)`` the ``index``-th foothold of ``leg`` stands under: at
        the COM goal of every step from the one that puts it down to the one that lifts it
        again, and ``BODY_SPREAD`` ahead and behind each (the COM lags and overshoots)."""
        landing = 4 * (index - 1) + CRAWL_SEQUENCE.index(leg)  # the step that puts it down
        poses = []
        for n in range(landing, landing + 5):
            com_xy, pose = self._goal_pose(n, n == landing)
            spread = self.lengths.body_spread
            for dx in (-spread, 0.0, spread):
                com = np.array([com_xy[0] + dx, com_xy[1], pose.com_z])
                poses.append((self.body_at(com, pose.R_b), pose.R_b))
        return poses

    def check(
        self, leg: str, ground: np.ndarray, bodies, floor: float = -math.inf
    ) -> tuple[float, bool]:
        """``(clearance, fits)``: the worst leg clearance [m] over ``bodies`` (a list of
        ``(x_b, R_b)``) with the foot at ``ground`` (3,) [m], and whether the rules hold. Once
        the clearance falls below ``floor`` [m] the check stops (``fits`` ``False``, the
        clearance so far): the caller has a better candidate."""
        centre = np.asarray(ground, dtype=float) + np.array([0.0, 0.0, self.foot_radius])
        worst, fits = math.inf, True
        for x_b, R_b in bodies:
            pose = self.legs.ik(leg, R_b.T @ (centre - x_b))
            if pose is None:
                return -math.inf, False
            if not _in_workspace(pose):
                fits = False
            worst = min(worst, self.legs.clearance(self.terrain, leg, pose.q, x_b, R_b))
            if worst < floor:
                return worst, False
        return worst, fits and worst >= self.lengths.leg_clearance

    def clearance_at(
        self, leg: str, foot_centre: np.ndarray, x_b: np.ndarray, R_b: np.ndarray
    ) -> float | None:
        """[m] ``leg``'s cylinders' clearance above the terrain with its foot centre at
        ``foot_centre`` (3,) [m] under the body pose ``x_b`` (3,) [m], ``R_b`` (3, 3); ``None``
        if the point is out of the leg's reach."""
        pose = self.legs.ik(leg, R_b.T @ (np.asarray(foot_centre, dtype=float) - x_b))
        if pose is None:
            return None
        return self.legs.clearance(self.terrain, leg, pose.q, x_b, R_b)

    def body_at(self, com: np.ndarray, R_b: np.ndarray) -> np.ndarray:
        """(3,) [m] the COB of a body in the nominal posture with COM ``com`` (3,) [m] and
        rotation ``R_b``."""
        return np.asarray(com, dtype=float) + R_b @ self._cob_from_com

    def _candidates(self, nominal: np.ndarray) -> list[np.ndarray]:
        """Footholds obeying rule 2 on a grid around ``nominal`` (2,) [m], nearest first."""
        out = []
        for ix in range(-_GRID_X, _GRID_X + 1):
            for iy in range(-_GRID_Y, _GRID_Y + 1):
                p = nominal + self.lengths.grid_step * np.array([ix, iy])
                if _unmoved(p, self.on_block_top(p)):
                    out.append(p)
        first = self.on_block_top(nominal)
        out.sort(key=lambda p: float(np.linalg.norm(p - nominal)))
        return [first, *out]

    def foothold(self, leg: str, index: int) -> Foothold:
        """Leg ``leg``'s ``index``-th foothold (``index >= 0``; 0 is its start point)."""
        if leg not in LEGS:
            raise ValueError(f"unknown leg {leg!r}; legs are {LEGS}")
        if index < 0:
            raise ValueError(f"foothold index must be >= 0, got {index}")
        key = (leg, index)
        if key not in self._cache:
            self._cache[key] = self._choose(leg, index)
        return self._cache[key]

    def _ground(self, xy: np.ndarray) -> np.ndarray:
        return np.array([xy[0], xy[1], float(self.terrain.height_at(float(xy[0]), float(xy[1])))])

    def _choose(self, leg: str, index: int) -> Foothold:
        nominal = self.nominal_xy(leg, index)
        best_xy, clearance, fits = self.on_block_top(nominal), math.inf, True
        if self.com_height is not None and index > 0:
            bodies = self._stance_bodies(leg, index)
            best_score = -math.inf
            candidates = self._candidates(nominal)
            apart = [xy for xy in candidates if self._apart(leg, index, xy)]
            rest = [xy for xy in candidates if not self._apart(leg, index, xy)]
            best_ok = None  # (clearance, xy) of the first candidate that fits
            for n, xy in enumerate(apart + rest):
                if n == len(apart) and best_ok is not None:
                    break  # the candidates too near the other foot only if no other fits
                floor = best_ok[0] if best_ok else min(best_score, self.lengths.leg_clearance)
                c, ok = self.check(leg, self._ground(xy), bodies, floor)
                if ok:
                    best_ok = (c, xy)
                    break
                if c > best_score:
                    best_xy, clearance, fits, best_score = xy, c, False, c
            if best_ok is not None:
                clearance, best_xy, fits = best_ok[0], best_ok[1], True
        ground = self._ground(best_xy)
        centre = ground + np.array([0.0, 0.0, self.foot_radius])
        moved = float(np.linalg.norm(best_xy - nominal))
        return Foothold(leg, index, nominal, ground, centre, moved, clearance, fits)

    def _apart(self, leg: str, index: int, xy: np.ndarray) -> bool:
        """Rule 4: ``xy`` (2,) [m] as ``leg``'s ``index``-th foothold keeps :data:`FOOT_GAP`
        along x from the foothold of the other leg of its side that is down when it lands: a
        hind foot behind the front foot's ``index - 1``-th, a front foot ahead of the hind
        foot's ``index``-th (so a swinging hind foot never meets the front leg's foot and
        shin)."""
        side = leg[1]
        if leg[0] == "B":
            other = self.foothold("F" + side, index - 1).ground
            return float(xy[0]) <= float(other[0]) - self.lengths.foot_gap
        other = self.foothold("B" + side, index).ground
        return float(xy[0]) >= float(other[0]) + self.lengths.foot_gap

    def on_block_top(self, xy: np.ndarray) -> np.ndarray:
        """(2,) [m] the point nearest ``xy`` at least ``edge_margin`` inside the block under it,
        and at least :data:`TALL_EDGE_MARGIN` inside an edge whose neighbour across is
        :data:`TALL_STEP` or more higher (the shin leans over that edge and meets the higher
        block's side); ``xy`` itself where there is no block (the flat pad), but as far from a
        block's side (``edge_margin``, or :data:`TALL_EDGE_MARGIN` from a block that high)."""
        block_at = getattr(self.terrain, "block_at", None)
        point = np.array(xy, dtype=float)
        tall_margin, tall_step = self.lengths.tall_edge_margin, self.lengths.tall_step
        if block_at is None:
            return point
        block = block_at(float(point[0]), float(point[1]))
        if block is None:  # flat pad: keep the foot clear of a block's side
            for sign in (1.0, -1.0):
                for margin in (tall_margin, self.edge_margin):
                    side = block_at(float(point[0] + sign * margin), float(point[1]))
                    if side is None:
                        continue
                    if margin == tall_margin and side.top < tall_step:
                        continue  # a low block: the plain edge margin
                    point[0] = (side.x_min if sign > 0 else side.x_max) - sign * margin
                    break
            return point
        for axis, lo, hi in ((0, block.x_min, block.x_max), (1, block.y_min, block.y_max)):
            half = 0.5 * (hi - lo) - 1e-6
            margins = []
            for sign, edge in ((-1.0, lo), (1.0, hi)):
                probe = [float(point[0]), float(point[1])]
                probe[axis] = edge + sign * 1e-4  # just across the edge
                other = block_at(probe[0], probe[1])
                # across the edge: a neighbour block, or the pad (plane) for the first column
                top = other.top if other is not None else float(self.terrain.height_at(*probe))
                tall = top - block.top >= tall_step
                margins.append(min(tall_margin if tall else self.edge_margin, half))
            a, b = lo + margins[0], hi - margins[1]
            if a > b:  # both margins do not fit: the middle between them
                a = b = 0.5 * (a + b)
            point[axis] = min(max(point[axis], a), b)
        return point


def highest_ground(
    terrain, a_xy: np.ndarray, b_xy: np.ndarray, pad: float = 0.02, spacing: float = 0.005
) -> float:
    """[m] the highest terrain top within ``pad`` [m] of the segment ``a_xy``-``b_xy`` (2,) [m],
    sampled every ``spacing`` [m] along it and at ``±pad`` across and beyond its ends."""
    a, b = np.asarray(a_xy, dtype=float), np.asarray(b_xy, dtype=float)
    span = b - a
    length = float(np.linalg.norm(span))
    along = span / length if length > 0 else np.array([1.0, 0.0])
    across = np.array([-along[1], along[0]])
    n = max(2, math.ceil((length + 2 * pad) / spacing) + 1)
    top = -math.inf
    for s in np.linspace(-pad, length + pad, n):
        for c in (-pad, 0.0, pad):
            p = a + s * along + c * across
            top = max(top, float(terrain.height_at(float(p[0]), float(p[1]))))
    return top
