"""The crawl on other robots (issue 28): every crawl number from the robot by the scales' rule
(the stairs and the speed table too), the robot's leg IK, a 4-step crawl per robot on both
engines, a short walk on a robot's stairs and at a robot's speed, a robot from a URDF path the
test writes, and LittleDog's walk unchanged bit for bit without ``robot=``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from test_robot_sim import _user_urdf  # the self-written URDF of the robots' tests

from wbj import robots
from wbj.kinematics import feet_body
from wbj.locomotion import footholds, step, terrain
from wbj.locomotion.gait import DEFAULT_GAIT
from wbj.locomotion.leg import LITTLEDOG_LEGS, leg_ik
from wbj.locomotion.robot_leg import RobotLegs
from wbj.locomotion.scale import (
    GAIT_DIMENSIONS,
    LITTLEDOG_CRAWL,
    ROBOT_BLOCK_SHARE,
    crawl_scale,
)
from wbj.locomotion.walk import AFTER_FALL, SETTLE_TIME, walk
from wbj.model import LEGS, Q_NOMINAL
from wbj.robots.scales import ratios, scales

ROBOTS = ("solo12", "a1")
ENGINES = ("pybullet", "mujoco")
RESULTS = Path(__file__).resolve().parents[1] / "results"


@pytest.fixture(scope="module", params=ROBOTS)
def robot(request):
    return robots.load_cached(request.param)


# --------------------------------------------------------------------------- the rule
def test_littledog_crawl_is_the_module_constants():
    """Without a robot every number is LittleDog's constant itself (no arithmetic)."""
    c = crawl_scale(None)
    assert c is LITTLEDOG_CRAWL
    assert c.gait is DEFAULT_GAIT and c.legs is LITTLEDOG_LEGS
    assert c.footholds == footholds.FootholdLengths() and c.step == step.StepLengths()
    assert c.footholds.leg_clearance == footholds.LEG_CLEARANCE
    assert c.step.swing_leg_clearance == step.SWING_LEG_CLEARANCE
    assert (c.settle_time, c.after_fall, c.time_slack) == (0.5, 0.2, 2.0)
    assert SETTLE_TIME == 0.5 and AFTER_FALL == 0.2
    assert c.terrain("rough", 3) == terrain.make_terrain("rough", 3)
    assert c.terrain("stairs") == terrain.make_terrain("stairs")


def test_a_robots_crawl_numbers_follow_the_rule(robot):
    """Lengths x l, durations x t, forces x m; blocks up to 25 % of the leg, starting as far
    ahead of the robot's front feet as LittleDog's do of its own."""
    c, r = crawl_scale(robot), ratios(robot)
    assert set(GAIT_DIMENSIONS) == {f for f in DEFAULT_GAIT.__dataclass_fields__}
    g = c.gait
    assert g.stride == pytest.approx(0.08 * r.length)
    assert g.margin == pytest.approx(0.025 * r.length)
    assert g.shift_time == pytest.approx(0.6 * r.time)
    assert g.search_speed == pytest.approx(0.05 * r.length / r.time)
    assert g.touchdown_force == pytest.approx(1.5 * r.mass)
    assert g.load_share == DEFAULT_GAIT.load_share
    assert c.footholds.foot_gap == pytest.approx(footholds.FOOT_GAP * r.length)
    assert c.step.load_held == round(20 * r.time)
    assert c.max_block_height == pytest.approx(ROBOT_BLOCK_SHARE * robot.leg_length, abs=5e-4)
    front = float(robot.kinematics.feet_body(robot.q_nominal)[:2, 0].max())
    gap = terrain.ROUGH_START_X - float(feet_body(Q_NOMINAL)[:2, 0].max())  # LittleDog: 3.3 cm
    assert c.rough_start_x - front == pytest.approx(gap * r.length, abs=1e-4)
    q = robot.q_nominal
    centre = robot.kinematics.feet_body(q)[:, :2].mean(axis=0)
    assert np.allclose(c.com_offset, robot.kinematics.com_body(q)[:2] - centre, atol=1e-12)
    if robot.name == "a1":  # its COM stands 3.4 cm behind the centre of its feet
        assert c.com_offset[0] == pytest.approx(-0.034, abs=0.001)
    rough = c.terrain("rough", 5)
    assert rough.block_size == pytest.approx(0.05 * r.length)
    assert rough.heights.max() <= c.max_block_height
    assert rough == c.terrain("rough", 5)  # seeded


