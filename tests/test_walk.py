"""The crawl (wbj.locomotion): touchdown, footholds, the COM before each swing, the command's last
line, a short flat walk, determinism. Short walks only (a few seconds of robot time each)."""

from __future__ import annotations

import re

import numpy as np
import pytest

from wbj.locomotion import DEFAULT_GAIT, BlockTerrain, FlatTerrain, make_terrain, walk
from wbj.locomotion.footholds import EDGE_MARGIN, FootholdPlanner
from wbj.locomotion.gait import (
    TouchdownDetector,
    com_target,
    inset_triangle,
    triangle_margin,
)
from wbj.metrics.support import stability_margin, support_polygon
from wbj.model import LEGS

_LAST_LINE = re.compile(
    r"^steps=\d+ distance_m=-?\d+\.\d{4} fell=(true|false) min_margin_m=-?\d+\.\d{4} "
    r"speed_m_s=-?\d+\.\d{4}$"
)


@pytest.fixture(scope="module")
def flat_walk():
    return walk("flat", steps=4, controller="hybrid")


@pytest.fixture(scope="module")
def rough_walk():
    return walk("rough", seed=3, steps=2, controller="hybrid")


# ---------------------------------------------------------------------------- touchdown
def test_touchdown_needs_the_force_for_consecutive_periods():
    det = TouchdownDetector(force=1.5, samples=3)
    forces = [0.0, 2.0, 2.0, 0.5, 2.0, 2.0, 2.0, 2.0]
    fired = [det.update(0.001 * k, f) for k, f in enumerate(forces)]
    assert fired == [False, False, False, False, False, False, True, True]
    assert det.first_time == pytest.approx(0.004)  # the first period of the run that held


