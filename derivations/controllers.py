"""One controller tick as one CasADi graph: eq. 2–3 (partial IK), eq. 17 (the hierarchy) and the
joint-limit task, exactly as ``docs/control_law.md`` defines them.

Every tick is a function of the measured state and the commands::

    (x_b, R_b, q_a, com_ref, swing_ref, R_ref, q_0, gains) -> (qd_a, com_world, swing_world)

built once per controller and stance set, so that the controller's hot path is one call into
generated code.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from derivations.wholebody import LegTerms, inv3, leg_terms, skew, vee_skew, whole_body
from wbj import model

CONTROLLERS: tuple[str, ...] = ("partial-ik", "centering", "hybrid")
N_GAINS = 9  # K_com, K_swing, K_rot, k_center, lam, sigma_sing, d_lim, k_lim, lam_lim


def singular_value_bound(jjt: ca.SX) -> ca.SX:
    """``4 det(M) / tr(M)²``, a lower bound on the smallest eigenvalue of ``M = J Jᵀ`` (3×3, ⪰ 0).

    With eigenvalues ``λ₁ ≤ λ₂ ≤ λ₃``: ``λ₂ λ₃ ≤ ((λ₂ + λ₃) / 2)² ≤ (tr M / 2)²``, so
    ``det M / (tr M / 2)² ≤ λ₁ = σ_min²``. Cheaper than the eigenvalue, smooth, and zero exactly
    at a singularity.
    """
    trace = jjt[0, 0] + jjt[1, 1] + jjt[2, 2]
    return 4 * ca.det(jjt) / trace**2


def damped_pinv(J: ca.SX, lam: ca.SX, sigma_sing: ca.SX) -> ca.SX:
    """Singularity-robust ``Jᵀ (J Jᵀ + l² I)⁻¹`` for a task Jacobian with three rows.

    ``l² = lam² max(0, 1 − s / sigma_sing²)`` with ``s = 4 det(J Jᵀ) / tr(J Jᵀ)² ≤ σ_min²``: exact
    away from singularities, damped and so bounded (‖J⁺‖ ≤ 1 / (2 l)) as ``J`` loses rank.
    """
    jjt = J @ J.T
    damping2 = lam**2 * ca.fmax(0, 1 - singular_value_bound(jjt) / sigma_sing**2)
    return J.T @ inv3(jjt + damping2 * ca.SX.eye(3))


@dataclass(frozen=True)
class TickInputs:
    """The symbolic inputs of one tick (see ``docs/control_law.md`` for units)."""

    x_b: ca.SX
    R_b: ca.SX
    q_a: ca.SX
    com_ref: ca.SX
    swing_ref: ca.SX
    R_ref: ca.SX
    q_0: ca.SX
    gains: ca.SX

    @staticmethod
    def symbols() -> TickInputs:
        return TickInputs(
            ca.SX.sym("x_b", 3),
            ca.SX.sym("R_b", 3, 3),
            ca.SX.sym("q_a", 12),
            ca.SX.sym("com_ref", 6),
            ca.SX.sym("swing_ref", 6),
            ca.SX.sym("R_ref", 3, 3),
            ca.SX.sym("q_0", 12),
            ca.SX.sym("gains", N_GAINS),
        )

    def as_list(self) -> list[ca.SX]:
        return [
            self.x_b, self.R_b, self.q_a, self.com_ref, self.swing_ref, self.R_ref, self.q_0,
            self.gains,
        ]  # fmt: skip


TICK_INPUT_NAMES = ("x_b", "R_b", "q_a", "com_ref", "swing_ref", "R_ref", "q_0", "gains")
TICK_OUTPUT_NAMES = ("qd_a", "com_world", "swing_world", "checksum")


def partial_ik(
    inp: TickInputs, terms: LegTerms, stance: tuple[str, ...], v_com: ca.SX, v_sw: ca.SX
) -> ca.SX:
    """Eq. 2–3: each leg as its own arm, the body commanded at the COM velocity, (12, 1)."""
    K_rot, lam, sigma_sing = inp.gains[2], inp.gains[4], inp.gains[5]
    omega = K_rot * vee_skew(inp.R_ref @ inp.R_b.T)
    qd = []
    for leg in model.LEGS:
        fp = terms.foot[leg]
        foot_world_velocity = ca.SX.zeros(3) if leg in stance else v_sw
        fp_dot_body = inp.R_b.T @ (foot_world_velocity - v_com - skew(omega) @ (inp.R_b @ fp))
        qd.append(damped_pinv(terms.jac[leg], lam, sigma_sing) @ fp_dot_body)
    return ca.vertcat(*qd)


def joint_limit_task(q_a: ca.SX, qd_task: ca.SX, gains: ca.SX) -> ca.SX:
    """The joint-limit task at the highest priority, in the paper's form of eq. 7 (12, 1)."""
    d_lim, k_lim, lam_lim = gains[6], gains[7], gains[8]
    out = []
    for j in range(model.N_JOINTS):
        lo, hi = float(model.JOINT_LOWER[j]), float(model.JOINT_UPPER[j])
        to_hi, to_lo = hi - q_a[j], q_a[j] - lo
        activation = ca.fmin(ca.fmax(1 - ca.fmin(to_hi, to_lo) / d_lim, 0), 1)
        v_back = ca.if_else(
            to_hi <= to_lo, k_lim * (hi - d_lim - q_a[j]), k_lim * (lo + d_lim - q_a[j])
        )
        w = activation**2 / (activation**2 + lam_lim**2)
        out.append(w * v_back + (1 - w) * qd_task[j])
    return ca.vertcat(*out)