def test_a_robots_stairs_follow_the_rule(robot):
    """Rise, tread and landing x l (the incline stays), the first rise as far ahead of the
    robot's front feet as LittleDog's is of its own x l; the flight up and down as LittleDog's,
    two rises up to the landing."""
    c, ll = crawl_scale(robot), ratios(robot).length
    stairs, ld = c.terrain("stairs"), terrain.make_terrain("stairs")
    assert stairs.name == "stairs" and isinstance(stairs, terrain.StairTerrain)
    assert stairs.rise == pytest.approx(terrain.STAIR_RISE * ll, rel=1e-12)
    assert stairs.tread == pytest.approx(terrain.STAIR_TREAD * ll, rel=1e-12)
    assert stairs.landing == pytest.approx(terrain.STAIR_LANDING * ll, rel=1e-12)
    assert stairs.incline == pytest.approx(terrain.STAIR_INCLINE, rel=1e-12)
    front = float(robot.kinematics.feet_body(robot.q_nominal)[:2, 0].max())
    gap = terrain.STAIR_START_X - float(feet_body(Q_NOMINAL)[:2, 0].max())  # LittleDog: 8.3 cm
    assert stairs.x_start - front == pytest.approx(gap * ll, rel=1e-9)
    assert stairs.shape == ld.shape  # the same flight, column for column
    assert np.allclose(stairs.heights, ld.heights * ll, rtol=1e-12, atol=0)
    with pytest.raises(ValueError, match="max_height applies to the rough terrain"):
        c.terrain("stairs", max_height=0.05)


def test_a_robots_speed_table_follows_the_rule(robot):
    """Strides x l, speeds x l/t, the typical load transfer x t: at ``V`` the robot's stride
    is l times LittleDog's at ``V / (l/t)``, across the table (held, rising, held); a speed
    past the robot's own top speed is refused, naming it."""
    from wbj.locomotion.gait import DEFAULT_SPEEDS, LOAD_TYPICAL, MAX_SPEED, stride_for_speed

    c, r = crawl_scale(robot), ratios(robot)
    v = r.length / r.time  # [-] the speeds' ratio
    assert c.speeds.max_speed == pytest.approx(MAX_SPEED * v, rel=1e-12)
    assert c.speeds.load_typical == pytest.approx(LOAD_TYPICAL * r.time, rel=1e-12)
    for ld_speed in (0.01, 0.02, 0.025, 0.03, 0.04, 0.08, MAX_SPEED):
        want = r.length * stride_for_speed(ld_speed)
        assert stride_for_speed(ld_speed * v, c.speeds) == pytest.approx(want, rel=1e-12)
    assert crawl_scale(None).speeds is DEFAULT_SPEEDS
    with pytest.raises(ValueError, match=f"speed must be in \\(0, {MAX_SPEED * v:.4g}\\]"):
        stride_for_speed(1.01 * MAX_SPEED * v, c.speeds)


