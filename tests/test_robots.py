"""``wbj.robots``: the Robot description read from a URDF by wbj's own reader.

LittleDog's Robot reproduces :mod:`wbj.model` to 1e-12; example-robot-data's quadrupeds map to
the slots by their hips; URDFs that do not fit are refused with a message naming the joint or
link; a URDF written here loads, with a named foot link and overrides.
"""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

from wbj import model, robots

DEFAULT = ("solo12", "a1")
SLOW = ("go1", "go2", "laikago", "b1", "anymal_b", "anymal_c", "hyq")
ALL = (*DEFAULT, *(pytest.param(n, marks=pytest.mark.slow) for n in SLOW))


def test_littledog_reproduces_wbj_model():
    robot = robots.load()  # "littledog"
    assert robot.name == "littledog"
    assert robot.legs == model.LEGS
    assert robot.joint_names == model.JOINT_NAMES
    assert abs(robot.mass - model.TOTAL_MASS) <= 1e-12
    np.testing.assert_allclose(robot.q_nominal, model.Q_NOMINAL, rtol=0, atol=1e-12)
    np.testing.assert_allclose(robot.lower, model.JOINT_LOWER, rtol=0, atol=1e-12)
    np.testing.assert_allclose(robot.upper, model.JOINT_UPPER, rtol=0, atol=1e-12)
    np.testing.assert_allclose(robot.effort, model.TORQUE_LIMIT, rtol=0, atol=1e-12)
    np.testing.assert_allclose(robot.velocity, model.VELOCITY_LIMIT, rtol=0, atol=1e-12)
    body = model.BODY_INERTIA
    assert abs(robot.body.mass - body.mass) <= 1e-12
    np.testing.assert_allclose(robot.body.com, body.com, rtol=0, atol=1e-12)
    np.testing.assert_allclose(robot.body_inertia, np.diag(body.inertia_diag), rtol=0, atol=1e-12)
    for leg, chain in zip(model.LEGS, robot.chains, strict=True):
        assert chain.slot == leg
        assert chain.axis_signs == (1, 1, 1)
        np.testing.assert_allclose(chain.axes, [[1, 0, 0], [0, 1, 0], [0, 1, 0]], atol=0)
        np.testing.assert_allclose(chain.hip, model.HIP_ROLL_ORIGIN_BODY[leg], atol=1e-12)
        expected = [model.HIP_PITCH_ORIGIN_HIP[leg], model.KNEE_ORIGIN_UPPER]
        expected.append(model.FOOT_POINT_LOWER[leg])
        np.testing.assert_allclose(chain.offsets, expected, rtol=0, atol=1e-12)
        links = [model.hip_inertia(leg), model.UPPER_LEG_INERTIA, model.LOWER_LEG_INERTIA]
        for got, want in zip(chain.links, links, strict=True):
            assert abs(got.mass - want.mass) <= 1e-12
            np.testing.assert_allclose(got.com, want.com, rtol=0, atol=1e-12)
            np.testing.assert_allclose(got.inertia, np.diag(want.inertia_diag), atol=1e-12)
    assert robot.placeholders == ()


@pytest.mark.parametrize("name", ALL)
def test_legs_map_to_slots_by_hip_signs(name):
    robot = robots.load(name)
    assert robot.legs == ("FL", "FR", "BL", "BR")
    assert len(robot.joint_names) == 12 and len(set(robot.joint_names)) == 12
    for chain in robot.chains:
        front, left = chain.slot[0] == "F", chain.slot[1] == "L"
        assert (chain.hip[0] > 0) == front and (chain.hip[1] > 0) == left
        assert chain.foot_link in robot.foot_links
        assert np.all(robot.lower <= robot.q_nominal) and np.all(robot.q_nominal <= robot.upper)
    assert robot.standing_height > 0.5 * robot.leg_length


@pytest.mark.parametrize(
    ("name", "joints", "feet"),
    [
        ("solo12", ("FL_HAA", "FL_HFE", "FL_KFE", "FR_HAA", "HL_HAA", "HR_KFE"), "FL_FOOT"),
        ("a1", ("FL_hip_joint", "FL_thigh_joint", "FL_calf_joint", "FR_hip_joint",
                "RL_hip_joint", "RR_calf_joint"), "FL_foot"),
    ],
)  # fmt: skip
def test_joint_name_order(name, joints, feet):
    """q_a order: slot by slot (FL FR BL BR), abduction, flexion, knee."""
    robot = robots.load(name)
    got = robot.joint_names
    assert (got[0], got[1], got[2], got[3], got[6], got[11]) == joints
    assert robot.foot_links[0] == feet


