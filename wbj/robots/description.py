"""The ``Robot`` description: every number of one 3-DOF point-foot quadruped, in wbj's convention.

Frames: the robot's body frame is its URDF root link's frame (x forward, y left, z up); every
vector below is expressed in it with all joints at zero. Each leg is wbj's chain (paper eq. 1)::

    FP_L,i(q_i) = h + R(a_1, q_1) (d_1 + R(a_2, q_2) (d_2 + R(a_3, q_3) d_3))

with ``h`` the abduction joint's position, ``d_1`` abduction → flexion joint, ``d_2`` flexion →
knee joint, ``d_3`` knee → foot point, ``a_1 ≈ ±x`` (abduction), ``a_2 ≈ ±y`` (flexion),
``a_3 ∥ a_2`` (knee) the joints' unit axes and ``R(a, q)`` the rotation by ``q`` about ``a``.
``q_i`` are the URDF's own joint angles, so a joint whose axis points along ``-x`` or ``-y`` has
axis sign -1 and its URDF limits apply unchanged. LittleDog's chain (``derivations/legs.py``) is
the case ``a = (x, y, y)``.
"""

from __future__ import annotations

import functools
import hashlib
import re
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from wbj.model import LEGS


@dataclass(frozen=True, eq=False)
class LinkInertia:
    """One rigid link (fixed joints lumped in): mass [kg], COM (3,) [m] relative to the point
    named by the owner (a leg link's joint position, or the body origin), inertia (3, 3)
    [kg m²] about the COM; body axes at the zero configuration."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True, eq=False)
class CollisionShape:
    """A primitive collision shape (box, cylinder or sphere; meshes are replaced by a rule).

    ``owner`` is ``"body"`` or ``"<slot>:<joint index 0-2>"`` (the leg link it moves with);
    ``center`` (3,) [m] and ``rotation`` (3, 3) the shape's frame in body axes at the zero
    configuration, ``center`` relative to the owner's joint position (or the body origin);
    ``size`` as :class:`wbj.robots.urdf.Collision`; ``source`` ``"URDF"`` or the rule that made
    it (:mod:`wbj.robots.collision`, for links whose URDF collisions are all meshes).
    """

    owner: str
    link: str
    kind: str
    size: tuple[float, ...]
    center: np.ndarray
    rotation: np.ndarray
    source: str = "URDF"


@dataclass(frozen=True, eq=False)
class LegChain:
    """One leg in wbj's chain convention (module docstring); arrays in body axes, (3,) or (3, 3).

    ``axes[k]`` the unit axis of joint k; ``axis_signs[k]`` +1 or -1 (sign of its x component
    for the abduction, y for flexion and knee); ``hip`` [m]; ``offsets[k]`` [m] ``d_{k+1}``;
    ``links[k]`` the link that joint k moves, COM relative to joint k's position; ``lower``,
    ``upper`` [rad], ``effort`` [N m], ``velocity`` [rad/s] per joint; ``link_names[k]`` the
    URDF link joint k moves (its child link; links welded below it are lumped into it).
    """

    slot: str
    joint_names: tuple[str, str, str]
    axes: np.ndarray
    axis_signs: tuple[int, int, int]
    hip: np.ndarray
    offsets: np.ndarray
    links: tuple[LinkInertia, LinkInertia, LinkInertia]
    lower: np.ndarray
    upper: np.ndarray
    effort: np.ndarray
    velocity: np.ndarray
    foot_link: str
    link_names: tuple[str, str, str] = ("", "", "")

    def joint_positions(self) -> np.ndarray:
        """(3, 3) [m] the three joints' positions in the body frame at zero, rows."""
        return np.array(
            [self.hip, self.hip + self.offsets[0], self.hip + self.offsets[0] + self.offsets[1]]
        )


