"""Whole-body Jacobians of the paper (eq. 10, 12, 14, 16), assembled as CasADi graphs.

The single-leg expressions come from :mod:`derivations.legs` (sympy, closed form); this module
composes them, for one stance set at a time, exactly as ``paper/equations.md`` writes them. The
pseudo-inverses of eq. 10 and 12 are exact: the tall ``∂L/∂X_B`` takes the left inverse
``(AᵀA)⁻¹Aᵀ``, the wide ``FP_L,S`` the right inverse ``FP_L,Sᵀ(FP_L,S FP_L,Sᵀ)⁻¹`` (the paper's
``(JᵀJ)⁻¹Jᵀ`` for the redundant case does not exist, see ``equations.md``).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from derivations import legs
from derivations.to_casadi import sympy_to_casadi
from wbj import model


def inv3(m: ca.SX) -> ca.SX:
    """Inverse of a 3×3 matrix by its adjugate, ``adj(M) / det(M)``."""
    a, b, c = m[0, 0], m[0, 1], m[0, 2]
    d, e, f = m[1, 0], m[1, 1], m[1, 2]
    g, h, i = m[2, 0], m[2, 1], m[2, 2]
    co00, co01, co02 = e * i - f * h, f * g - d * i, d * h - e * g
    det = a * co00 + b * co01 + c * co02
    adj = ca.vertcat(
        ca.horzcat(co00, c * h - b * i, b * f - c * e),
        ca.horzcat(co01, a * i - c * g, c * d - a * f),
        ca.horzcat(co02, b * g - a * h, a * e - b * d),
    )
    return adj / det


def vee_skew(m: ca.SX) -> ca.SX:
    """``vee`` of the skew-symmetric part of a 3×3 matrix, (3, 1)."""
    return 0.5 * ca.vertcat(m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1])


def skew(w: ca.SX) -> ca.SX:
    """``[w]×``, the cross-product matrix of a 3-vector."""
    return ca.vertcat(
        ca.horzcat(0, -w[2], w[1]), ca.horzcat(w[2], 0, -w[0]), ca.horzcat(-w[1], w[0], 0)
    )


@dataclass(frozen=True)
class LegTerms:
    """Body-frame kinematics at ``q_a`` (CasADi SX).

    ``foot[leg]`` FP_L,i (3, 1) [m]; ``jac[leg]`` J_leg,i (3, 3) [m/rad]; ``com`` X_ML (3, 1) [m];
    ``com_jac`` ∂X_ML/∂q_a (3, 12) [m/rad].
    """

    foot: dict[str, ca.SX]
    jac: dict[str, ca.SX]
    com: ca.SX
    com_jac: ca.SX


def leg_terms(q_a: ca.SX) -> LegTerms:
    """Every body-frame quantity the whole-body Jacobians are made of, at the SX vector ``q_a``."""
    foot = {leg: sympy_to_casadi(legs.foot_body(leg), legs.Q_A, q_a) for leg in model.LEGS}
    jac = {leg: sympy_to_casadi(legs.leg_jacobian(leg), legs.Q_A, q_a) for leg in model.LEGS}
    com = sympy_to_casadi(legs.com_body(), legs.Q_A, q_a)
    com_jac = sympy_to_casadi(legs.com_body_jacobian(), legs.Q_A, q_a)
    return LegTerms(foot, jac, com, com_jac)


def _leg_block(leg: str, block: ca.SX) -> ca.SX:
    """A (rows, 12) matrix holding ``block`` in ``leg``'s three columns, zeros elsewhere."""
    out = ca.SX(block.shape[0], model.N_JOINTS)
    s = model.leg_slice(leg)
    out[:, s.start : s.stop] = block
    return out


@dataclass(frozen=True)
class WholeBody:
    """The whole-body Jacobians of one stance set (CasADi SX, each (3, 12) unless stated).

    ``cob`` eq. 10; ``dR`` eq. 12, the 12 matrices ∂R_B/∂q_a,j (3, 3); ``angular`` eq. 12 as
    angular velocity; ``com`` eq. 14; ``swing`` eq. 16 (``None`` with four stance feet).
    """

    cob: ca.SX
    dR: list[ca.SX]
    angular: ca.SX
    com: ca.SX
    swing: ca.SX | None