def tick(controller: str, stance: tuple[str, ...]) -> ca.Function:
    """The tick of ``controller`` for ``stance`` as one CasADi function."""
    if controller not in CONTROLLERS:
        raise ValueError(f"unknown controller {controller!r}; choose one of {CONTROLLERS}")
    inp = TickInputs.symbols()
    g = inp.gains
    K_com, K_swing, k_center, lam, sigma_sing = g[0], g[1], g[3], g[4], g[5]
    terms = leg_terms(inp.q_a)
    wb = whole_body(inp.R_b, terms, stance)

    com_world = inp.x_b + inp.R_b @ terms.com
    v_com = inp.com_ref[3:6] + K_com * (inp.com_ref[0:3] - com_world)
    swing_legs = [leg for leg in model.LEGS if leg not in stance]
    if swing_legs:
        swing_world = inp.x_b + inp.R_b @ terms.foot[swing_legs[0]]
        v_sw = inp.swing_ref[3:6] + K_swing * (inp.swing_ref[0:3] - swing_world)
    else:
        swing_world = ca.SX.zeros(3)
        v_sw = ca.SX.zeros(3)

    q_pik = partial_ik(inp, terms, stance, v_com, v_sw)
    if controller == "partial-ik":
        qd_task = q_pik
    else:
        q_ref = q_pik if controller == "hybrid" else -k_center * (inp.q_a - inp.q_0)
        # eq. 17, written as q' = q_ref + J⁺ (x' − J q_ref), which equals
        # J⁺ x' + (I − J⁺ J) q_ref and costs fewer operations.
        q_1 = q_ref
        if wb.swing is not None:
            q_1 = q_ref + damped_pinv(wb.swing, lam, sigma_sing) @ (v_sw - wb.swing @ q_ref)
        qd_task = q_1 + damped_pinv(wb.com, lam, sigma_sing) @ (v_com - wb.com @ q_1)
    qd_a = joint_limit_task(inp.q_a, qd_task, g)
    # Finite exactly when every input and output is: one number for the caller to check.
    checksum = ca.sum1(qd_a) + sum(ca.sum1(ca.vec(x)) for x in inp.as_list())
    name = function_name("tick_" + controller.replace("-", "_"), stance)
    return ca.Function(
        name,
        inp.as_list(),
        ca.cse([qd_a, com_world, swing_world, checksum]),
        list(TICK_INPUT_NAMES),
        list(TICK_OUTPUT_NAMES),
    )


def function_name(prefix: str, stance: tuple[str, ...]) -> str:
    """``prefix`` plus the stance set, e.g. ``jacobians_FL_BL_BR``."""
    return prefix + "_" + "_".join(stance)