def test_robot_legs_ik_inverts_the_robots_kinematics(robot):
    """The closed form puts each foot where the robot's own kinematics says, on the nominal
    knee branch; on LittleDog's description it is LittleDog's closed form."""
    legs = crawl_scale(robot).legs
    rng = np.random.default_rng(7)
    for _ in range(20):
        q = robot.q_nominal + rng.uniform(-0.3, 0.3, 12)
        feet = robot.kinematics.feet_body(q)
        for i, leg in enumerate(LEGS):
            pose = legs.ik(leg, feet[i])
            assert np.allclose(pose.q, q[3 * i : 3 * i + 3], atol=1e-9)
    assert legs.ik("FL", np.array([0.0, 0.0, -3.0])) is None  # beyond the leg's length
    ld = robots.load_cached("littledog")
    s = scales(ld)
    mine = RobotLegs(ld, s.joint_lower, s.joint_upper)
    feet = ld.kinematics.feet_body(ld.q_nominal)
    for i, leg in enumerate(LEGS):
        p = feet[i] + np.array([0.01, -0.005, 0.02])
        assert np.allclose(mine.ik(leg, p).q, leg_ik(leg, p).q, atol=1e-12)


# --------------------------------------------------------------------------- the crawl runs
@pytest.mark.parametrize("engine", ENGINES)
def test_a_four_step_crawl_per_robot(robot, engine):
    """4 steps on flat ground with the hybrid: no fall, and the COM advances a sensible share
    of the 4 steps' length, one stride (a quarter stride each): more than one step's. From a
    stand the COM plans 0.65 (solo12) and 0.71 (A1) of a stride; A1's footholds are moved
    back by up to half a stride, because with its foot a full stride ahead its calf passes
    within the whole-leg rule's clearance of the ground (``FootholdPlanner``'s fallback)."""
    r = walk("flat", 0, 4, "hybrid", robot=robot, engine=engine)
    stride = crawl_scale(robot).gait.stride
    assert r.success and not r.fell, r.cause
    assert r.robot == robot.name and r.mass == pytest.approx(robot.mass)
    assert 0.25 * stride < r.measures.distance_m < 1.5 * stride
    assert r.measures.min_margin_m > 0.2 * crawl_scale(robot).gait.margin


def test_a_crawl_of_a_robot_from_a_urdf_path(tmp_path):
    """A URDF the test writes (A1's, renamed, toes at the feet), loaded from its path with
    A1's standing posture (its SRDF): it crawls. (Without an SRDF the standing rule's posture,
    knees at 0.8 of the reach, leaves the legs too straight for the scaled stride: the second
    swing foot found no ground within the search depth, measured.)"""
    from wbj.robots.catalog import files

    mine = robots.load(_user_urdf(tmp_path, extra_leaf=False), srdf=files("a1")[1])
    r = walk("flat", 0, 2, "hybrid", robot=mine)
    assert r.robot == "mybot" and r.success and not r.fell, r.cause
    assert r.measures.distance_m > 0


def test_a_robot_walks_its_own_stairs():
    """Two steps of solo12's crawl on its scaled flight of stairs (the front feet still on the
    start pad): the world and the planner are that terrain's, both steps done, no fall."""
    solo = robots.load_cached("solo12")
    r = walk("stairs", 0, 2, "hybrid", robot=solo)
    assert r.terrain_map == crawl_scale(solo).terrain("stairs")
    assert r.terrain_map.rise == pytest.approx(terrain.STAIR_RISE * ratios(solo).length)
    assert r.measures.steps == 2 and not r.fell, r.cause


def test_a_robots_speed_walks_its_scaled_stride_table():
    """``speed=V`` for solo12 walks l times the stride LittleDog's table gives at ``V / (l/t)``
    (between the table's two strides), its scaled gait's durations timed by one factor and its
    touchdown rule kept; one step."""
    from wbj.locomotion.gait import SCALED_DURATIONS, stride_for_speed

    solo = robots.load_cached("solo12")
    c, r = crawl_scale(solo), ratios(solo)
    speed = 0.03 * r.length / r.time  # [m/s] LittleDog's 3 cm/s, scaled
    result = walk("flat", 0, 1, "hybrid", robot=solo, speed=speed)
    g = result.gait
    assert g.stride == pytest.approx(r.length * stride_for_speed(0.03), rel=1e-12)
    k = [getattr(g, n) / getattr(c.gait, n) for n in SCALED_DURATIONS]
    assert np.allclose(k, k[0], rtol=1e-12) and k[0] != 1.0
    assert (g.touchdown_force, g.margin) == (c.gait.touchdown_force, c.gait.margin)
    assert result.robot == "solo12"


