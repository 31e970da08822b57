"""The legs' collision shapes (wbj.model.LEG_CYLINDERS) as generated and as PyBullet uses them:
shin contacts are non-foot contacts, the body and an upper leg collide only where the geometry
says, and the links of one leg never collide with each other."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pybullet as pb
import pytest

from derivations.urdf import urdf_text
from wbj import model
from wbj.sim import TerrainBox, World


@pytest.mark.parametrize("foot", sorted(model.FOOT_RADII))
def test_every_leg_cylinder_is_in_the_urdf(foot: str) -> None:
    root = ET.fromstring(urdf_text(foot))
    links = {link.get("name"): link for link in root.iter("link")}
    for leg, shapes in model.LEG_CYLINDERS.items():
        for shape in shapes:
            link = links[f"{leg}_{shape.link}"]
            cylinders = [c.find("geometry/cylinder") for c in link.findall("collision")]
            cylinders = [c for c in cylinders if c is not None]
            assert len(cylinders) == 1, (leg, shape.link)
            length = math.dist(shape.start, shape.end)
            assert float(cylinders[0].get("length")) == pytest.approx(length, abs=1e-6)
            assert float(cylinders[0].get("radius")) == pytest.approx(shape.radius, abs=1e-9)


def test_shin_ends_short_of_the_foot_and_the_foot_stays_lowest() -> None:
    for leg in model.LEGS:
        shin = next(c for c in model.LEG_CYLINDERS[leg] if c.link == "lower_leg")
        foot = np.array(model.FOOT_POINT_LOWER[leg])
        assert np.linalg.norm(foot - np.array(shin.end)) == pytest.approx(model.SHIN_FOOT_GAP)
        # shin tilted 60 deg from vertical: the cylinder's lowest rim above the foot's bottom
        rim = model.SHIN_FOOT_GAP * math.cos(math.radians(60)) - shin.radius * math.sin(
            math.radians(60)
        )
        assert rim > 0
        # a foot contact and the nearest shin point are told apart by the tolerance
        assert model.FOOT_RADIUS + model.FOOT_CONTACT_TOLERANCE < model.SHIN_FOOT_GAP - shin.radius


def test_standing_has_foot_contacts_only() -> None:
    with World() as world:
        world.reset()
        state = world.settle(0.3)
        assert not state.non_foot_contact
        assert state.in_contact.all()
        assert state.contact_force[:, 2].sum() == pytest.approx(
            model.TOTAL_MASS * world.config.gravity, rel=0.02
        )


class _Wall:
    """One tall box whose face touches the FL shin of the robot standing at the origin."""

    def __init__(self, x_face: float) -> None:
        self.x_face = x_face

    def boxes(self) -> tuple[TerrainBox, ...]:
        half = (0.01, 0.02, 0.03)
        centre = (self.x_face + half[0], 0.074, half[2])
        return (TerrainBox(centre, half, (0.5, 0.5, 0.5, 1.0)),)

    def height_at(self, x: float, y: float) -> float:
        return 0.0


def _shin_front_x(world: World, leg: str) -> float:
    """[m] the front-most world x of ``leg``'s shin cylinder axis, standing."""
    i = model.LEGS.index(leg)
    link = world._foot_link[i]
    pos, quat = pb.getLinkState(world.robot, link, physicsClientId=world.client)[4:6]
    rot = np.array(pb.getMatrixFromQuaternion(quat)).reshape(3, 3)
    shin = next(c for c in model.LEG_CYLINDERS[leg] if c.link == "lower_leg")
    ends = [np.array(pos) + rot @ np.array(p) for p in (shin.start, shin.end)]
    return max(e[0] for e in ends)


def test_a_shin_against_a_block_is_a_non_foot_contact() -> None:
    with World() as probe:
        probe.reset()
        front = _shin_front_x(probe, "FL")
    # the box face 2 mm inside the shin's surface: a contact on the lower-leg link, not the foot
    with World(terrain=_Wall(front + model.LEG_RADIUS - 0.002)) as world:
        state = world.reset()
        world.step(model.Q_NOMINAL, np.zeros(12))
        state = world.state()
        assert state.non_foot_contact
    # the box 5 mm clear of the shin: nothing
    with World(terrain=_Wall(front + model.LEG_RADIUS + 0.005)) as world:
        world.reset()
        world.step(model.Q_NOMINAL, np.zeros(12))
        assert not world.state().non_foot_contact


def _held(world: World, q: np.ndarray, periods: int = 200):
    for _ in range(periods):
        world.step(q, np.zeros(12))
    return world.state()


def test_upper_leg_meets_the_body_only_at_a_large_inward_hip_roll() -> None:
    with World() as world:
        world.fix_base(0.4)  # legs in the air: any contact is the robot on itself
        q = np.array(model.Q_NOMINAL)
        assert not _held(world, q).non_foot_contact  # links of one leg overlap at the knee
        q[0] = -0.3  # FL hip roll 0.4 rad inward of the nominal posture: still clear
        assert not _held(world, q).non_foot_contact
        q[0] = -0.6  # the joint limit: the upper leg reaches under the body box's side
        q[1] = 0.0
        state = _held(world, q)
        assert state.non_foot_contact
        assert state.q_a[0] > -0.58  # stopped by the body before the limit


def test_links_of_one_leg_overlap_but_never_collide() -> None:
    with World() as world:
        world.fix_base(0.4)
        cid, robot = world.client, world.robot
        for i in range(4):
            upper, lower = world._pb_joint[3 * i + 1], world._pb_joint[3 * i + 2]
            near = pb.getClosestPoints(robot, robot, 0.0, upper, lower, physicsClientId=cid)
            assert near and min(c[8] for c in near) < 0  # the cylinders overlap at the knee
        _held(world, np.array(model.Q_NOMINAL), 10)
        pairs = {(c[3], c[4]) for c in pb.getContactPoints(robot, robot, physicsClientId=cid)}
        same_leg = {
            (world._pb_joint[3 * i + a], world._pb_joint[3 * i + b])
            for i in range(4)
            for a in range(3)
            for b in range(3)
        }
        assert not pairs & same_leg