def test_solo12_numbers():
    """Offsets along y (knee +3.745 cm), SRDF posture, placeholder limits flagged."""
    robot = robots.load("solo12")
    fl = robot.chain("FL")
    np.testing.assert_allclose(fl.hip, [0.1946, 0.0875, 0.0], atol=1e-15)
    np.testing.assert_allclose(fl.offsets, [[0, 0.014, 0], [0, 0.03745, -0.16], [0, 0.008, -0.16]])
    np.testing.assert_allclose(robot.q_nominal[:3], [0.1, 0.8, -1.6])
    assert any("FL_HAA: effort 1000" in note for note in robot.placeholders)
    assert "solo.srdf" in robot.sources["q_nominal"]


def test_a1_one_sided_knee_limits_and_missing_inertial():
    robot = robots.load("a1")
    knee = robot.joint_names.index("FL_calf_joint")
    assert robot.lower[knee] == pytest.approx(-2.6965336943312392)
    assert robot.upper[knee] == pytest.approx(-0.9162978572970231)
    assert robot.placeholders == ()
    # the root link "base" has no <inertial>: zero mass (PyBullet would add 1 kg)
    from wbj.robots import urdf

    assert not urdf.read(robot.urdf_path).links["base"].has_inertial


@pytest.mark.slow
def test_hyq_left_hip_roll_about_minus_x_and_anymal_c_rotated_frames():
    hyq = robots.load("hyq")
    assert [c.axis_signs[0] for c in hyq.chains] == [-1, 1, -1, 1]
    anymal = robots.load("anymal_c")
    for c in anymal.chains:  # joint frames rotated in the file, axes along x and y in the body
        assert abs(abs(c.axes[0][0]) - 1) < 1e-9 and abs(abs(c.axes[1][1]) - 1) < 1e-9
    assert robots.load("laikago").sources["q_nominal"].startswith("standing rule")


def test_unknown_name():
    with pytest.raises(ValueError, match="unknown robot 'spot'"):
        robots.load("spot")


# --- URDFs written here --------------------------------------------------------------------
_INERTIAL = (
    '<inertial><origin xyz="0 0 -0.05"/><mass value="{m}"/>'
    '<inertia ixx="1e-3" ixy="0" ixz="0" iyy="2e-3" iyz="0" izz="3e-3"/></inertial>'
)


def _leg(slot: str, x: float, y: float, knee_axis: str = "0 1 0", dof: int = 3) -> str:
    side = 1 if y > 0 else -1
    parts = [
        f'<link name="{slot}_hip">{_INERTIAL.format(m=0.1)}</link>',
        f'<link name="{slot}_thigh">{_INERTIAL.format(m=0.2)}</link>',
        f'<joint name="{slot}_abd" type="revolute"><parent link="base"/>'
        f'<child link="{slot}_hip"/><origin xyz="{x} {y} 0"/><axis xyz="1 0 0"/>'
        '<limit lower="-1" upper="1" effort="5" velocity="10"/></joint>',
        f'<joint name="{slot}_flex" type="revolute"><parent link="{slot}_hip"/>'
        f'<child link="{slot}_thigh"/><origin xyz="0.01 {0.03 * side} 0"/><axis xyz="0 1 0"/>'
        '<limit lower="-2" upper="2" effort="5" velocity="10"/></joint>',
    ]
    last = f"{slot}_thigh"
    if dof == 3:
        parts += [
            f'<link name="{slot}_shank">{_INERTIAL.format(m=0.05)}</link>',
            f'<joint name="{slot}_knee" type="revolute"><parent link="{slot}_thigh"/>'
            f'<child link="{slot}_shank"/><origin xyz="0 0 -0.15"/><axis xyz="{knee_axis}"/>'
            '<limit lower="-2.5" upper="-0.2" effort="5" velocity="10"/></joint>',
        ]
        last = f"{slot}_shank"
    parts += [
        f'<link name="{slot}_toe"/>',
        f'<link name="{slot}_tip"/>',
        f'<joint name="{slot}_toe_fixed" type="fixed"><parent link="{last}"/>'
        f'<child link="{slot}_toe"/><origin xyz="0.01 0 -0.15"/></joint>',
        f'<joint name="{slot}_tip_fixed" type="fixed"><parent link="{slot}_toe"/>'
        f'<child link="{slot}_tip"/><origin xyz="0 0 -0.01"/></joint>',
    ]
    return "\n".join(parts)