def cob_jacobian(R_b: ca.SX, terms: LegTerms, stance: tuple[str, ...]) -> ca.SX:
    """Eq. 10: ``J_XB = (∂L/∂X_B)⁺ (∂L/∂FP_L)(∂FP_L/∂q_a)``, (3, 12) [m/rad].

    Row i of ``∂L/∂X_B`` is ``−(R_B FP_L,i)ᵀ / L_i`` (eq. 8–9: the leg length seen from the world);
    row i of ``(∂L/∂FP_L)(∂FP_L/∂q_a)`` is ``FP_L,iᵀ J_leg,i / L_i`` in leg i's columns.
    """
    rows_a, rows_b = [], []
    for leg in stance:
        fp = terms.foot[leg]
        length = ca.sqrt(ca.dot(fp, fp))  # eq. 8
        rows_a.append(-(R_b @ fp).T / length)
        rows_b.append(_leg_block(leg, fp.T @ terms.jac[leg] / length))
    A, B = ca.vertcat(*rows_a), ca.vertcat(*rows_b)
    if len(stance) == 3:
        return inv3(A) @ B  # square: the left inverse is the inverse
    return inv3(A.T @ A) @ (A.T @ B)


def right_pinv(F: ca.SX) -> ca.SX:
    """``FP_L,S⁺``: the inverse for three stance feet, ``Fᵀ (F Fᵀ)⁻¹`` for four (eq. 12)."""
    if F.shape[1] == 3:
        return inv3(F)  # square: the right inverse is the inverse (and better conditioned)
    return F.T @ inv3(F @ F.T)


def rotation_derivatives(
    R_b: ca.SX, terms: LegTerms, stance: tuple[str, ...], J_xb: ca.SX
) -> list[ca.SX]:
    """Eq. 11–12: ``∂R_B/∂q_a,j = −(J_XB[:, j] 1ᵀ + R_B ∂FP_L,S/∂q_a,j) FP_L,S⁺``, twelve (3, 3)."""
    F = ca.horzcat(*[terms.foot[leg] for leg in stance])  # FP_L,S, (3, |S|)
    F_pinv = right_pinv(F)  # (|S|, 3)
    ones = ca.SX.ones(1, len(stance))
    out = []
    for j in range(model.N_JOINTS):
        leg_j = model.LEGS[j // 3]
        dF = ca.SX(3, len(stance))
        if leg_j in stance:
            dF[:, stance.index(leg_j)] = terms.jac[leg_j][:, j % 3]
        out.append(-(J_xb[:, j] @ ones + R_b @ dF) @ F_pinv)
    return out


def rotation_derivative_times(
    R_b: ca.SX, terms: LegTerms, stance: tuple[str, ...], J_xb: ca.SX, v: ca.SX
) -> ca.SX:
    """The (3, 12) matrix whose column j is ``(∂R_B/∂q_a,j) v`` (eq. 12 applied to a vector).

    With ``u = FP_L,S⁺ v`` this is ``−(J_XB Σu + R_B [u_i J_leg,i]_i)``: the same product as
    ``rotation_derivatives(...)[j] @ v``, reassociated so that no 3×3 matrix per joint is formed.
    """
    F = ca.horzcat(*[terms.foot[leg] for leg in stance])
    u = right_pinv(F) @ v  # (|S|, 1)
    weighted = ca.SX(3, model.N_JOINTS)
    for k, leg in enumerate(stance):
        weighted += _leg_block(leg, terms.jac[leg] * u[k])
    return -(J_xb * ca.sum1(u) + R_b @ weighted)


def whole_body(R_b: ca.SX, terms: LegTerms, stance: tuple[str, ...]) -> WholeBody:
    """All whole-body Jacobians of ``stance`` at ``(R_b, q_a)``.

    eq. 14: ``J_XM = J_XB + R_B ∂X_ML/∂q_a + [(∂R_B/∂q_a,j) X_ML]_j``;
    eq. 16: ``J_XSW = J_XB + R_B J_leg,sw (swing columns) + [(∂R_B/∂q_a,j) X_SWL]_j``.
    """
    J_xb = cob_jacobian(R_b, terms, stance)
    dR = rotation_derivatives(R_b, terms, stance, J_xb)
    angular = ca.horzcat(*[vee_skew(dR[j] @ R_b.T) for j in range(model.N_JOINTS)])
    com = (
        J_xb + R_b @ terms.com_jac + rotation_derivative_times(R_b, terms, stance, J_xb, terms.com)
    )
    swing = None
    swing_legs = [leg for leg in model.LEGS if leg not in stance]
    if swing_legs:
        (leg,) = swing_legs
        fp = terms.foot[leg]
        swing = (
            J_xb
            + _leg_block(leg, R_b @ terms.jac[leg])
            + rotation_derivative_times(R_b, terms, stance, J_xb, fp)
        )
    return WholeBody(J_xb, dR, angular, com, swing)
