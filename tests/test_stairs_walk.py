"""The stairs (two 4 cm rises up, a landing, two down): the inclined-terrain rules of the body
pose (:meth:`wbj.locomotion.footholds.FootholdPlanner.pose_for`) on hand-built geometry, and the
hybrid controller's crawl up, across and down the whole flight."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wbj.locomotion.body_pose import MAX_PITCH, body_pose
from wbj.locomotion.footholds import (
    INCLINE_PITCH_SHARE,
    INCLINE_POSE_HEIGHTS,
    LEG_CLEARANCE,
    POSE_HEIGHTS,
    FootholdPlanner,
)
from wbj.locomotion.terrain import (
    STAIR_INCLINE,
    STAIR_RISE,
    STAIR_STEPS,
    STAIR_TREAD,
    make_terrain,
)
from wbj.locomotion.walk import walk

START = np.array([[0.067, 0.074], [0.067, -0.074], [-0.067, 0.074], [-0.067, -0.074]])
COM_HEIGHT = 0.13  # [m] the COM's height above the mean foot height in these hand-built poses
STAIRS_STEPS = 35  # [-] the walk's steps: after the 35th all four feet are down past the flight
STAIRS_END_X = 0.60  # [m] where the flight ends (make_terrain("stairs"): the last rise down)


class _Level:
    """Level ground (height 0 everywhere) that says it has the incline ``incline`` [rad]."""

    def __init__(self, incline: float) -> None:
        self.incline = incline

    def height_at(self, x: float, y: float) -> float:
        return 0.0


def _planner(terrain, com_height: float = COM_HEIGHT) -> FootholdPlanner:
    return FootholdPlanner(terrain, START, 0.08, foot_radius=0.001, com_height=com_height)


# ---------------------------------------------------------------------------- the rules
def test_the_incline_heights_go_both_ways_nearest_first():
    assert INCLINE_POSE_HEIGHTS[0] == 0.0
    offsets = [abs(dz) for dz in INCLINE_POSE_HEIGHTS]
    assert offsets == sorted(offsets)
    assert set(INCLINE_POSE_HEIGHTS) == {*POSE_HEIGHTS, *(-dz for dz in POSE_HEIGHTS)}
    assert INCLINE_POSE_HEIGHTS[1:3] == (-0.005, 0.005)  # down before up at each offset


def test_the_stairs_declare_their_incline_and_other_terrains_none():
    stairs = make_terrain("stairs")
    assert stairs.incline == STAIR_INCLINE == pytest.approx(math.atan2(0.04, 0.10))
    assert STAIR_RISE == 0.04 and STAIR_TREAD == 0.10 and STAIR_STEPS == 2
    for terrain in (make_terrain("flat"), make_terrain("rough", 3), make_terrain("rough", 1, 0.05)):
        assert terrain.incline == 0.0
        planner = _planner(terrain)
        assert planner.incline == 0.0 and planner.max_pitch == MAX_PITCH
    planner = _planner(stairs)
    assert planner.max_pitch == pytest.approx(INCLINE_PITCH_SHARE * STAIR_INCLINE)
    assert planner.max_pitch == pytest.approx(0.1903, abs=1e-4)
    with pytest.raises(ValueError, match="incline"):
        _planner(_Level(-0.1))


def test_body_pose_clips_the_pitch_to_the_given_limit():
    feet = np.c_[START, np.zeros(4)]
    feet[:2, 2] = 0.08  # front feet 8 cm up over 0.134 m: the slope is 0.54 rad
    assert body_pose(feet, COM_HEIGHT).pitch == MAX_PITCH
    assert body_pose(feet, COM_HEIGHT, 0.19).pitch == 0.19
    assert body_pose(feet, COM_HEIGHT, 1.0).pitch == pytest.approx(math.atan2(0.08, 0.134))
    with pytest.raises(ValueError, match="max_pitch"):
        body_pose(feet, COM_HEIGHT, -0.1)


def test_on_an_incline_the_body_crouches_past_the_floor_for_a_trailing_leg():
    # Level feet, the front-left one 6.7 cm behind its nominal point and the COM 1 cm ahead:
    # at the rule's height (the floor: level feet) the front-left leg is outside the workspace
    # rule. Without an incline the rule's pose is kept (the fallback); with one the body comes
    # down to the first offset of INCLINE_POSE_HEIGHTS that passes: -1 cm (-5 mm and +5 mm do
    # not pass).
    feet = np.c_[START, np.zeros(4)]
    feet[0, 0] = 0.0
    com_xy = np.array([0.01, 0.0])
    level = _planner(_Level(0.0))
    kept = level.pose_for(feet, com_xy)
    assert kept.com_z == COM_HEIGHT and kept.pitch == 0.0
    assert level._legs_clearance(feet, com_xy, kept)[1] > 0  # a leg outside the rule
    inclined = _planner(_Level(STAIR_INCLINE))
    pose = inclined.pose_for(feet, com_xy)
    assert pose.com_z == pytest.approx(COM_HEIGHT - 0.01, abs=1e-12)
    clearance, excess = inclined._legs_clearance(feet, com_xy, pose)
    assert excess == 0 and clearance >= LEG_CLEARANCE
    for dz in (-0.005, 0.005):
        trial = pose._replace(com_z=COM_HEIGHT + dz)
        assert inclined._legs_clearance(feet, com_xy, trial)[0] is None


def test_on_the_stairs_the_body_rises_for_a_hind_leg_still_on_the_landing():
    # The descent's step 30 (BL steps down off the landing): FL and FR on the ground past the
    # flight, BR on the 4 cm tread, BL's foothold there too, but during the shift BL still
    # stands on the 8 cm landing. At the rule's height the BL leg's cylinders come within
    # LEG_CLEARANCE of the landing and no lower pose helps; on the stairs the body rises above
    # the rule, where the leg clears it better.
    stairs = make_terrain("stairs")
    feet = np.array(
        [[0.637, 0.059, 0.0], [0.707, -0.074, 0.0], [0.583, 0.084, 0.04], [0.563, -0.064, 0.04]]
    )
    before = feet.copy()
    before[2] = [0.482, 0.074, 0.08]
    com_xy = np.array([0.621, 0.017])
    planner = _planner(stairs, 0.1305)
    rule = body_pose(feet, 0.1305, planner.max_pitch)
    at_rule, _ = planner._legs_clearance(before, com_xy, rule)
    assert at_rule < LEG_CLEARANCE
    pose = planner.pose_for(feet, com_xy, before)
    assert pose.com_z > rule.com_z + 0.004  # at least one 5 mm step higher
    raised, excess = planner._legs_clearance(before, com_xy, pose)
    assert excess == 0 and raised > at_rule + 0.002


# ---------------------------------------------------------------------------- the walk
@pytest.fixture(scope="module")
def stairs_walk():
    return walk("stairs", steps=STAIRS_STEPS, controller="hybrid")


def test_the_hybrid_crawl_walks_the_whole_flight(stairs_walk):
    result = stairs_walk
    assert result.success, result.cause
    assert not result.fell and result.measures.steps == STAIRS_STEPS
    trace = result.trace
    # it climbed: some sample has all four feet down on the 8 cm landing and treads
    heights = trace.contact_point[:, :, 2]
    assert np.any(np.all(heights > 2 * STAIR_RISE - 0.005, axis=1))
    # and it came down: at the end all four feet are on the ground past the flight
    last = trace.contact_point[-1]
    assert np.all(last[:, 0] > STAIRS_END_X), last
    assert np.all(np.abs(last[:, 2]) < 0.003), last
    assert np.all(trace.normal_force[-1] > 0.5)
    assert not np.any(trace.non_foot_contact)
    assert result.measures.distance_m > 0.65