@dataclass(frozen=True, eq=False)
class RobotDescription:
    """A 3-DOF point-foot quadruped's numbers (see the module docstring for frames and the chain).

    Contract attributes: ``name``; ``mass`` [kg] (the whole robot); ``legs`` the slots
    ``("FL", "FR", "BL", "BR")``; ``joint_names`` (12,) the URDF's joints in ``q_a`` order;
    ``foot_links`` (4,); ``q_nominal`` (12,) [rad] the standing posture (the kinematics and
    Jacobians are added by :class:`wbj.robots.robot.Robot`). ``lower``, ``upper`` [rad],
    ``effort`` [N m], ``velocity`` [rad/s] are (12,) in ``q_a`` order. ``body`` is the root
    link with everything welded to it (COM relative to the body origin). ``sources`` says where
    each number came from (``overrides`` replace some, with their own source); ``placeholders``
    lists numbers that look like placeholders of the file (not used by wbj; read them before
    trusting a limit).
    Scales: ``leg_length`` [m] the mean over legs of ``|d_2| + |d_3|`` (thigh plus shank);
    ``standing_height`` [m] the mean depth of the feet below the body origin at ``q_nominal``
    (:func:`wbj.robots.chain.standing_height`).
    """

    name: str
    urdf_path: str
    root_link: str
    chains: tuple[LegChain, LegChain, LegChain, LegChain]
    body: LinkInertia
    q_nominal: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    effort: np.ndarray
    velocity: np.ndarray
    collisions: tuple[CollisionShape, ...]
    sources: Mapping[str, str]  # read-only (a MappingProxyType)
    placeholders: tuple[str, ...]
    standing_height: float
    skipped_meshes: int = 0
    legs: tuple[str, ...] = field(default=LEGS)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The 12 URDF joint names in ``q_a`` order: slot by slot, abduction, flexion, knee."""
        return tuple(n for chain in self.chains for n in chain.joint_names)

    @property
    def foot_links(self) -> tuple[str, ...]:
        """The link whose origin (or collision sphere centre) is each slot's foot point."""
        return tuple(chain.foot_link for chain in self.chains)

    @property
    def mass(self) -> float:
        """Total mass [kg]: the body and the twelve leg links."""
        return self.body.mass + sum(link.mass for c in self.chains for link in c.links)

    @property
    def body_inertia(self) -> np.ndarray:
        """(3, 3) [kg m²] the body's inertia about its own COM, body axes."""
        return self.body.inertia

    @property
    def leg_length(self) -> float:
        """[m] mean over the legs of thigh plus shank length, ``|d_2| + |d_3|``."""
        return float(
            np.mean(
                [np.linalg.norm(c.offsets[1]) + np.linalg.norm(c.offsets[2]) for c in self.chains]
            )
        )

    def chain(self, slot: str) -> LegChain:
        """The :class:`LegChain` of ``slot``; ``ValueError`` for an unknown slot."""
        if slot not in self.legs:
            raise ValueError(f"unknown leg {slot!r}; legs are {self.legs}")
        return self.chains[self.legs.index(slot)]

    @property
    def identifier(self) -> str:
        """``name`` as a C identifier (letters, digits, ``_``): the robot's CasADi functions'
        and compiled libraries' names."""
        return re.sub(r"\W", "_", self.name) or "robot"

    @functools.cached_property
    def description_hash(self) -> str:
        """SHA-256 (hex) of every number the kinematics and Jacobians depend on."""
        h = hashlib.sha256(self.name.encode())
        arrays = [self.body.com, np.array([self.body.mass])]
        for c in self.chains:
            arrays += [c.axes, c.hip, c.offsets]
            arrays += [np.concatenate([[k.mass], k.com]) for k in c.links]
        for a in arrays:
            h.update(np.ascontiguousarray(a, dtype=float).tobytes())
        return h.hexdigest()

    @functools.cached_property
    def model_hash(self) -> str:
        """SHA-256 (hex) of every number and name wbj's generated files of this robot depend on
        (:attr:`description_hash`'s, plus inertias, limits, efforts, velocities, the standing
        posture, collision shapes and the joint, link and foot names): the key of its code in
        the compile cache and the ``description_sha256`` of its manifest."""
        h = hashlib.sha256(self.description_hash.encode())
        names = [self.root_link, *self.joint_names, *self.foot_links]
        names += [n for c in self.chains for n in c.link_names]
        arrays = [self.body.inertia, self.q_nominal, self.lower, self.upper]
        arrays += [self.effort, self.velocity]
        arrays += [k.inertia for c in self.chains for k in c.links]
        for shape in self.collisions:
            names += [shape.owner, shape.link, shape.kind]
            arrays += [np.array(shape.size), shape.center, shape.rotation]
        h.update("\0".join(names).encode())
        for a in arrays:
            h.update(np.ascontiguousarray(a, dtype=float).tobytes())
        return h.hexdigest()