LEG_SITES = {"FL": (0.2, 0.1), "FR": (0.2, -0.1), "BL": (-0.2, 0.1), "BR": (-0.2, -0.1)}


def _urdf(tmp_path, legs: dict[str, dict], name: str = "toy") -> str:
    body = f'<link name="base">{_INERTIAL.format(m=2.0)}</link>'
    text = "\n".join(
        [f'<robot name="{name}">', body, *(_leg(s, *LEG_SITES[s], **kw) for s, kw in legs.items())]
    )
    path = tmp_path / f"{name}.urdf"
    path.write_text(textwrap.dedent(text) + "\n</robot>\n")
    return str(path)


def test_a_urdf_written_here_loads(tmp_path):
    path = _urdf(tmp_path, {s: {} for s in LEG_SITES})
    robot = robots.load(path)
    assert robot.name == "toy"
    assert robot.mass == pytest.approx(2.0 + 4 * 0.35, abs=1e-12)
    assert robot.foot_links == ("FL_tip", "FR_tip", "BL_tip", "BR_tip")  # the leaf below the knee
    np.testing.assert_allclose(robot.chain("FR").offsets[2], [0.01, 0.0, -0.16], atol=1e-15)
    assert robot.sources["q_nominal"].startswith("standing rule")
    feet = robot.kinematics.feet_body(robot.q_nominal)
    np.testing.assert_allclose(feet[:, 0], [0.21, 0.21, -0.19, -0.19], atol=2e-3)


def test_a_user_named_foot_link(tmp_path):
    path = _urdf(tmp_path, {s: {} for s in LEG_SITES})
    robot = robots.load(path, foot_links=["BR_toe", "FL_toe", "FR_toe", "BL_toe"], name="toe-dog")
    assert robot.name == "toe-dog" and robot.identifier == "toe_dog"
    assert robot.foot_links == ("FL_toe", "FR_toe", "BL_toe", "BR_toe")
    np.testing.assert_allclose(robot.chain("FL").offsets[2], [0.01, 0.0, -0.15], atol=1e-15)
    feet = robot.kinematics.feet_body(np.zeros(12))  # a name that is no C identifier compiles
    np.testing.assert_allclose(feet[0], [0.22, 0.13, -0.3], atol=1e-15)
    with pytest.raises(ValueError, match="foot link 'FL_hip' is not welded below a knee"):
        robots.load(path, foot_links=["FL_hip", "FR_toe", "BL_toe", "BR_toe"])


def test_overrides_replace_numbers_with_their_source(tmp_path):
    path = _urdf(tmp_path, {s: {} for s in LEG_SITES})
    robot = robots.load(
        path,
        overrides={
            "effort": (2.7, "a data sheet"),
            "lower": ({"FL_knee": -2.0}, "a measurement"),
        },
    )
    np.testing.assert_array_equal(robot.effort, np.full(12, 2.7))
    assert robot.lower[2] == -2.0 and robot.lower[5] == -2.5
    assert robot.chain("FL").lower[2] == -2.0 and robot.chain("FL").effort[0] == 2.7
    assert robot.sources["effort"] == "a data sheet"
    with pytest.raises(ValueError, match="needs a source"):
        robots.load(path, overrides={"effort": (2.7, "")})
    with pytest.raises(ValueError, match="cannot override 'mass'"):
        robots.load(path, overrides={"mass": (3.0, "scale")})
    with pytest.raises(ValueError, match="unknown joint 'FL_elbow'"):
        robots.load(path, overrides={"upper": ({"FL_elbow": 1.0}, "x")})


