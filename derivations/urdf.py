"""Write the LittleDog URDF (``wbj/assets/littledog.urdf``) from the numbers in :mod:`wbj.model`.

The URDF is generated, not hand-written, so that the kinematic and inertial numbers exist in one
place only. Every link carries its real ``<inertial>`` (PyBullet gives a link without one a mass of
1 kg). Collision shapes, all from :mod:`wbj.model`: the body box (``BODY_BOX``), the legs' cylinders
(``LEG_CYLINDERS``: the whole upper leg, and the shin from the knee to ``SHIN_FOOT_GAP`` above
the foot) and a sphere of radius ``FOOT_RADII[foot]`` at each foot point (two files: point feet,
the default, and LittleDog's 11 mm ball). The world tells a foot contact from a shin contact on
the lower-leg link by where it lies (``FOOT_CONTACT_TOLERANCE``). Visual shapes are simple
primitives for the TinyRenderer snapshots.
"""

from __future__ import annotations

import math

from wbj import model

BODY_BOX = model.BODY_BOX  # [m] visual and collision box of the body
LEG_RADIUS = model.LEG_RADIUS  # [m] visual cylinder radius of the leg links


def _v(xyz) -> str:
    return " ".join(f"{float(x):.6g}" for x in xyz)


def _inertial(inertia: model.LinkInertia) -> str:
    ixx, iyy, izz = inertia.inertia_diag
    return (
        "    <inertial>\n"
        f'      <origin xyz="{_v(inertia.com)}" rpy="0 0 0"/>\n'
        f'      <mass value="{inertia.mass:.6g}"/>\n'
        f'      <inertia ixx="{ixx:.6g}" ixy="0" ixz="0" '
        f'iyy="{iyy:.6g}" iyz="0" izz="{izz:.6g}"/>\n'
        "    </inertial>\n"
    )


def _cylinder_origin(start, end) -> tuple[str, float]:
    """``<origin>`` and length of a cylinder from ``start`` to ``end`` (x-z plane of the link)."""
    dx, dz = end[0] - start[0], end[2] - start[2]
    mid = [start[0] + dx / 2, start[1], start[2] + dz / 2]
    pitch = math.atan2(dx, dz)
    return f'<origin xyz="{_v(mid)}" rpy="0 {pitch:.6g} 0"/>', math.hypot(dx, dz)


def _visual_segment(start, end, material: str) -> str:
    """A visual cylinder from ``start`` to ``end`` (in the x-z plane of the link frame)."""
    origin, length = _cylinder_origin(start, end)
    return (
        "    <visual>\n"
        f"      {origin}\n"
        f'      <geometry><cylinder radius="{LEG_RADIUS}" length="{length:.6g}"/></geometry>\n'
        f'      <material name="{material}"/>\n'
        "    </visual>\n"
    )


def _collision_cylinder(shape: model.LegCylinder) -> str:
    """A collision cylinder of :data:`wbj.model.LEG_CYLINDERS`."""
    origin, length = _cylinder_origin(shape.start, shape.end)
    return (
        "    <collision>\n"
        f"      {origin}\n"
        f'      <geometry><cylinder radius="{shape.radius:.6g}" length="{length:.6g}"/>'
        "</geometry>\n"
        "    </collision>\n"
    )


def _collisions(leg: str, link: str) -> str:
    return "".join(_collision_cylinder(c) for c in model.LEG_CYLINDERS[leg] if c.link == link)


def _joint(name: str, parent: str, child: str, origin, axis, lim, effort: float) -> str:
    return (
        f'  <joint name="{name}" type="revolute">\n'
        f'    <parent link="{parent}"/>\n'
        f'    <child link="{child}"/>\n'
        f'    <origin xyz="{_v(origin)}" rpy="0 0 0"/>\n'
        f'    <axis xyz="{_v(axis)}"/>\n'
        f'    <limit lower="{lim[0]:.6g}" upper="{lim[1]:.6g}" effort="{effort:.6g}" '
        f'velocity="{model.VELOCITY_LIMIT:.6g}"/>\n'
        "  </joint>\n"
    )


