"""Single-leg kinematics and the body-frame centre of mass, in closed form (sympy).

Paper section III and IV-A/C. Every expression is built first with symbolic link parameters (for
reading) and then with the numbers of :mod:`wbj.model` substituted (for code generation).

Chain of one leg (body frame: x forward, y left, z up)::

    FP_L,i(q_i) = p_hip + R_x(q_roll) (p_pitch + R_y(q_pitch) (p_knee + R_y(q_knee) p_foot))
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import sympy as sp

from wbj import model

# Joint-angle symbols, q_a order (leg by leg: roll, pitch, knee).
Q_A = sp.Matrix(sp.symbols(" ".join(f"q_{n}" for n in model.JOINT_NAMES), real=True))


def leg_joints(leg: str) -> sp.Matrix:
    """The three joint symbols ``(roll, pitch, knee)`` of ``leg``, shape (3, 1)."""
    s = model.leg_slice(leg)
    return Q_A[s.start : s.stop, 0]


def rot_x(a: sp.Expr) -> sp.Matrix:
    """Rotation about x by ``a`` [rad], (3, 3)."""
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a: sp.Expr) -> sp.Matrix:
    """Rotation about y by ``a`` [rad], (3, 3)."""
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])


# Symbolic link parameters of a generic leg [m] (for display; numbers are substituted per leg).
h_x, h_y, d_y, l_1, f_x, f_z = sp.symbols("h_x h_y d_y l_1 f_x f_z", real=True)
GENERIC_PARAMETERS = (h_x, h_y, d_y, l_1, f_x, f_z)


def leg_parameters(leg: str) -> dict[sp.Symbol, float]:
    """Numbers of :mod:`wbj.model` for the generic symbols of ``leg``."""
    hip = model.HIP_ROLL_ORIGIN_BODY[leg]
    pitch = model.HIP_PITCH_ORIGIN_HIP[leg]
    foot = model.FOOT_POINT_LOWER[leg]
    return {
        h_x: hip[0],
        h_y: hip[1],
        d_y: pitch[1],
        l_1: -model.KNEE_ORIGIN_UPPER[2],
        f_x: foot[0],
        f_z: -foot[2],
    }


def generic_foot_body(q: sp.Matrix) -> sp.Matrix:
    """``FP_L(q)`` of a generic leg with symbolic link parameters, (3, 1), simplified."""
    roll, pitch, knee = q
    p_hip = sp.Matrix([h_x, h_y, 0])
    p_pitch = sp.Matrix([0, d_y, 0])
    p_knee = sp.Matrix([0, 0, -l_1])
    p_foot = sp.Matrix([f_x, 0, -f_z])
    fp = p_hip + rot_x(roll) * (p_pitch + rot_y(pitch) * (p_knee + rot_y(knee) * p_foot))
    return sp.simplify(sp.expand_trig(fp).applyfunc(sp.trigsimp))


def _numeric(expr: sp.Matrix, leg: str) -> sp.Matrix:
    return expr.subs(leg_parameters(leg))


@cache
def foot_body(leg: str) -> sp.Matrix:
    """``FP_L,i(q_i)``: foot centre of ``leg`` in the body frame [m], (3, 1), numeric parameters."""
    q = leg_joints(leg)
    return _numeric(generic_foot_body(sp.Matrix(sp.symbols("r p k", real=True))), leg).subs(
        dict(zip(sp.symbols("r p k", real=True), q, strict=True))
    )


@cache
def leg_jacobian(leg: str) -> sp.Matrix:
    """``J_leg,i = ∂FP_L,i/∂q_i`` [m/rad], (3, 3)."""
    return foot_body(leg).jacobian(leg_joints(leg))


@cache
def leg_length(leg: str) -> sp.Expr:
    """Eq. 8: ``L_i = ‖FP_L,i‖`` [m], the distance from the COB to foot ``i``."""
    fp = foot_body(leg)
    return sp.sqrt((fp.T * fp)[0, 0])


def generic_leg_length_gradients() -> tuple[sp.Matrix, sp.Matrix]:
    """Eq. 8–9 in general form: ``∂L/∂X_B = (X_B − FP_G)ᵀ / L`` and ``∂L/∂FP_L = FP_Lᵀ / L``.

    Derived by sympy from ``L = ‖X_B − FP_G‖`` and ``L = ‖FP_L‖``; each is a (1, 3) row.
    """
    xb = sp.Matrix(sp.symbols("X_B1:4", real=True))
    fpg = sp.Matrix(sp.symbols("FP_G1:4", real=True))
    fpl = sp.Matrix(sp.symbols("FP_L1:4", real=True))
    length_world = sp.sqrt(((xb - fpg).T * (xb - fpg))[0, 0])
    length_body = sp.sqrt((fpl.T * fpl)[0, 0])
    return sp.Matrix([length_world]).jacobian(xb), sp.Matrix([length_body]).jacobian(fpl)


def _link_com_positions(leg: str) -> list[tuple[float, sp.Matrix]]:
    """(mass [kg], COM position in the body frame [m]) of the three links of ``leg``."""
    roll, pitch, knee = leg_joints(leg)
    p_hip = sp.Matrix(model.HIP_ROLL_ORIGIN_BODY[leg])
    p_pitch = sp.Matrix(model.HIP_PITCH_ORIGIN_HIP[leg])
    p_knee = sp.Matrix(model.KNEE_ORIGIN_UPPER)
    hip = model.hip_inertia(leg)
    up, lo = model.UPPER_LEG_INERTIA, model.LOWER_LEG_INERTIA
    r_hip = rot_x(roll)
    r_up = r_hip * rot_y(pitch)
    r_lo = r_hip * rot_y(pitch + knee)
    hip_origin = p_hip
    up_origin = p_hip + r_hip * p_pitch
    lo_origin = up_origin + r_up * p_knee
    return [
        (hip.mass, hip_origin + r_hip * sp.Matrix(hip.com)),
        (up.mass, up_origin + r_up * sp.Matrix(up.com)),
        (lo.mass, lo_origin + r_lo * sp.Matrix(lo.com)),
    ]


@cache
def com_body() -> sp.Matrix:
    """Eq. 13: ``X_ML(q_a)``, the whole-robot COM in the body frame [m], (3, 1)."""
    total = sp.Matrix(model.BODY_INERTIA.com) * model.BODY_INERTIA.mass
    for leg in model.LEGS:
        for mass, position in _link_com_positions(leg):
            total += mass * position
    return (total / model.TOTAL_MASS).applyfunc(sp.expand)


@cache
def com_body_jacobian() -> sp.Matrix:
    """``∂X_ML/∂q_a`` [m/rad], (3, 12)."""
    return com_body().jacobian(Q_A)


# --- the same chain for any 3-DOF point-foot quadruped (wbj.robots) ----------------------------
# A general leg has three joints with unit axes a_1 ≈ ±x, a_2 ≈ ±y, a_3 ∥ a_2 and offsets between
# them (wbj.robots.description). The derivation is done once with every number a symbol (30 link
# parameters); a robot's numbers enter when its CasADi functions are built (wbj.robots.kinematics),
# so no number is ever printed through sympy. LittleDog's functions above are untouched and keep
# its committed generated code.


def rot_axis(u: sp.Matrix, a: sp.Expr) -> sp.Matrix:
    """``R(u, a) = I cos a + [u]× sin a + u uᵀ (1 − cos a)`` (3, 3) for a unit axis ``u`` (3, 1)
    (Rodrigues; :func:`rot_x` and :func:`rot_y` are ``u = x`` and ``u = y``)."""
    K = sp.Matrix([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    return sp.eye(3) * sp.cos(a) + K * sp.sin(a) + (u * u.T) * (1 - sp.cos(a))


def _vector_symbols(name: str) -> sp.Matrix:
    return sp.Matrix(sp.symbols(f"{name}_x {name}_y {name}_z", real=True))


@dataclass(frozen=True)
class GeneralLeg:
    """One general leg in closed form (sympy), every number a symbol.

    ``q`` (3, 1) the joint angles [rad]; ``parameters`` (30, 1): ``h`` the abduction joint's
    position, ``d_1 d_2 d_3`` the offsets abduction → flexion → knee → foot, ``a_1 a_2 a_3`` the
    unit joint axes, ``c_1 c_2 c_3`` the links' COMs relative to their joints (all body axes at
    the zero configuration, [m]); ``foot`` eq. 1, ``FP_L = h + R_1 d_1 + R_1 R_2 d_2 +
    R_1 R_2 R_3 d_3`` (3, 1) with ``R_k = R(a_k, q_k)``; ``foot_jacobian`` ``∂FP_L/∂q`` (3, 3);
    ``link_coms`` the three links' COM positions ``p_k + R_1…R_k c_k`` (3, 1), the terms of
    eq. 13.
    """

    q: sp.Matrix
    parameters: sp.Matrix
    foot: sp.Matrix
    foot_jacobian: sp.Matrix
    link_coms: tuple[sp.Matrix, sp.Matrix, sp.Matrix]


@cache
def general_leg() -> GeneralLeg:
    """The :class:`GeneralLeg` (built once per process, ~1 s)."""
    q = sp.Matrix(sp.symbols("q_1:4", real=True))
    h = _vector_symbols("h")
    d = [_vector_symbols(f"d_{k}") for k in (1, 2, 3)]
    a = [_vector_symbols(f"a_{k}") for k in (1, 2, 3)]
    c = [_vector_symbols(f"c_{k}") for k in (1, 2, 3)]
    r1 = rot_axis(a[0], q[0])
    r2 = r1 * rot_axis(a[1], q[1])
    r3 = r2 * rot_axis(a[2], q[2])
    joints = [h, h + r1 * d[0], h + r1 * d[0] + r2 * d[1]]
    foot = joints[2] + r3 * d[2]
    coms = tuple(p + r * com for p, r, com in zip(joints, (r1, r2, r3), c, strict=True))
    parameters = sp.Matrix.vstack(h, *d, *a, *c)
    return GeneralLeg(q, parameters, foot, foot.jacobian(q), coms)