def test_refuses_a_two_dof_leg(tmp_path):
    legs = {s: {} for s in LEG_SITES} | {"BL": {"dof": 2}}
    with pytest.raises(ValueError, match=r"joint 'BL_abd' has 2 movable joints.*expected 3"):
        robots.load(_urdf(tmp_path, legs))


def test_refuses_three_legs(tmp_path):
    legs = {s: {} for s in ("FL", "FR", "BL")}
    with pytest.raises(ValueError, match=r"root link 'base' carries 3 movable joints.*4 legs"):
        robots.load(_urdf(tmp_path, legs))


def test_refuses_a_knee_axis_along_x(tmp_path):
    legs = {s: {} for s in LEG_SITES} | {"FR": {"knee_axis": "1 0 0"}}
    with pytest.raises(ValueError, match=r"joint 'FR_knee' \(knee\) .* not parallel to the hip"):
        robots.load(_urdf(tmp_path, legs))


def test_refuses_example_robot_datas_two_dof_solo(tmp_path):
    from wbj.robots import catalog

    solo = catalog.example_robot_data_dir() / "solo_description/robots/solo.urdf"
    with pytest.raises(ValueError, match="has 2 movable joints"):
        robots.load(solo)


def test_littledog_collisions_are_wbj_models_shapes():
    robot = robots.load()
    body = [c for c in robot.collisions if c.owner == "body"]
    assert len(body) == 1 and body[0].kind == "box"
    np.testing.assert_allclose(body[0].size, model.BODY_BOX, atol=1e-12)
    for leg in model.LEGS:
        spheres = [c for c in robot.collisions if c.owner == f"{leg}:2" and c.kind == "sphere"]
        assert len(spheres) == 1
        np.testing.assert_allclose(spheres[0].center, model.FOOT_POINT_LOWER[leg], atol=1e-12)
        cylinders = [
            c for c in robot.collisions if c.owner.startswith(leg) and c.kind == "cylinder"
        ]
        assert len(cylinders) == 2
    assert all(c.source == "URDF" for c in robot.collisions) and robot.skipped_meshes == 0


def test_mesh_only_links_get_the_stated_rule():
    """solo12's collisions are all meshes: a body box and thigh/shank cylinders by rule."""
    robot = robots.load("solo12")
    assert robot.skipped_meshes > 0
    assert {c.owner for c in robot.collisions} == {"body"} | {
        f"{leg}:{k}" for leg in model.LEGS for k in (1, 2)
    }
    for c in robot.collisions:
        assert c.source.startswith("rule:")
        np.testing.assert_allclose(c.rotation.T @ c.rotation, np.eye(3), atol=1e-12)
    thigh = next(c for c in robot.collisions if c.owner == "FL:1")
    np.testing.assert_allclose(thigh.size[1], np.linalg.norm(robot.chain("FL").offsets[1]))


def test_reachable_as_wbj_robots_after_import_wbj():
    import wbj

    assert wbj.robots.load is robots.load


def test_an_srdf_gives_the_standing_posture(tmp_path):
    path = _urdf(tmp_path, {s: {} for s in LEG_SITES})
    joints = "".join(
        f'<joint name="{s}_{j}" value="{v}"/>'
        for s in LEG_SITES
        for j, v in (("abd", 0.1), ("flex", 0.5), ("knee", -1.0))
    )
    srdf = tmp_path / "toy.srdf"
    srdf.write_text(
        f'<robot name="toy"><group_state name="standing" group="all">{joints}</group_state></robot>'
    )
    robot = robots.load(path, srdf=srdf)
    np.testing.assert_array_equal(robot.q_nominal, np.tile([0.1, 0.5, -1.0], 4))
    assert robot.sources["q_nominal"].startswith(f"SRDF {srdf}")
    srdf.write_text(f'<robot name="toy"><group_state name="sitting">{joints}</group_state></robot>')
    with pytest.raises(ValueError, match="no <group_state name='standing'>"):
        robots.load(path, srdf=srdf)


def test_a_missing_example_robot_data_is_a_clear_error(monkeypatch, tmp_path):
    monkeypatch.setenv("EXAMPLE_ROBOT_DATA_MODEL_DIR", str(tmp_path))
    with pytest.raises(ValueError, match=r"a1: no a1_description/urdf/a1\.urdf under"):
        robots.load("a1")