URDF_FILES = model.URDF_FILES  # asset file name of each foot variant (wbj.model.FOOT_RADII)


def urdf_text(foot: str = "point") -> str:
    """The URDF of the ``foot`` variant (``"point"`` or ``"ball"``) as a string; deterministic."""
    if foot not in model.FOOT_RADII:
        raise ValueError(f"unknown foot {foot!r}; choose one of {tuple(model.FOOT_RADII)}")
    radius = model.FOOT_RADII[foot]
    body = model.BODY_INERTIA
    parts = [
        '<?xml version="1.0"?>\n',
        "<!-- LittleDog, written by derivations/urdf.py from wbj/model.py. Do not edit:\n",
        "     run `python -m derivations` instead. SI units; "
        "body frame x forward, y left, z up. -->\n",
        '<robot name="littledog">\n',
        '  <material name="body"><color rgba="0.55 0.55 0.6 1"/></material>\n',
        '  <material name="leg"><color rgba="0.25 0.25 0.28 1"/></material>\n',
        '  <material name="foot"><color rgba="0.1 0.1 0.1 1"/></material>\n',
        '  <link name="body">\n',
        _inertial(body),
        "    <visual>\n",
        '      <origin xyz="0 0 0" rpy="0 0 0"/>\n',
        f'      <geometry><box size="{_v(BODY_BOX)}"/></geometry>\n',
        '      <material name="body"/>\n',
        "    </visual>\n",
        "    <collision>\n",
        '      <origin xyz="0 0 0" rpy="0 0 0"/>\n',
        f'      <geometry><box size="{_v(BODY_BOX)}"/></geometry>\n',
        "    </collision>\n",
        "  </link>\n",
    ]
    for k, leg in enumerate(model.LEGS):
        lower, upper = model.JOINT_LOWER, model.JOINT_UPPER
        lim = [(lower[3 * k + j], upper[3 * k + j]) for j in range(3)]
        effort = model.TORQUE_LIMIT[3 * k : 3 * k + 3]
        foot = model.FOOT_POINT_LOWER[leg]
        parts += [
            f'  <link name="{leg}_hip">\n',
            _inertial(model.hip_inertia(leg)),
            "  </link>\n",
            f'  <link name="{leg}_upper_leg">\n',
            _inertial(model.UPPER_LEG_INERTIA),
            _visual_segment((0, 0, 0), model.KNEE_ORIGIN_UPPER, "leg"),
            _collisions(leg, "upper_leg"),
            "  </link>\n",
            f'  <link name="{leg}_lower_leg">\n',
            _inertial(model.LOWER_LEG_INERTIA),
            _visual_segment((0, 0, 0), foot, "leg"),
            _collisions(leg, "lower_leg"),
            "    <visual>\n",
            f'      <origin xyz="{_v(foot)}" rpy="0 0 0"/>\n',
            f'      <geometry><sphere radius="{radius:.6g}"/></geometry>\n',
            '      <material name="foot"/>\n',
            "    </visual>\n",
            "    <collision>\n",
            f'      <origin xyz="{_v(foot)}" rpy="0 0 0"/>\n',
            f'      <geometry><sphere radius="{radius:.6g}"/></geometry>\n',
            "    </collision>\n",
            "  </link>\n",
            _joint(
                f"{leg}_hip_roll",
                "body",
                f"{leg}_hip",
                model.HIP_ROLL_ORIGIN_BODY[leg],
                (1, 0, 0),
                lim[0],
                effort[0],
            ),
            _joint(
                f"{leg}_hip_pitch",
                f"{leg}_hip",
                f"{leg}_upper_leg",
                model.HIP_PITCH_ORIGIN_HIP[leg],
                (0, 1, 0),
                lim[1],
                effort[1],
            ),
            _joint(
                f"{leg}_knee",
                f"{leg}_upper_leg",
                f"{leg}_lower_leg",
                model.KNEE_ORIGIN_UPPER,
                (0, 1, 0),
                lim[2],
                effort[2],
            ),
        ]
    parts.append("</robot>\n")
    return "".join(parts)
