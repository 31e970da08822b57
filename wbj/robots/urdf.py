"""wbj's own URDF reader (``xml.etree``): links, joints, inertias and primitive collision shapes.

Independent of Pinocchio on purpose, so that Pinocchio stays an outside check of what this reader
(and the kinematics built on it) make of a file. Meshes are never opened (a ``<mesh>`` collision is
recorded by its file name only), so ``package://`` paths need not resolve.

Conventions of the URDF specification: SI units; ``<origin rpy>`` is roll-pitch-yaw about the
fixed axes, ``R = R_z(yaw) R_y(pitch) R_x(roll)``; a joint's frame is its ``<origin>`` in the
parent link's frame and is the child link's frame at a zero joint angle; a missing ``<axis>`` is
``(1, 0, 0)``; a link without ``<inertial>`` has zero mass (PyBullet would give it 1 kg, Pinocchio
and the specification none).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

MOVABLE_TYPES = ("revolute", "continuous", "prismatic", "floating", "planar")
"""URDF joint types with a degree of freedom (everything but ``fixed``)."""


def rpy_matrix(rpy) -> np.ndarray:
    """``R_z(yaw) R_y(pitch) R_x(roll)`` (3, 3) of a URDF ``rpy`` triple [rad]."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


@dataclass(frozen=True, eq=False)
class Pose:
    """A rigid transform: ``x_parent = rotation @ x_child + translation`` [m]."""

    rotation: np.ndarray  # (3, 3)
    translation: np.ndarray  # (3,) [m]

    def compose(self, other: Pose) -> Pose:
        """``self ∘ other``: ``other`` expressed in this pose's parent frame."""
        return Pose(
            self.rotation @ other.rotation, self.rotation @ other.translation + self.translation
        )

    def apply(self, point: np.ndarray) -> np.ndarray:
        """A point (3,) [m] of the child frame in the parent frame."""
        return self.rotation @ point + self.translation


IDENTITY = Pose(np.eye(3), np.zeros(3))