def test_a_robot_refuses_what_it_cannot_walk():
    with pytest.raises(ValueError, match="speed must be in"):
        walk("flat", 0, 2, robot="solo12", speed=0.5)
    with pytest.raises(ValueError, match="unknown robot"):
        walk("flat", 0, 2, robot="no-such-robot")


# --------------------------------------------------------------------------- LittleDog's
MAIN_TRACES = {  # sha256 of the traces main's code (f14cf5f, before robot=) gives, measured
    ("flat", 0, 3, "hybrid", "plain"):
        "cb992bc77c0fb637993b81df03be3dda6ed89ddece834e29ea5396670521241b",
    ("rough", 3, 4, "task-priority", "plain"):
        "abf2d03eaae052bd55c037613f02ba5880197e4003a7d5b7bd0ec6a095653bbe",
    ("rough", 3, 2, "hybrid", "potential"):
        "4b57120238a75611ef835b9171d3646162228c597d68412e162cfbc6c371a891",
}  # fmt: skip


@pytest.mark.parametrize("args", list(MAIN_TRACES))
def test_littledog_walks_are_the_code_befores_bit_for_bit(args):
    """Without ``robot=`` a walk's trace (time, COM, body, contacts, forces, joints) is the one
    the code before ``robot=`` gave, to the last bit."""
    import hashlib

    r = walk(*args)
    h = hashlib.sha256()
    for a in (r.trace.t, r.trace.com, r.trace.x_b, r.trace.contact_point, r.trace.normal_force,
              r.trace.q_a):  # fmt: skip
        h.update(np.ascontiguousarray(a).tobytes())
    assert h.hexdigest() == MAIN_TRACES[args]


def test_littledog_walk_row_is_the_code_befores():
    """Rough seed 0, partial IK, plain, 12 steps: every column as main's code gives it
    (f14cf5f). The committed ``results/walk.csv`` row predates a later change on main: its
    distance is 0.2026559 m against the code's 0.2026732 m (the table is not regenerated
    here; only the code's output is pinned)."""
    from wbj.experiments.study.walk_kind import walk_row

    row = walk_row(walk("rough", 0, 12, "partial-ik", "plain"))
    want = {"steps_completed": 12, "success": True, "fell": False,
            "distance_m": 0.20267320198839117, "duration_s": 17.409999999998295,
            "speed_m_s": 0.0116411948298915, "max_stance_slip_m": 0.0005741693181581914,
            "min_margin_m": 0.021998278853637247,
            "max_touchdown_error_m": 0.0001990560628803568}  # fmt: skip
    for name, value in want.items():
        assert row[name] == value, name
    table = pd.read_csv(RESULTS / "walk.csv")
    rows = table[(table.terrain == "rough") & (table.seed == 0)
                 & (table.controller == "partial-ik") & (table.option == "plain")]  # fmt: skip
    assert abs(rows.iloc[0].distance_m - row["distance_m"]) < 1e-4  # the committed row, near


def test_the_walk_command_refuses_a_bad_robot_request_in_one_line(capsys):
    from wbj import cli

    assert cli.main(["walk", "--robot", "no-such-robot"], prog="wbj") == 2
    assert "wbj walk: --robot: unknown robot" in capsys.readouterr().err
    assert cli.main(["walk", "--batch", "--engine", "mujoco"], prog="wbj") == 2
    assert "--engine applies to --batch only with --robot" in capsys.readouterr().err
    assert cli.main(["walk", "--robot", "a1", "--speed", "0.5"], prog="wbj") == 2
    assert "--speed: speed must be in (0, 0.3006] m/s" in capsys.readouterr().err  # a1's top
    for mode in ("--blocks", "--speed-study"):
        assert cli.main(["walk", mode, "--robot", "a1"], prog="wbj") == 2
        assert f"--robot does not apply to {mode} (LittleDog's study" in capsys.readouterr().err
