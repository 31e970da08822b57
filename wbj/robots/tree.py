"""A URDF's kinematic tree at the zero configuration, with fixed joints lumped into rigid bodies.

A *body* is a set of links welded by fixed joints: the root link's, and one below each movable
joint. Everything is expressed in the root link's frame with every joint at zero (wbj's chain
convention: the robot's body frame, x forward, y left, z up). Inertias are composed exactly: each
link's inertia rotated into root axes and moved to the body's COM (parallel-axis theorem).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wbj.robots.urdf import IDENTITY, Collision, Joint, Pose, UrdfModel


@dataclass(frozen=True, eq=False)
class MassProperties:
    """Mass [kg], COM (3,) [m] and inertia (3, 3) [kg m²] about the COM, in root axes."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


def combine(parts: list[MassProperties]) -> MassProperties:
    """The mass properties of rigid parts taken as one body (parallel-axis theorem)."""
    mass = float(sum(p.mass for p in parts))
    if mass == 0.0:
        return MassProperties(0.0, np.zeros(3), np.zeros((3, 3)))
    com = sum(p.mass * p.com for p in parts) / mass
    inertia = np.zeros((3, 3))
    for p in parts:
        r = p.com - com
        inertia += p.inertia + p.mass * (float(r @ r) * np.eye(3) - np.outer(r, r))
    return MassProperties(mass, com, inertia)


@dataclass(frozen=True, eq=False)
class Body:
    """Links welded together by fixed joints (root axes, zero configuration).

    ``joint`` is the movable joint above it (``None`` for the root body); ``links`` its links,
    the joint's child (or the root link) first; ``leaves`` its links without child joints;
    ``collisions`` (link name, shape, the shape's pose in root axes).
    """

    joint: Joint | None
    links: tuple[str, ...]
    leaves: tuple[str, ...]
    mass: MassProperties
    collisions: tuple[tuple[str, Collision, Pose], ...]


@dataclass(frozen=True, eq=False)
class Tree:
    """The tree of bodies: ``bodies[name]`` keyed by the body's first link; ``link_pose[link]``
    each link's frame in the root frame at zero; ``body_of[link]`` its body; ``children[body]``
    the bodies hanging below it by a movable joint, in file order."""

    urdf: UrdfModel
    root: str
    bodies: dict[str, Body]
    link_pose: dict[str, Pose]
    body_of: dict[str, str]
    children: dict[str, list[str]]

    def joint_position(self, body: str) -> np.ndarray:
        """The movable joint's origin (a point on its axis) in the root frame [m], (3,)."""
        return self.link_pose[body].translation.copy()

    def joint_axis(self, body: str) -> np.ndarray:
        """The movable joint's unit axis in root axes, (3,)."""
        joint = self.bodies[body].joint
        assert joint is not None
        return self.link_pose[body].rotation @ joint.axis


def build(urdf: UrdfModel) -> Tree:
    """Lump ``urdf``'s fixed joints and place every link at the zero configuration."""
    link_pose: dict[str, Pose] = {urdf.root: IDENTITY}
    body_of: dict[str, str] = {urdf.root: urdf.root}
    members: dict[str, list[str]] = {urdf.root: [urdf.root]}
    children: dict[str, list[str]] = {urdf.root: []}
    stack = [urdf.root]
    while stack:
        link = stack.pop(0)
        for joint in urdf.child_joints(link):
            link_pose[joint.child] = link_pose[link].compose(joint.origin)
            if joint.type == "fixed":
                body_of[joint.child] = body_of[link]
                members[body_of[link]].append(joint.child)
            else:
                body_of[joint.child] = joint.child
                members[joint.child] = [joint.child]
                children[joint.child] = []
                children[body_of[link]].append(joint.child)
            stack.append(joint.child)
    joint_above = {j.child: j for j in urdf.joints.values() if j.type != "fixed"}
    bodies = {}
    for name, links in members.items():
        parts, shapes = [], []
        for link in links:
            pose, data = link_pose[link], urdf.links[link]
            R = pose.rotation
            inertial = data.inertial
            parts.append(
                MassProperties(inertial.mass, pose.apply(inertial.com), R @ inertial.inertia @ R.T)
            )
            shapes += [(link, c, pose.compose(c.pose)) for c in data.collisions]
        leaves = tuple(link for link in links if not urdf.child_joints(link))
        bodies[name] = Body(
            joint_above.get(name), tuple(links), leaves, combine(parts), tuple(shapes)
        )
    return Tree(urdf, urdf.root, bodies, link_pose, body_of, children)