@dataclass(frozen=True, eq=False)
class Inertial:
    """A link's ``<inertial>``: mass [kg], COM (3,) [m] and inertia (3, 3) [kg m²] about the COM,
    both in the link frame (the ``<origin>`` rotation already applied)."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True, eq=False)
class Collision:
    """One ``<collision>`` of a link: ``kind`` is ``box`` | ``cylinder`` | ``sphere`` | ``mesh``.

    ``size``: box full sizes (x, y, z) [m]; cylinder (radius, length) [m], axis along its own z;
    sphere (radius,) [m]; mesh the scale (3,) (its ``filename`` in ``mesh``, never opened).
    ``pose``: the shape's frame in the link frame.
    """

    kind: str
    size: tuple[float, ...]
    pose: Pose
    mesh: str | None = None


@dataclass(frozen=True, eq=False)
class Link:
    """A URDF ``<link>``: its inertial (zero mass when absent) and collision shapes."""

    name: str
    inertial: Inertial
    collisions: tuple[Collision, ...]
    has_inertial: bool


@dataclass(frozen=True, eq=False)
class Joint:
    """A URDF ``<joint>``. ``origin``: the joint (child link) frame in the parent link frame;
    ``axis`` unit (3,) in the joint frame; limits [rad or m], effort [N m or N], velocity
    [rad/s or m/s] (``None`` where the file gives none)."""

    name: str
    type: str
    parent: str
    child: str
    origin: Pose
    axis: np.ndarray
    lower: float | None
    upper: float | None
    effort: float | None
    velocity: float | None


@dataclass(frozen=True, eq=False)
class UrdfModel:
    """A parsed URDF: links and joints by name, and the root link (a child of no joint)."""

    name: str
    path: str
    links: dict[str, Link]
    joints: dict[str, Joint]
    root: str

    def child_joints(self, link: str) -> list[Joint]:
        """The joints whose parent is ``link``, in file order."""
        return [j for j in self.joints.values() if j.parent == link]


def _floats(text: str | None, n: int, default: float = 0.0) -> np.ndarray:
    if text is None:
        return np.full(n, default)
    values = [float(v) for v in text.split()]
    if len(values) != n:
        raise ValueError(f"expected {n} numbers, got {text!r}")
    return np.array(values)


def _pose(element: ET.Element | None) -> Pose:
    if element is None:
        return IDENTITY
    return Pose(rpy_matrix(_floats(element.get("rpy"), 3)), _floats(element.get("xyz"), 3))


def _inertial(element: ET.Element | None) -> tuple[Inertial, bool]:
    if element is None:
        return Inertial(0.0, np.zeros(3), np.zeros((3, 3))), False
    pose = _pose(element.find("origin"))
    mass_el = element.find("mass")
    mass = float(mass_el.get("value", 0.0)) if mass_el is not None else 0.0
    i = element.find("inertia")
    get = (lambda k: float(i.get(k, 0.0))) if i is not None else (lambda k: 0.0)
    tensor = np.array(
        [
            [get("ixx"), get("ixy"), get("ixz")],
            [get("ixy"), get("iyy"), get("iyz")],
            [get("ixz"), get("iyz"), get("izz")],
        ]
    )
    R = pose.rotation
    return Inertial(mass, pose.translation, R @ tensor @ R.T), True


def _collision(element: ET.Element) -> Collision | None:
    geometry = element.find("geometry")
    if geometry is None or len(geometry) == 0:
        return None
    shape = geometry[0]
    pose = _pose(element.find("origin"))
    if shape.tag == "box":
        return Collision("box", tuple(float(v) for v in _floats(shape.get("size"), 3)), pose)
    if shape.tag == "cylinder":
        return Collision(
            "cylinder", (float(shape.get("radius", 0)), float(shape.get("length", 0))), pose
        )
    if shape.tag == "sphere":
        return Collision("sphere", (float(shape.get("radius", 0)),), pose)
    if shape.tag == "mesh":
        scale = tuple(float(v) for v in _floats(shape.get("scale"), 3, 1.0))
        return Collision("mesh", scale, pose, shape.get("filename"))
    return None


def _optional(element: ET.Element | None, key: str) -> float | None:
    if element is None or element.get(key) is None:
        return None
    return float(element.get(key))


def _joint(element: ET.Element) -> Joint:
    name = element.get("name", "")
    axis_el = element.find("axis")
    axis = _floats(axis_el.get("xyz") if axis_el is not None else None, 3)
    if axis_el is None:
        axis = np.array([1.0, 0.0, 0.0])
    norm = float(np.linalg.norm(axis))
    jtype = element.get("type", "")
    if norm == 0.0 and jtype in ("revolute", "continuous", "prismatic"):
        raise ValueError(f"joint {name!r}: zero <axis>")
    limit = element.find("limit")
    parent, child = element.find("parent"), element.find("child")
    if parent is None or child is None:
        raise ValueError(f"joint {name!r}: needs <parent> and <child>")
    return Joint(
        name=name,
        type=jtype,
        parent=parent.get("link", ""),
        child=child.get("link", ""),
        origin=_pose(element.find("origin")),
        axis=axis / norm if norm else axis,
        lower=_optional(limit, "lower"),
        upper=_optional(limit, "upper"),
        effort=_optional(limit, "effort"),
        velocity=_optional(limit, "velocity"),
    )


def read(path: str | Path) -> UrdfModel:
    """Parse the URDF at ``path``.

    Raises:
        ValueError: not a ``<robot>``, a joint naming an unknown link, or not one root link.
    """
    path = Path(path)
    root = ET.parse(path).getroot()
    if root.tag != "robot":
        raise ValueError(f"{path}: not a URDF (root element <{root.tag}>, expected <robot>)")
    links: dict[str, Link] = {}
    for el in root.findall("link"):
        inertial, has = _inertial(el.find("inertial"))
        shapes = tuple(c for c in (_collision(x) for x in el.findall("collision")) if c)
        links[el.get("name", "")] = Link(el.get("name", ""), inertial, shapes, has)
    joints = {j.name: j for j in (_joint(el) for el in root.findall("joint"))}
    for j in joints.values():
        for link in (j.parent, j.child):
            if link not in links:
                raise ValueError(f"{path}: joint {j.name!r} names unknown link {link!r}")
    children = {j.child for j in joints.values()}
    roots = [name for name in links if name not in children]
    if len(roots) != 1:
        raise ValueError(f"{path}: expected one root link (a child of no joint), found {roots}")
    return UrdfModel(root.get("name", path.stem), str(path), links, joints, roots[0])