def test_touchdown_is_detected_in_the_simulation_from_the_contact_force(flat_walk):
    trace = flat_walk.trace
    for plan, outcome in zip(flat_walk.plans, flat_walk.outcomes, strict=True):
        assert outcome.completed and outcome.touchdown_time is not None
        i = LEGS.index(plan.leg)
        k = int(np.searchsorted(trace.t, outcome.touchdown_time - 1e-9))
        assert trace.normal_force[k, i] > DEFAULT_GAIT.touchdown_force
        swing = np.flatnonzero((trace.step == plan.index) & ~trace.stance[:, i])
        assert trace.normal_force[swing[len(swing) // 2], i] == 0.0  # in the air mid-swing
        assert outcome.touchdown_error < 0.01  # [m] lands within 1 cm of the foothold


# ---------------------------------------------------------------------------- footholds
def test_footholds_lie_on_block_tops_clear_of_the_edges():
    terrain = BlockTerrain(seed=7)
    start = np.array([[0.067, 0.074], [0.067, -0.074], [-0.067, 0.074], [-0.067, -0.074]])
    planner = FootholdPlanner(terrain, start, stride=0.08, foot_radius=0.001)
    on_blocks = 0
    for leg in LEGS:
        for k in range(1, 7):
            f = planner.foothold(leg, k)
            block = terrain.block_at(*f.ground[:2])
            if block is None:  # the flat pad: the plane, clear of the first block's side
                assert f.ground[2] == 0.0
                assert f.ground[0] <= terrain.x_start - EDGE_MARGIN + 1e-12
                continue
            on_blocks += 1
            assert f.ground[2] == block.top
            assert f.foot_centre[2] == pytest.approx(block.top + 0.001)
            inside = min(f.ground[0] - block.x_min, block.x_max - f.ground[0],
                         f.ground[1] - block.y_min, block.y_max - f.ground[1])  # fmt: skip
            assert inside >= EDGE_MARGIN - 1e-12
    assert on_blocks >= 16


def test_the_swing_foot_lands_on_the_block_top(rough_walk):
    fr = rough_walk.plans[1]  # the second step, FR, is the first onto the blocks
    assert fr.leg == "FR" and fr.foothold.ground[2] > 0.0
    i = LEGS.index("FR")
    landed = rough_walk.trace.contact_point[-1, i]
    assert landed[2] == pytest.approx(fr.foothold.ground[2], abs=2e-3)


def test_terrain_is_seeded_and_steps_reach_two_centimetres():
    a, b = BlockTerrain(seed=1), BlockTerrain(seed=1)
    assert np.array_equal(a.heights, b.heights)
    assert not np.array_equal(a.heights, BlockTerrain(seed=2).heights)
    step = np.abs(np.diff(a.heights, axis=0)).max()
    assert step >= 0.02
    assert FlatTerrain().height_at(0.3, 0.1) == 0.0
    with pytest.raises(ValueError, match="terrain"):
        make_terrain("bumpy")


# ---------------------------------------------------------------------------- COM placement
def test_com_target_has_the_stated_margin():
    tri = np.array([[0.067, 0.074], [0.067, -0.074], [-0.067, 0.074]])
    feet = np.r_[tri, [[-0.067, -0.074]]]
    goal = com_target(tri, feet, 0.025)
    assert stability_margin(goal, support_polygon(tri)) == pytest.approx(0.025, abs=1e-12)
    inner = inset_triangle(tri, 0.025)
    assert min(triangle_margin(v, tri) for v in inner) == pytest.approx(0.025, abs=1e-12)
    with pytest.raises(ValueError, match="margin"):
        inset_triangle(tri, 0.2)


@pytest.mark.parametrize("which", ["flat_walk", "rough_walk"])
def test_com_is_inside_the_support_triangle_before_each_swing(which, request):
    result = request.getfixturevalue(which)
    for outcome in result.outcomes:
        assert outcome.margin_at_lift > DEFAULT_GAIT.margin - 0.005  # [m]


# ---------------------------------------------------------------------------- the walk
def test_a_short_flat_walk_advances_without_falling(flat_walk):
    m = flat_walk.measures
    assert flat_walk.success and not flat_walk.fell
    assert m.steps == 4
    assert m.distance_m > 0.04  # [m] one gait cycle of an 8 cm stride moves the COM ~5 cm
    assert m.min_margin_m > 0.01
    assert m.max_stance_slip_m < 0.01


def test_a_repeated_walk_is_identical():
    a = walk("rough", seed=5, steps=1, controller="partial-ik")
    b = walk("rough", seed=5, steps=1, controller="partial-ik")
    assert np.array_equal(a.trace.com, b.trace.com)
    assert np.array_equal(a.trace.contact_point, b.trace.contact_point)
    assert a.last_line() == b.last_line()


def test_the_command_ends_with_the_stated_line(capsys):
    from wbj.experiments.walk import main

    assert main(["--terrain", "flat", "--steps", "1"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert _LAST_LINE.match(lines[-1]), lines[-1]
    assert lines[-1].startswith("steps=1 ") and "fell=false" in lines[-1]


@pytest.mark.parametrize("option", ["plain", "feedforward"])
def test_the_crawl_walks_on_the_second_engine_too(option, flat_walk):
    """The same crawl on MuJoCo (the feedforward option plans in a MuJoCo world too): it walks,
    and its COM goes as far as on PyBullet to within 5 mm over two steps."""
    on_mujoco = walk("flat", steps=2, controller="hybrid", option=option, engine="mujoco")
    assert on_mujoco.success and not on_mujoco.fell
    assert on_mujoco.measures.steps == 2 and on_mujoco.measures.min_margin_m > 0.01
    on_bullet = walk("flat", steps=2, controller="hybrid", option=option)
    assert abs(on_mujoco.measures.distance_m - on_bullet.measures.distance_m) < 0.005


def test_bad_walk_requests_raise_value_error():
    with pytest.raises(ValueError, match="controller"):
        walk("flat", steps=1, controller="nope")
    with pytest.raises(ValueError, match="option"):
        walk("flat", steps=1, option="nope")
    with pytest.raises(ValueError, match="steps"):
        walk("flat", steps=0)
    with pytest.raises(ValueError, match="unknown engine"):
        walk("flat", steps=1, engine="ode")


def test_the_walk_gif_is_real_time_at_20_fps_and_480_by_360(tmp_path):
    from PIL import Image

    from wbj.figures.gif import WalkGifRecorder

    recorder = WalkGifRecorder()
    result = walk("flat", steps=1, controller="hybrid", on_sample=recorder)
    path = recorder.write(tmp_path / "walk.gif", result)
    with Image.open(path) as gif:
        assert gif.size == (480, 360)
        assert gif.info["duration"] == 50  # [ms] per frame: 20 frames per second of robot time
        n = gif.n_frames
    assert n == pytest.approx(result.trace.t[-1] * 20 + 1, abs=1)
