"""Falls from real contact only (issue 26): a non-foot contact point that an engine reports
inside its contact margin, before the surfaces meet and with no force, is a near miss, not a
fall; one that touches, penetrates or carries a normal force is."""

from __future__ import annotations

import math

import pybullet as pb
import pytest

from wbj.sim import World
from wbj.sim.state import touches


@pytest.mark.parametrize(
    ("distance", "force", "expected"),
    [
        (0.25e-3, 0.0, False),  # [m], [N] a near miss inside the margin
        (0.0, 0.0, True),  # touching
        (-1e-6, 0.0, True),  # penetrating
        (3e-6, 0.85, True),  # apart by round-off, but pushing (Bullet's case-4 contact)
    ],
)
def test_a_contact_counts_where_it_touches_or_pushes(distance, force, expected):
    assert touches(distance, force) is expected


def _upside_down_with_gap(world: World, gap: float) -> list:
    """The robot upside down (legs up), its body's lowest point ``gap`` [m] above the ground:
    the contact points PyBullet reports for that pose (collision detection only, no forces)."""
    cid, robot = world._client, world._robot
    flipped = pb.getQuaternionFromEuler([math.pi, 0.0, 0.0])
    pb.resetBasePositionAndOrientation(robot, [0, 0, 1.0], flipped, physicsClientId=cid)
    lowest = min(pb.getAABB(robot, link, physicsClientId=cid)[0][2]
                 for link in range(-1, pb.getNumJoints(robot, physicsClientId=cid)))  # fmt: skip
    pb.resetBasePositionAndOrientation(robot, [0, 0, 1.0 - lowest + gap], flipped,
                                       physicsClientId=cid)  # fmt: skip
    pb.performCollisionDetection(physicsClientId=cid)
    return list(pb.getContactPoints(bodyA=robot, physicsClientId=cid))


def _non_foot(world: World, contacts: list) -> bool:
    world._contacts, world._classified, world._state = contacts, None, None
    return bool(world.state().non_foot_contact)


def test_a_link_held_just_inside_the_contact_margin_is_not_a_fall():
    with World() as world:
        world.reset()
        near = _upside_down_with_gap(world, 0.25e-3)
        assert near, "PyBullet reports no contact point inside its margin: the test has no case"
        assert all(c[8] > 0.0 and c[9] == 0.0 for c in near)  # apart, no force
        assert not _non_foot(world, near)
        into = _upside_down_with_gap(world, -0.1e-3)
        assert any(c[8] <= 0.0 for c in into)
        assert _non_foot(world, into)
