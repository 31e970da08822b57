"""From a lumped URDF tree to four :class:`~wbj.robots.description.LegChain` in slot order.

A URDF fits when the root body carries exactly four movable joints and each starts a chain of
three revolute joints (one body each, the last body with no movable joint below): abduction with
its axis along ±x, flexion along ±y, the knee parallel to the flexion. The legs take the slots
``FL FR BL BR`` by the signs of the abduction joint's x (front > 0) and y (left > 0) in the root
link's frame. Anything else is a ``ValueError`` naming the joint or link and what was expected.

Foot point (the leaf below the knee): the origin of ``foot_link`` when the caller names one;
else the origin of the single leaf link welded below the knee (a ``<link>`` on a fixed joint,
as example-robot-data's ``*_FOOT``/``*_foot``); else, when the knee's link is itself the leaf,
the centre of its collision sphere farthest from the knee (LittleDog's point foot).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from wbj.model import LEGS
from wbj.robots.description import LegChain, LinkInertia
from wbj.robots.tree import Tree

AXIS_TOLERANCE = 1e-6
"""How far (1 − |cos|) a joint axis may be from its expected direction (rounded ``rpy``s give
~1e-12 off the axes; the chain keeps the URDF's exact axis, this only accepts it)."""

EXPECTED_AXIS = {0: np.array([1.0, 0.0, 0.0]), 1: np.array([0.0, 1.0, 0.0])}


def _revolute_chain(tree: Tree, first: str) -> list[str]:
    """The bodies of the leg starting at body ``first`` (3 expected), checked for shape."""
    bodies = [first]
    while tree.children[bodies[-1]]:
        below = tree.children[bodies[-1]]
        if len(below) > 1:
            names = [tree.bodies[b].joint.name for b in below]
            raise ValueError(
                f"link {bodies[-1]!r} has {len(below)} movable joints {names}; a leg is one "
                "chain of 3 revolute joints (abduction, flexion, knee)"
            )
        bodies.append(below[0])
    names = [tree.bodies[b].joint.name for b in bodies]
    if len(bodies) != 3:
        raise ValueError(
            f"the leg starting at joint {names[0]!r} has {len(bodies)} movable joints {names}; "
            "expected 3 revolute joints (abduction about x, flexion and knee about y)"
        )
    for b in bodies:
        joint = tree.bodies[b].joint
        if joint.type not in ("revolute", "continuous"):
            raise ValueError(f"joint {joint.name!r} is {joint.type!r}; expected a revolute joint")
    return bodies


def _check_axes(tree: Tree, bodies: list[str]) -> np.ndarray:
    axes = np.array([tree.joint_axis(b) for b in bodies])
    roles = ("abduction", "hip flexion", "knee")
    for k in (0, 1):
        cos = float(axes[k] @ EXPECTED_AXIS[k])
        if 1.0 - abs(cos) > AXIS_TOLERANCE:
            raise ValueError(
                f"joint {tree.bodies[bodies[k]].joint.name!r} ({roles[k]}) has axis "
                f"{np.round(axes[k], 6)} in the root frame; expected ±{'xy'[k]}"
            )
    if 1.0 - abs(float(axes[2] @ axes[1])) > AXIS_TOLERANCE:
        raise ValueError(
            f"joint {tree.bodies[bodies[2]].joint.name!r} (knee) has axis {np.round(axes[2], 6)} "
            f"in the root frame, not parallel to the hip flexion axis {np.round(axes[1], 6)}"
        )
    return axes


def _foot_point(tree: Tree, knee_body: str, named: str | None) -> tuple[str, np.ndarray]:
    """The foot link and its point in the root frame at zero [m]."""
    body = tree.bodies[knee_body]
    if named is not None:
        return named, tree.link_pose[named].translation.copy()
    leaves = [link for link in body.leaves if link != knee_body]
    if len(leaves) == 1:
        return leaves[0], tree.link_pose[leaves[0]].translation.copy()
    if len(leaves) > 1:
        raise ValueError(
            f"below the knee joint {body.joint.name!r} there are {len(leaves)} leaf links "
            f"{leaves}; name the foot with foot_links="
        )
    knee = tree.joint_position(knee_body)
    spheres = [pose.translation for link, c, pose in body.collisions if c.kind == "sphere"]
    if not spheres:
        raise ValueError(
            f"link {knee_body!r} (below the knee joint {body.joint.name!r}) has no leaf link "
            "and no collision sphere to take as the foot; name the foot with foot_links="
        )
    far = max(spheres, key=lambda p: float(np.linalg.norm(p - knee)))
    return knee_body, far.copy()


def _link_inertia(tree: Tree, body: str, origin: np.ndarray) -> LinkInertia:
    m = tree.bodies[body].mass
    return LinkInertia(m.mass, m.com - origin, m.inertia.copy())


def _limit(value: float | None, default: float) -> float:
    return default if value is None else value


def _bound(joint, value: float | None, unbounded: float) -> float:
    """A position limit [rad]: none on a continuous joint; 0 where a revolute one gives none
    (the URDF specification's default)."""
    return unbounded if joint.type == "continuous" else _limit(value, 0.0)


def _chain(tree: Tree, slot: str, bodies: list[str], foot: str | None) -> LegChain:
    axes = _check_axes(tree, bodies)
    joints = [tree.bodies[b].joint for b in bodies]
    positions = np.array([tree.joint_position(b) for b in bodies])
    foot_link, foot_point = _foot_point(tree, bodies[2], foot)
    signs = (
        int(np.sign(axes[0][0])),
        int(np.sign(axes[1][1])),
        int(np.sign(axes[2][1])),
    )
    return LegChain(
        slot=slot,
        joint_names=(joints[0].name, joints[1].name, joints[2].name),
        axes=axes,
        axis_signs=signs,
        hip=positions[0].copy(),
        offsets=np.array(
            [positions[1] - positions[0], positions[2] - positions[1], foot_point - positions[2]]
        ),
        links=tuple(_link_inertia(tree, b, p) for b, p in zip(bodies, positions, strict=True)),
        lower=np.array([_bound(j, j.lower, -np.inf) for j in joints]),
        upper=np.array([_bound(j, j.upper, np.inf) for j in joints]),
        effort=np.array([_limit(j.effort, np.nan) for j in joints]),
        velocity=np.array([_limit(j.velocity, np.nan) for j in joints]),
        foot_link=foot_link,
        link_names=(bodies[0], bodies[1], bodies[2]),
    )


def _slot(position: np.ndarray, joint: str) -> str:
    if position[0] == 0.0 or position[1] == 0.0:
        raise ValueError(
            f"joint {joint!r} sits at x = {position[0]:g}, y = {position[1]:g} m in the root "
            "frame; a leg's slot needs a nonzero x (front/back) and y (left/right)"
        )
    return ("F" if position[0] > 0 else "B") + ("L" if position[1] > 0 else "R")


def _foot_owner(tree: Tree, legs: dict[str, list[str]], link: str) -> str:
    if link not in tree.body_of:
        raise ValueError(f"foot link {link!r} is not a link of {tree.urdf.path}")
    for slot, bodies in legs.items():
        if tree.body_of[link] == bodies[2]:
            return slot
    raise ValueError(
        f"foot link {link!r} is not welded below a knee (it moves with link "
        f"{tree.body_of[link]!r}); a foot must be fixed to the last link of a leg"
    )


def leg_chains(tree: Tree, foot_links: Iterable[str] | None = None) -> tuple[LegChain, ...]:
    """The four legs of ``tree`` in :data:`wbj.model.LEGS` order (see the module docstring).

    Args:
        tree: the lumped URDF tree.
        foot_links: optional link names, one per leg in any order, each welded below a knee.
    """
    firsts = tree.children[tree.root]
    names = [tree.bodies[b].joint.name for b in firsts]
    if len(firsts) != 4:
        raise ValueError(
            f"the root link {tree.root!r} carries {len(firsts)} movable joints {names}; "
            "expected 4 legs"
        )
    legs: dict[str, list[str]] = {}
    for first in firsts:
        bodies = _revolute_chain(tree, first)
        slot = _slot(tree.joint_position(first), tree.bodies[first].joint.name)
        if slot in legs:
            raise ValueError(
                f"joints {tree.bodies[legs[slot][0]].joint.name!r} and "
                f"{tree.bodies[first].joint.name!r} both sit in slot {slot}; expected one leg "
                "per quadrant of the root frame (x front/back, y left/right)"
            )
        legs[slot] = bodies
    feet: dict[str, str | None] = dict.fromkeys(LEGS)
    if foot_links is not None:
        given = list(foot_links)
        if len(given) != 4:
            raise ValueError(f"foot_links must name 4 links, one per leg; got {given}")
        for link in given:
            feet[_foot_owner(tree, legs, link)] = link
        if None in feet.values():
            raise ValueError(f"foot_links {given} do not name one link below each knee")
    return tuple(_chain(tree, slot, legs[slot], feet[slot]) for slot in LEGS)
