"""Run a case with a controller on the simulated LittleDog: :func:`simulate`.

Per control period (``SimConfig.dt``, 1 ms): read the measured state, run the controller's tick,
integrate its joint velocity into the servo position command (``q_cmd += q'_a dt``) and send
``(q_cmd, q'_a)`` to the servos (by default PyBullet's position servo, which drives
``q' → q'_cmd + ω (q_cmd − q)``; :class:`~wbj.sim.config.SimConfig`). The command is clipped to
the joint limits and kept within :meth:`~wbj.sim.config.SimConfig.command_window` of the measured
angle (anti-windup: a command further ahead only saturates the servo and unwinds later as a
burst). With ``Protocol.reanchor`` (the default) the stance legs' command is then re-anchored to
the measured stance feet (:func:`reanchored_command`): integrated open loop, ``q_cmd`` would drift
off the stance constraint, and the rigid servos would push against the anchored feet. Before a
case starts the robot is prepared by the same :class:`~wbj.protocol.Protocol` for every
controller.
"""

from __future__ import annotations

import ctypes
import math
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from wbj import kinematics, native, validation
from wbj.cases import Case, time_scaled
from wbj.codegen_runtime import FastFunction
from wbj.compiled_loop import compiled_loop
from wbj.controllers import DEFAULT_GAINS, ControllerGains, Tick, make_tick
from wbj.controllers.hqp import HqpTick
from wbj.controllers.tick import controller_name
from wbj.metrics.falls import MAX_TILT, MIN_BODY_HEIGHT
from wbj.model import LEGS, N_JOINTS
from wbj.protocol import DEFAULT_PROTOCOL, Protocol, minimum_jerk, replica_offset
from wbj.results import SimResult
from wbj.sim import World, make_world
from wbj.sim.config import DEFAULT_CONFIG, SimConfig
from wbj.sim.state import MeasuredState

if TYPE_CHECKING:
    from wbj.robots import Robot
    from wbj.sim.robot_model import SimRobot

_COS_MAX_TILT = math.cos(MAX_TILT)
_ZERO6 = np.zeros(6)


class Run(NamedTuple):
    """A simulated run: the result and any snapshots rendered on the way."""

    result: SimResult
    snapshots: dict[float, np.ndarray]  # case time [s] -> (H, W, 3) uint8 image
    start_state: MeasuredState  # the measured state when the case's trajectory began


def world_tick(world: World, controller: str, stance: Sequence[str],
               gains: ControllerGains = DEFAULT_GAINS, **refs) -> Tick:  # fmt: skip
    """:func:`wbj.controllers.make_tick` for ``world``: the tick gets the world's control period
    and, for the position servo, its bandwidth (``hqp``'s bounds use them). ``refs``: ``R_ref``,
    ``q_0``, ``cob_offset``."""
    cfg = world.config
    omega = cfg.servo_bandwidth if cfg.servo == "position" else 0.0
    robot = world.sim_robot.robot
    if robot is None:
        return make_tick(controller, stance, gains, dt=cfg.dt, servo_bandwidth=omega, **refs)
    if controller == "hqp" and "v_max" not in refs:  # the robot's limits, placeholders replaced
        refs["v_max"] = world.sim_robot.scales.velocity_limit
    return make_tick(controller, stance, robot_gains(gains, robot), dt=cfg.dt,
                     servo_bandwidth=omega, robot=robot, **refs)  # fmt: skip


def robot_gains(gains: ControllerGains, robot: Robot | None) -> ControllerGains:
    """``gains`` (LittleDog's) scaled to ``robot`` by the similarity rule
    (:mod:`wbj.robots.scales`): the rates ``K_com``, ``K_swing``, ``K_rot``, ``k_center``,
    ``k_lim`` [1/s] ``/ t``; the damping ``lam`` and ``sigma_sing`` [m/rad] ``· l``; the
    joint-limit zone ``d_lim`` [rad] and ``lam_lim`` [-] unchanged. ``None``: ``gains``."""
    if robot is None:
        return gains
    from wbj.robots.scales import ratios

    r = ratios(robot)
    return replace(
        gains, K_com=gains.K_com / r.time, K_swing=gains.K_swing / r.time,
        K_rot=gains.K_rot / r.time, k_center=gains.k_center / r.time,
        k_lim=gains.k_lim / r.time, lam=gains.lam * r.length,
        sigma_sing=gains.sigma_sing * r.length,
    )  # fmt: skip


def robot_protocol(protocol: Protocol, robot: Robot | None) -> Protocol:
    """``protocol``'s durations (settle, shift, lift, holds, stop after a fall) scaled to
    ``robot`` (``· t``, :mod:`wbj.robots.scales`); ``None``: ``protocol``."""
    if robot is None:
        return protocol
    from wbj.robots.scales import ratios

    t = ratios(robot).time
    return replace(
        protocol, settle_time=protocol.settle_time * t, shift_time=protocol.shift_time * t,
        shift_hold=protocol.shift_hold * t, lift_time=protocol.lift_time * t,
        lift_hold=protocol.lift_hold * t, stop_after_fall=protocol.stop_after_fall * t,
    )  # fmt: skip


def _points(world: World) -> Callable:
    """``world_points(x_b, R_b, q_a)`` of the world's robot (LittleDog: :mod:`wbj.kinematics`)."""
    robot = world.sim_robot.robot
    return kinematics.world_points if robot is None else robot.kinematics.world_points


_robot_kinematics: dict[str, FastFunction] = {}


def _kinematics_of(sim: SimRobot) -> FastFunction | None:
    """The generated kinematics function of the robot (its model hash keys a cache); ``None``
    for LittleDog (the committed ``kinematics``)."""
    robot = sim.robot
    if robot is None:
        return None
    f = _robot_kinematics.get(robot.model_hash)
    if f is None:
        from wbj.robots import code
        from wbj.robots.kinematics import kinematics_function

        built = code.function(robot, "kinematics", f"kinematics_{robot.identifier}",
                              lambda: kinematics_function(robot))  # fmt: skip
        f = _robot_kinematics[robot.model_hash] = FastFunction(built.name(), built=built)
    return f


_KABSCH_MAX_STEPS = 8
_KABSCH_STEP_TOL = 1e-5  # [rad] a Newton step this small leaves an error ~ its cube (< 1e-14)
_SMALL_ANGLE = 1e-4  # [rad] below it exp([w]) takes its series (error < angle^4 / 120)


def _kabsch_rotation(h: list[float], start: list[float] | None = None) -> list[float] | None:
    """The rotation ``R`` (row-major 9 floats) maximising ``tr(R H)`` over SO(3), ``H`` the
    row-major cross-covariance ``Σ s_i t_iᵀ`` of the centred source and target points: their
    Kabsch rotation ``V diag(1, 1, det(V Uᵀ)) Uᵀ`` (``H = U S Vᵀ``) when unique, in plain floats.

    Newton's method on SO(3) from ``R = start`` (default ``I``; the drive starts from the last
    period's rotation): with ``B = R H``, the gradient of ``tr(exp([ω]) B)``
    at ``ω = 0`` is ``g = (B₂₃ − B₃₂, B₃₁ − B₁₃, B₁₂ − B₂₁)`` and its Hessian ``−K``,
    ``K = tr(B) I − (B + Bᵀ)/2``; the step is ``ω = K⁻¹ g``, ``R ← exp([ω]) R``. The third
    derivative ``tr([ω]³ B)/6 = −|ω|² g·ω/6`` vanishes at the maximum (``B`` symmetric there), so
    the iteration converges cubically: it stops after a step below :data:`_KABSCH_STEP_TOL`, the
    error left of the order of its cube (a period's drive, started from the last period's
    rotation, ~2e-6 rad away: one step). ``R`` is the global
    maximum when ``g = 0`` and ``K`` is positive definite (``tr(R H)`` has no other local maxima
    on SO(3)), the rotation of the SVD form. Returns ``None`` when that is not certified within
    :data:`_KABSCH_MAX_STEPS` steps (far rotations, degenerate ``H``): use the SVD form.
    """
    h00, h01, h02, h10, h11, h12, h20, h21, h22 = h
    if start is None:
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
        b00, b01, b02, b10, b11, b12, b20, b21, b22 = h
    else:
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = start
        b00, b01, b02 = (r00 * h00 + r01 * h10 + r02 * h20, r00 * h01 + r01 * h11 + r02 * h21,
                         r00 * h02 + r01 * h12 + r02 * h22)  # fmt: skip
        b10, b11, b12 = (r10 * h00 + r11 * h10 + r12 * h20, r10 * h01 + r11 * h11 + r12 * h21,
                         r10 * h02 + r11 * h12 + r12 * h22)  # fmt: skip
        b20, b21, b22 = (r20 * h00 + r21 * h10 + r22 * h20, r20 * h01 + r21 * h11 + r22 * h21,
                         r20 * h02 + r21 * h12 + r22 * h22)  # fmt: skip
    for _ in range(_KABSCH_MAX_STEPS):
        g0, g1, g2 = b12 - b21, b20 - b02, b01 - b10
        tr = b00 + b11 + b22
        k00, k11, k22 = tr - b00, tr - b11, tr - b22
        k01, k02, k12 = -0.5 * (b01 + b10), -0.5 * (b02 + b20), -0.5 * (b12 + b21)
        c00 = k11 * k22 - k12 * k12  # cofactors of the symmetric K
        c01 = k02 * k12 - k01 * k22
        c02 = k01 * k12 - k02 * k11
        det = k00 * c00 + k01 * c01 + k02 * c02
        if not (k00 > 0.0 and k00 * k11 - k01 * k01 > 0.0 and det > 0.0):
            return None  # K not positive definite: not near the maximum
        c11 = k00 * k22 - k02 * k02
        c12 = k01 * k02 - k00 * k12
        c22 = k00 * k11 - k01 * k01
        w0 = (c00 * g0 + c01 * g1 + c02 * g2) / det
        w1 = (c01 * g0 + c11 * g1 + c12 * g2) / det
        w2 = (c02 * g0 + c12 * g1 + c22 * g2) / det
        theta2 = w0 * w0 + w1 * w1 + w2 * w2
        if theta2 < _SMALL_ANGLE * _SMALL_ANGLE:
            a, b = 1.0 - theta2 / 6.0, 0.5 - theta2 / 24.0
        else:
            theta = math.sqrt(theta2)
            a, b = math.sin(theta) / theta, (1.0 - math.cos(theta)) / theta2
        # exp([w]) = I + a [w] + b [w]^2, [w]^2 = w w^T - |w|^2 I
        e00, e11, e22 = 1.0 + b * (w0 * w0 - theta2), 1.0 + b * (w1 * w1 - theta2), \
            1.0 + b * (w2 * w2 - theta2)  # fmt: skip
        bw01, bw02, bw12 = b * w0 * w1, b * w0 * w2, b * w1 * w2
        e01, e10 = bw01 - a * w2, bw01 + a * w2
        e02, e20 = bw02 + a * w1, bw02 - a * w1
        e12, e21 = bw12 - a * w0, bw12 + a * w0
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = (
            e00 * r00 + e01 * r10 + e02 * r20, e00 * r01 + e01 * r11 + e02 * r21,
            e00 * r02 + e01 * r12 + e02 * r22, e10 * r00 + e11 * r10 + e12 * r20,
            e10 * r01 + e11 * r11 + e12 * r21, e10 * r02 + e11 * r12 + e12 * r22,
            e20 * r00 + e21 * r10 + e22 * r20, e20 * r01 + e21 * r11 + e22 * r21,
            e20 * r02 + e21 * r12 + e22 * r22,
        )  # fmt: skip
        if theta2 < _KABSCH_STEP_TOL * _KABSCH_STEP_TOL:
            return [r00, r01, r02, r10, r11, r12, r20, r21, r22]
        b00, b01, b02 = (r00 * h00 + r01 * h10 + r02 * h20, r00 * h01 + r01 * h11 + r02 * h21,
                         r00 * h02 + r01 * h12 + r02 * h22)  # fmt: skip
        b10, b11, b12 = (r10 * h00 + r11 * h10 + r12 * h20, r10 * h01 + r11 * h11 + r12 * h21,
                         r10 * h02 + r11 * h12 + r12 * h22)  # fmt: skip
        b20, b21, b22 = (r20 * h00 + r21 * h10 + r22 * h20, r20 * h01 + r21 * h11 + r22 * h21,
                         r20 * h02 + r21 * h12 + r22 * h22)  # fmt: skip
    return None


def _svd_rotation(h: list[float]) -> list[float]:
    """The Kabsch rotation of the row-major cross-covariance ``h`` by the SVD (the fallback of
    :func:`_kabsch_rotation`): ``V diag(1, 1, det(V Uᵀ)) Uᵀ``, row-major 9 floats."""
    u, _, vt = np.linalg.svd(np.reshape(h, (3, 3)))
    d = np.sign(np.linalg.det(vt.T @ u.T))
    return (vt.T @ np.diag([1.0, 1.0, d]) @ u.T).ravel().tolist()


_kinematics: FastFunction | None = None


def _littledog_kinematics() -> FastFunction:
    """LittleDog's generated kinematics function (one per process)."""
    global _kinematics
    if _kinematics is None:
        _kinematics = FastFunction("kinematics")
    return _kinematics


class _Reanchored(NamedTuple):
    """What :func:`_reanchored` computed, in floats."""

    q_cmd: list[float]  # (12) [rad] the re-anchored command
    residual: list[list[float]]  # (4, 3) [m] per leg, body axes (Anchoring.residual)
    rotation: list[float]  # the fit's rotation, row-major 9 floats


def _reanchored(
    q_cmd: np.ndarray, x_b: list[float], R_b: list[float], stance_idx: Sequence[int],
    anchors: list[list[float]], start: list[float] | None = None,
    kin: FastFunction | None = None,
) -> _Reanchored:  # fmt: skip
    """:func:`reanchored_command` in plain floats. ``R_b`` row-major 9 floats, ``anchors``
    four rows, ``q_cmd`` finite; ``start``: where the fit's rotation search starts
    (:func:`_kabsch_rotation`); ``kin``: the robot's kinematics function (its outputs laid out
    as LittleDog's; ``None``: LittleDog's)."""
    if kin is None:
        kin = _littledog_kinematics()
    kin.inputs[0][:] = q_cmd
    kin()
    feet = kin.outputs[0].tolist()  # FP_L, rows of (4, 3)
    jac = kin.outputs[2].tolist()  # J_leg,i column-major, leg after leg (eq. 3)
    R00, R01, R02, R10, R11, R12, R20, R21, R22 = R_b
    x0, x1, x2 = x_b
    k = len(stance_idx)
    src, tgt = [], []  # the anchors in the measured body frame R_bᵀ (p − x_b); the feet of q_cmd
    cs0 = cs1 = cs2 = ct0 = ct1 = ct2 = 0.0
    for i in stance_idx:
        p0, p1, p2 = anchors[i]
        p0, p1, p2 = p0 - x0, p1 - x1, p2 - x2
        a0 = R00 * p0 + R10 * p1 + R20 * p2
        a1 = R01 * p0 + R11 * p1 + R21 * p2
        a2 = R02 * p0 + R12 * p1 + R22 * p2
        f0, f1, f2 = feet[3 * i : 3 * i + 3]
        src.append((a0, a1, a2))
        tgt.append((f0, f1, f2))
        cs0, cs1, cs2, ct0, ct1, ct2 = cs0 + a0, cs1 + a1, cs2 + a2, ct0 + f0, ct1 + f1, ct2 + f2
    cs0, cs1, cs2, ct0, ct1, ct2 = cs0 / k, cs1 / k, cs2 / k, ct0 / k, ct1 / k, ct2 / k
    centred = []  # both point sets about their centroids
    h00 = h01 = h02 = h10 = h11 = h12 = h20 = h21 = h22 = 0.0  # Σ s tᵀ
    for (a0, a1, a2), (f0, f1, f2) in zip(src, tgt, strict=True):
        a0, a1, a2, f0, f1, f2 = a0 - cs0, a1 - cs1, a2 - cs2, f0 - ct0, f1 - ct1, f2 - ct2
        centred.append((a0, a1, a2, f0, f1, f2))
        h00, h01, h02 = h00 + a0 * f0, h01 + a0 * f1, h02 + a0 * f2
        h10, h11, h12 = h10 + a1 * f0, h11 + a1 * f1, h12 + a1 * f2
        h20, h21, h22 = h20 + a2 * f0, h21 + a2 * f1, h22 + a2 * f2
    h = [h00, h01, h02, h10, h11, h12, h20, h21, h22]
    rot = _kabsch_rotation(h, start) or _svd_rotation(h)
    q0, q1, q2, q3, q4, q5, q6, q7, q8 = rot
    # the world-horizontal part of a body-axes vector: R_bᵀ diag(1, 1, 0) R_b, symmetric
    P00, P11, P22 = R00 * R00 + R10 * R10, R01 * R01 + R11 * R11, R02 * R02 + R12 * R12
    P01, P02, P12 = R00 * R01 + R10 * R11, R00 * R02 + R10 * R12, R01 * R02 + R11 * R12
    out = q_cmd.tolist()
    residual = [[0.0, 0.0, 0.0] for _ in range(4)]
    for i, (a0, a1, a2, f0, f1, f2) in zip(stance_idx, centred, strict=True):
        # the command's foot minus the fitted anchor (body axes), its world-horizontal part r
        d0 = f0 - (q0 * a0 + q1 * a1 + q2 * a2)
        d1 = f1 - (q3 * a0 + q4 * a1 + q5 * a2)
        d2 = f2 - (q6 * a0 + q7 * a1 + q8 * a2)
        r0 = P00 * d0 + P01 * d1 + P02 * d2
        r1 = P01 * d0 + P11 * d1 + P12 * d2
        r2 = P02 * d0 + P12 * d1 + P22 * d2
        residual[i] = [r0, r1, r2]
        # delta = J_leg,i^-1 r (adjugate over determinant); J[a][b] = jac[9 i + 3 b + a]
        j00, j10, j20, j01, j11, j21, j02, j12, j22 = jac[9 * i : 9 * i + 9]
        c00, c01, c02 = j11 * j22 - j12 * j21, j02 * j21 - j01 * j22, j01 * j12 - j02 * j11
        c10, c11, c12 = j12 * j20 - j10 * j22, j00 * j22 - j02 * j20, j02 * j10 - j00 * j12
        c20, c21, c22 = j10 * j21 - j11 * j20, j01 * j20 - j00 * j21, j00 * j11 - j01 * j10
        det = j00 * c00 + j01 * c10 + j02 * c20
        if det == 0.0:
            raise ValueError(f"leg {LEGS[i]}'s Jacobian at the servo command is singular")
        out[3 * i] -= (c00 * r0 + c01 * r1 + c02 * r2) / det
        out[3 * i + 1] -= (c10 * r0 + c11 * r1 + c12 * r2) / det
        out[3 * i + 2] -= (c20 * r0 + c21 * r1 + c22 * r2) / det
    return _Reanchored(out, residual, rot)


ANCHOR_FORCE = 2.0  # [N]
"""A stance foot's anchor (:func:`reanchored_command`) follows the measured foot while the foot
carries at least this normal force, and stays where it was while the foot carries less: 30 % of
a foot's standing load (6.74 N). Measured on case 1: unloading feet begin to slide below ~1 N, and
an anchor that followed them there dragged the command after the sliding foot."""


class Anchoring(NamedTuple):
    """What :func:`reanchored_command` did: the command and the residual it removed."""

    q_cmd: np.ndarray  # (12,) [rad] the re-anchored command
    residual: np.ndarray  # (4, 3) [m] per leg, body axes: command's feet minus the fitted measured


def reanchored_command(
    q_cmd: np.ndarray, state: MeasuredState, stance_idx: Sequence[int], anchors: np.ndarray
) -> Anchoring:
    """The servo command with its stance legs moved so that the feet it implies have the shape of
    the stance feet's anchors (position-level contact consistency).

    ``anchors`` (4, 3) [m] are the world positions of the stance feet: measured while a foot is
    loaded (:data:`ANCHOR_FORCE`), held while it is not (:class:`Drive`). The stance feet
    implied by ``q_cmd`` (body frame, :func:`wbj.kinematics.feet_body`) are compared with the
    anchors in the measured body frame (``R_bᵀ (anchor − x_b)``) after the rigid motion that
    fits the anchors onto the commanded feet best in least squares (Kabsch: the rotation from the
    SVD of the cross-covariance, no reflection; :func:`_kabsch_rotation`): what the fit leaves is a
    change of the feet's shape, which anchored feet cannot follow and rigid servos turn into an
    internal squeeze. Its horizontal part (world axes; vertical differences are the ground
    springs' own compression) is removed leg by leg, ``δq_i = −J_leg,i⁻¹ r_i`` (eq. 3's Jacobian
    at ``q_cmd``). A rigid offset of the command (the body's motion still to come) is kept.

    Computed in plain floats (a few µs; numpy's per-call overhead on 3×3 arrays was ~10× that):
    tests/test_reanchor.py holds the numpy form and checks the two agree to 1e-12.

    Raises:
        ValueError: ``q_cmd`` (12,) or ``anchors`` (4, 3) of the wrong shape or not finite, or a
            stance leg's Jacobian singular at ``q_cmd``.
    """
    q = validation.as_array(q_cmd, (N_JOINTS,), "q_cmd")
    p = validation.as_array(anchors, (4, 3), "anchors")
    out = _reanchored(q, state.x_b.tolist(), state.R_b.ravel().tolist(), tuple(stance_idx),
                      p.tolist())  # fmt: skip
    return Anchoring(np.array(out.q_cmd), np.array(out.residual))


class Drive:
    """Sends a tick's joint velocities to the servos as an integrated position command:
    ``q_cmd += q'_a dt``, clipped to the joint limits and (``anti_windup``) to within
    :meth:`~wbj.sim.config.SimConfig.command_window` of the measured angle; with ``reanchor``,
    the stance legs' command is re-anchored to the measured stance feet each period
    (:func:`reanchored_command`).

    The command's arithmetic runs compiled where it can (``wbj/native/drive.c``,
    :mod:`wbj.native`), bitwise the same as the Python form here (:meth:`_command_python`),
    which runs where it cannot (no compiler, the pure backend, ``WBJ_NATIVE=0``)."""

    def __init__(self, world: World, q_cmd: np.ndarray, anti_windup: bool = True,
                 reanchor: bool = True) -> None:  # fmt: skip
        self.world = world
        self._q_cmd = np.array(q_cmd, dtype=float)
        self.dt = world.config.dt
        # [rad] how far the command may run ahead of the measured angle (SimConfig)
        sim = world.sim_robot
        if sim.robot is None or world.config.servo == "pd":
            self.max_error = world.config.command_window()
        else:  # the robot's own velocity limits (SimConfig.command_window has LittleDog's)
            self.max_error = sim.scales.velocity_limit / world.config.servo_bandwidth
        self._lower, self._upper = sim.scales.joint_lower, sim.scales.joint_upper
        self._anchor_force = sim.scales.anchor_force  # [N] ANCHOR_FORCE, scaled
        self._kin = _kinematics_of(sim)
        self.anti_windup = anti_windup
        self.reanchor = reanchor
        # the stance and its feet's anchors, four [x, y, z] rows [m], world
        self._anchors: tuple[tuple[int, ...], list[list[float]]] | None = None
        self._rotation: list[float] | None = None  # the last period's fit rotation, row-major
        self._native = native.drive()
        if self._native is not None:
            self._native_setup()

    _NATIVE_ONLY = ("_native", "_kin", "_kin_native", "_io_table", "_io", "_d", "_n", "_qd",
                    "_q_a", "_x_b", "_R_b", "_feet", "_fz", "_native_stance")  # fmt: skip

    def __getstate__(self) -> dict:
        """A copy's state (``copy.deepcopy`` of a prepared drive, the claim map's shared
        preparation): the compiled form's pointers and kinematics function are not copied but
        rebuilt on the copy's own arrays, with the drive's memory (anchors, fit rotation,
        stance) carried over."""
        state = {k: v for k, v in self.__dict__.items() if k not in self._NATIVE_ONLY}
        if self._native is not None:
            state["_native_memory"] = (self._d.copy(), self._n.copy(), self._native_stance)
        return state

    def __setstate__(self, state: dict) -> None:
        memory = state.pop("_native_memory", None)
        self.__dict__.update(state)
        self._kin = _kinematics_of(self.world.sim_robot)
        self._native = native.drive() if memory is not None else None
        if self._native is not None:
            self._native_setup()
            self._d[:], self._n[:], self._native_stance = memory
        elif memory is not None and memory[2] is not None:  # the memory in the Python form's
            d, n, stance = memory
            lay = native.DRIVE
            if not n[lay.latch]:
                self._anchors = (stance, d[lay.anchors : lay.anchors + 12].reshape(4, 3).tolist())
                rotation = d[lay.rotation : lay.rotation + 9].tolist()
                self._rotation = rotation if n[lay.has_rotation] else None

    @property
    def q_cmd(self) -> np.ndarray:
        """(12,) [rad] the servo position command last sent (written in place each period)."""
        return self._q_cmd

    @q_cmd.setter
    def q_cmd(self, value: np.ndarray) -> None:
        self._q_cmd[:] = validation.as_array(value, (N_JOINTS,), "q_cmd")

    def _native_setup(self) -> None:
        """The compiled command's blocks (:data:`wbj.native.DRIVE`) and its pointer table."""
        lay = native.DRIVE
        d = self._d = np.zeros(lay.d_size)
        n = self._n = np.zeros(lay.n_size, dtype=np.int64)
        d[lay.max_error : lay.max_error + N_JOINTS] = self.max_error
        d[lay.lower : lay.lower + N_JOINTS] = self._lower
        d[lay.upper : lay.upper + N_JOINTS] = self._upper
        d[lay.dt] = self.dt
        d[lay.anchor_force] = self._anchor_force
        n[lay.anti_windup] = self.anti_windup
        n[lay.reanchor] = self.reanchor
        self._qd = np.zeros(N_JOINTS)
        self._q_a = d[lay.q_a : lay.q_a + N_JOINTS]
        self._x_b = d[lay.x_b : lay.x_b + 3]
        self._R_b = d[lay.r_b : lay.r_b + 9].reshape(3, 3)
        self._feet = d[lay.feet : lay.feet + 12].reshape(4, 3)
        self._fz = d[lay.fz : lay.fz + 4]
        kin = self._kin or _littledog_kinematics()
        self._kin_native = kin
        slots = {lay.io_d: d, lay.io_n: n, lay.io_q_cmd: self._q_cmd, lay.io_qd: self._qd,
                 lay.io_kin_q: kin.inputs[0], lay.io_kin_feet: kin.outputs[0],
                 lay.io_kin_jac: kin.outputs[2]}  # fmt: skip
        self._io_table = (ctypes.c_void_p * lay.io_size)(
            *(slots[i].ctypes.data for i in range(lay.io_size))
        )
        self._io = ctypes.addressof(self._io_table)
        self._native_stance: tuple[int, ...] | None = None

    def step(self, tick: Tick, state: MeasuredState, com_ref, swing_ref):
        if isinstance(tick, HqpTick):
            tick.set_servo_command(self._q_cmd)
        out = tick(state.x_b, state.R_b, state.q_a, com_ref, swing_ref)
        if self._native is None:
            self._command_python(tick, state, out.qd_a)
        else:
            self._command_native(tick, state, out.qd_a)
        self.world.step(self._q_cmd, out.qd_a)
        return out

    def _command_native(self, tick: Tick, state: MeasuredState, qd_a: np.ndarray) -> None:
        """:meth:`_command_python` by ``wbj/native/drive.c``, bitwise the same."""
        self._qd[:] = qd_a
        self._q_a[:] = state.q_a
        if self.reanchor:
            stance = tick.stance_indices
            if stance != self._native_stance:  # a new stance: the anchors latch
                lay, n = native.DRIVE, self._n
                n[lay.k] = len(stance)
                n[lay.stance : lay.stance + len(stance)] = stance
                n[lay.latch] = 1
                self._native_stance = stance
            self._x_b[:] = state.x_b
            self._R_b[:] = state.R_b
            self._feet[:] = state.foot_world
            self._fz[:] = state.contact_force[:, 2]
        if self._native.command(self._io):
            self._kin_native()
            if self._native.reanchor(self._io):
                self._reanchor_python()

    def _reanchor_python(self) -> None:
        """The re-anchoring the compiled form left to Python (the SVD fallback of the fit, or
        the singular leg's error), from the compiled form's blocks, as :meth:`_command_python`
        does it."""
        lay, d, n = native.DRIVE, self._d, self._n
        q_next = d[lay.q_next : lay.q_next + N_JOINTS].copy()
        start = d[lay.rotation : lay.rotation + 9].tolist() if n[lay.has_rotation] else None
        anchors = d[lay.anchors : lay.anchors + 12].reshape(4, 3).tolist()
        done = _reanchored(q_next, self._x_b.tolist(), self._R_b.ravel().tolist(),
                           self._native_stance, anchors, start, self._kin)  # fmt: skip
        q_next[:] = done.q_cmd
        d[lay.rotation : lay.rotation + 9] = done.rotation
        n[lay.has_rotation] = 1
        np.minimum(np.maximum(q_next, self._lower, out=q_next), self._upper, out=self._q_cmd)

    def _command_python(self, tick: Tick, state: MeasuredState, qd_a: np.ndarray) -> None:
        """The period's command in Python: integrate ``qd_a``, clip to the window, re-anchor,
        clip to the limits, into :attr:`q_cmd`."""
        q_next = self._q_cmd + qd_a * self.dt
        if self.anti_windup:  # clip to the window (the ufuncs: numpy's clip wrapper costs ~3 us)
            np.maximum(q_next, state.q_a - self.max_error, out=q_next)
            np.minimum(q_next, state.q_a + self.max_error, out=q_next)
        if self.reanchor:
            stance = tick.stance_indices
            feet = state.foot_world.tolist()
            if self._anchors is None or self._anchors[0] != stance:  # a new stance: latch
                self._anchors = (stance, feet)
                self._rotation = None
            anchors = self._anchors[1]
            anchor_force = self._anchor_force
            for i, force in enumerate(state.contact_force.tolist()):
                if force[2] >= anchor_force:  # a loaded foot: its anchor follows it
                    anchors[i] = feet[i]
            done = _reanchored(q_next, state.x_b.tolist(), state.R_b.ravel().tolist(), stance,
                               anchors, self._rotation, self._kin)  # fmt: skip
            q_next[:] = done.q_cmd
            self._rotation = done.rotation  # the next period's fit starts from it
        np.minimum(np.maximum(q_next, self._lower, out=q_next), self._upper, out=self._q_cmd)


def _blend(start: np.ndarray, goal: np.ndarray, t: float, duration: float) -> np.ndarray:
    """(6,) position and velocity of a minimum-jerk move from ``start`` to ``goal``."""
    b, db = minimum_jerk(t / duration)
    return np.concatenate([start + b * (goal - start), db / duration * (goal - start)])


def _hold(point: np.ndarray) -> np.ndarray:
    return np.concatenate([point, np.zeros(3)])


def prepare(world: World, case: Case, protocol: Protocol, gains: ControllerGains) -> Drive:
    """Settle, shift the COM over the support triangle and lift the swing foot (three feet).

    Returns the servo drive with its current command, the robot ready for the case at t = 0.
    """
    dt = world.config.dt
    q_nominal = world.sim_robot.q_nominal
    if protocol.replica:  # a replica starts from joint angles moved by ~1e-9 rad (issue 26)
        world.reset(q_nominal + replica_offset(protocol.replica, len(q_nominal)))
    else:
        world.reset(q_nominal)
    state = world.settle(protocol.settle_time)
    drive = Drive(world, q_nominal, protocol.anti_windup, protocol.reanchor)
    swing = case.swing_leg
    if swing is None:
        return drive
    level = np.eye(3)
    com_start = _points(world)(state.x_b, state.R_b, state.q_a).com_world
    stance_idx = [LEGS.index(leg) for leg in case.stance]
    centroid = state.foot_world[stance_idx, :2].mean(axis=0)
    com_goal = np.array([centroid[0], centroid[1], com_start[2]])
    four = world_tick(world, protocol.prep_controller, LEGS, gains, R_ref=level, q_0=q_nominal)
    n_shift = round(protocol.shift_time / dt) + round(protocol.shift_hold / dt)
    shift = [_blend(com_start, com_goal, k * dt, protocol.shift_time) for k in range(n_shift)]
    _drive_periods(world, drive, four, shift, _ZERO6, tracked_com=True)
    three = world_tick(world, protocol.prep_controller, case.stance, gains, R_ref=level,
                       q_0=q_nominal)  # fmt: skip
    foot_start = world.state().foot_world[LEGS.index(swing)].copy()
    foot_goal = foot_start + np.array([0.0, 0.0, case.swing_lift])
    n_lift = round(protocol.lift_time / dt) + round(protocol.lift_hold / dt)
    lift = [_blend(foot_start, foot_goal, k * dt, protocol.lift_time) for k in range(n_lift)]
    _drive_periods(world, drive, three, lift, _hold(com_goal), tracked_com=False)
    return drive


def _drive_periods(world: World, drive: Drive, tick: Tick, rows: list[np.ndarray],
                   hold: np.ndarray, tracked_com: bool) -> None:  # fmt: skip
    """``drive.step(tick, world.state(), com_ref, swing_ref)`` for each of ``rows``, the
    tracked task's (6,) references (the COM's with ``tracked_com``, else the swing foot's), the
    other task held at ``hold``: in C where a compiled loop can be made (:mod:`wbj.compiled_loop`,
    its log a scratch one, its fall test unread), else in Python."""
    n = len(rows)
    if n == 0:
        return

    def python_period(k: int) -> None:
        com_ref, swing_ref = (rows[k], hold) if tracked_com else (hold, rows[k])
        drive.step(tick, world.state(), com_ref, swing_ref)

    python_period(0)  # the first tick latches its COB offset: Python's
    if n == 1:
        return
    scratch = RunLog(n, world.config.torque_limit)
    loop = compiled_loop(world, drive, tick, np.array(rows), hold, scratch, tracked_com,
                         _COS_MAX_TILT, MIN_BODY_HEIGHT)  # fmt: skip
    k = 1
    while k < n:
        if loop is None:
            python_period(k)
        else:
            k, _ = loop.periods(k, n, False, python_period)
        k += 1


class CaseReferences(NamedTuple):
    """The references of a case phase, fixed when the preparation ends (t = 0 of the case)."""

    start: MeasuredState  # the measured state at t = 0
    t: np.ndarray  # (n,) [s] case time of each sample
    desired: np.ndarray  # (n, 3) [m] start point of the tracked point + the case's displacement
    velocity: np.ndarray  # (n, 3) [m/s] the displacement's time derivative
    com_hold: np.ndarray  # (6,) COM reference while the swing foot is tracked
    swing_hold: np.ndarray  # (6,) swing-foot reference while the COM is tracked

    def at(self, case: Case, k: int) -> tuple[np.ndarray, np.ndarray]:
        """``(com_ref, swing_ref)``, each (6,) position and velocity, at sample ``k``."""
        ref = np.concatenate([self.desired[k], self.velocity[k]])
        if case.tracked == "com":
            return ref, self.swing_hold
        return self.com_hold, ref


def case_references(world: World, case: Case, protocol: Protocol) -> CaseReferences:
    """The references of ``case`` from the state the preparation left in ``world``.

    The tracked point (COM or swing foot) follows its start position plus ``case.trajectory(t)``
    for the case's duration (cut at ``protocol.max_case_time``); the other task holds its start.
    """
    dt = world.config.dt
    start = world.state()
    points = _points(world)(start.x_b, start.R_b, start.q_a)
    swing = case.swing_leg
    swing_start = points.feet_world[LEGS.index(swing)] if swing else np.zeros(3)
    tracked_start = points.com_world if case.tracked == "com" else swing_start
    duration = case.duration
    if protocol.max_case_time is not None:
        duration = min(duration, protocol.max_case_time)
    t = np.arange(round(duration / dt) + 1) * dt
    offset, velocity = case.desired(t)
    return CaseReferences(
        start, t, tracked_start + offset, velocity, _hold(points.com_world), _hold(swing_start)
    )


class RunLog:
    """The raw per-sample logs of a case phase, preallocated for ``n`` samples."""

    NAMES = ("actual", "com", "q_a", "q_cmd", "tau", "x_b", "body_height", "R_b",
             "contact_force", "contact_point", "non_foot_contact")  # fmt: skip

    def __init__(self, n: int, torque_limit, fall_options: dict[str, float] | None = None) -> None:
        self.torque_limit = tuple(torque_limit)  # (12,) [N m]
        self.fall_options = fall_options  # detect_fall's thresholds (None: LittleDog's defaults)
        self.actual = np.zeros((n, 3))  # [m] the tracked point, measured
        self.com = np.zeros((n, 3))  # [m] world COM, measured
        self.q_a = np.zeros((n, 12))  # [rad]
        self.q_cmd = np.zeros((n, 12))  # [rad] servo position command sent
        self.qd_cmd = np.zeros((n, 12))  # [rad/s] servo velocity command sent
        self.tau = np.zeros((n, 12))  # [N m] servo torque of the period before the sample
        self.x_b = np.zeros((n, 3))  # [m]
        self.body_height = np.zeros(n)  # [m] above the ground below the body
        self.R_b = np.zeros((n, 3, 3))
        self.contact_force = np.zeros((n, 4, 3))  # [N]
        self.contact_point = np.zeros((n, 4, 3))  # [m]
        self.non_foot_contact = np.zeros(n, dtype=bool)

    def put(self, k: int, state: MeasuredState, actual: np.ndarray, com: np.ndarray,
            q_cmd: np.ndarray, qd_cmd: np.ndarray) -> None:  # fmt: skip
        """Record sample ``k``: the state the controller saw and what was sent."""
        self.actual[k] = actual
        self.com[k] = com
        self.q_a[k] = state.q_a
        self.q_cmd[k] = q_cmd
        self.qd_cmd[k] = qd_cmd
        self.tau[k] = state.tau
        self.x_b[k] = state.x_b
        self.body_height[k] = state.body_height
        self.R_b[k] = state.R_b
        self.contact_force[k] = state.contact_force
        self.contact_point[k] = state.contact_point
        self.non_foot_contact[k] = state.non_foot_contact

    def result(self, case: Case, controller: str, refs: CaseReferences, m: int) -> SimResult:
        """The :class:`SimResult` of the first ``m`` samples."""
        return SimResult.from_logs(
            case, controller, t=refs.t[:m], desired=refs.desired[:m],
            torque_limit=self.torque_limit, fall_options=self.fall_options,
            **{name: getattr(self, name)[:m] for name in self.NAMES},
        )  # fmt: skip


def is_fallen(state: MeasuredState, min_body_height: float = MIN_BODY_HEIGHT) -> bool:
    """The fall criteria of :func:`wbj.metrics.detect_fall` on one state: tilt past 45°, any
    non-foot contact, or the body below ``min_body_height`` [m] (default LittleDog's
    :data:`~wbj.metrics.falls.MIN_BODY_HEIGHT`; a robot's: its
    :attr:`~wbj.robots.scales.Scales.fall_height`)."""
    return bool(
        state.non_foot_contact
        or state.R_b[2, 2] < _COS_MAX_TILT
        or state.body_height < min_body_height
    )


def fall_options(world: World) -> dict[str, float] | None:
    """The :func:`wbj.metrics.detect_fall` thresholds of the world's robot: ``None`` (the
    defaults) for LittleDog, its scaled fall height otherwise."""
    if world.sim_robot.robot is None:
        return None
    return {"min_body_height": world.sim_robot.scales.fall_height}


def run(
    case: Case,
    controller: str = "hybrid",
    *,
    gains: ControllerGains = DEFAULT_GAINS,
    sim_config: SimConfig = DEFAULT_CONFIG,
    protocol: Protocol = DEFAULT_PROTOCOL,
    snapshot_times: Sequence[float] = (),
    snapshot_size: tuple[int, int] = (480, 360),
    engine: str = "pybullet",
    snapshot_at_fall: bool = False,
    robot: Robot | None = None,
) -> Run:
    """Simulate ``case`` with ``controller``; see :func:`simulate`. Also renders a snapshot
    (TinyRenderer, swing leg red) at each of ``snapshot_times`` [s of case time] and, with
    ``snapshot_at_fall``, at the fall (:func:`case_phase`)."""
    controller = controller_name(controller)
    if not isinstance(case, Case):
        raise ValueError(f"case must be a wbj.Case, got {type(case).__name__}")
    from wbj.robots import resolve

    robot = resolve(robot)  # a name or URDF path loaded; ValueError for anything else
    protocol = robot_protocol(protocol, robot)
    with make_world(sim_config, engine, robot=robot) as world:
        drive = prepare(world, case, protocol, gains)
        result, snapshots, refs = case_phase(world, drive, case, controller, gains, protocol,
                                             snapshot_times, snapshot_size,
                                             snapshot_at_fall)  # fmt: skip
    return Run(result, snapshots, refs.start)


class CasePhase(NamedTuple):
    """What :func:`case_phase` ran: the result, the snapshots, the references it followed."""

    result: SimResult
    snapshots: dict[float, np.ndarray]  # case time [s] -> (H, W, 3) uint8 image
    refs: CaseReferences


def case_phase(world: World, drive: Drive, case: Case, controller: str, gains: ControllerGains,
               protocol: Protocol, snapshot_times: Sequence[float] = (),
               snapshot_size: tuple[int, int] = (480, 360),
               snapshot_at_fall: bool = False) -> CasePhase:  # fmt: skip
    """The case after its preparation, from the state ``world`` and ``drive`` are in: the
    references from that state, the controller's tick (:func:`world_tick`), the 1 kHz loop, a
    snapshot at each of ``snapshot_times`` [s of case time] (and, with ``snapshot_at_fall``,
    at the first sample where :func:`is_fallen` holds, keyed by that sample's case time: the
    image a snapshot requested at the result's ``fall_time`` gives), and the stop
    ``protocol.stop_after_fall`` after a fall. :func:`run` is :func:`prepare` and this; a study
    that shares one preparation among controllers restores it and calls this for each."""
    dt = world.config.dt
    refs = case_references(world, case, protocol)
    tick = world_tick(world, controller, case.stance, gains, R_ref=refs.start.R_b,
                      q_0=refs.start.q_a)  # fmt: skip
    n = len(refs.t)
    log = RunLog(n, world.config.torque_limit, fall_options(world))
    snapshots: dict[float, np.ndarray] = {}
    pending = sorted(float(s) for s in snapshot_times)
    stop_at = n
    # refs.at(case, k) for every k at once: the tracked reference's rows (6,), the other's hold
    tracked_com = case.tracked == "com"
    rows = np.concatenate([refs.desired, refs.velocity], axis=1)
    min_height = world.sim_robot.scales.fall_height
    hold = refs.swing_hold if tracked_com else refs.com_hold
    loop = compiled_loop(world, drive, tick, rows, hold, log, tracked_com, _COS_MAX_TILT,
                         min_height)  # fmt: skip
    due = refs.t + 0.5 * dt  # [s] a snapshot at s is taken after the first period with s <= due

    def python_period(k: int) -> bool:
        """Period ``k`` in Python; whether its state is fallen."""
        state = world.state()
        if tracked_com:
            com_ref, swing_ref = rows[k], hold
        else:
            com_ref, swing_ref = hold, rows[k]
        out = drive.step(tick, state, com_ref, swing_ref)
        actual = out.com_world if tracked_com else out.swing_world
        log.put(k, state, actual, out.com_world, drive.q_cmd, out.qd_a)
        return is_fallen(state, min_height)

    k = 0
    while k < stop_at:
        if loop is None or k == 0:  # the first tick latches its COB offset: Python's
            fallen = python_period(k)
        else:  # periods k, ... in C, up to the next snapshot's, a fall or the stop
            end = stop_at
            if pending:
                end = min(end, max(k, int(np.searchsorted(due, pending[0]))) + 1)
            k, fallen = loop.periods(k, end, stop_at == n, python_period)
        while pending and pending[0] <= refs.t[k] + 0.5 * dt:
            snapshots[pending.pop(0)] = world.render(*snapshot_size,
                                                     highlight_leg=case.swing_leg)  # fmt: skip
        if fallen and stop_at == n:
            stop_at = min(n, k + 1 + round(protocol.stop_after_fall / dt))
            fall_t = float(refs.t[k])
            if snapshot_at_fall and fall_t not in snapshots:
                snapshots[fall_t] = world.render(*snapshot_size, highlight_leg=case.swing_leg)
        k += 1
    return CasePhase(log.result(case, controller, refs, min(stop_at, n)), snapshots, refs)


def simulate(
    case: Case,
    controller: str = "hybrid",
    *,
    gains: ControllerGains = DEFAULT_GAINS,
    sim_config: SimConfig = DEFAULT_CONFIG,
    protocol: Protocol = DEFAULT_PROTOCOL,
    engine: str = "pybullet",
    time_scale: float = 1.0,
    robot: Robot | None = None,
) -> SimResult:
    """Simulate ``case`` with ``controller``: the paper's ``"partial-ik"`` (COB feedback),
    ``"centering"`` or ``"hybrid"``, or beyond the paper ``"partial-ik-com"`` (COM feedback),
    ``"task-priority"`` or ``"hqp"`` (:data:`wbj.controllers.ALL_CONTROLLERS`).

    The robot is prepared by ``protocol`` (settle; for three feet, COM over the support-triangle
    centroid and the swing foot lifted), then the tracked point (COM or swing foot) follows its
    start position plus ``case.trajectory(t)`` for ``case.duration`` seconds, with the other task
    held where it started. A run stops ``protocol.stop_after_fall`` after a fall (the body tilts
    past 45°, touches the ground or collapses, :func:`is_fallen`); every metric of the result
    covers the whole run, or only the samples before a fall. Contact events (a stance foot
    unloading, the swing foot touching down) are recorded in ``result.contact_events`` and never
    cut the metrics.
    The same gains, simulator settings and protocol serve every controller; ``sim_config``
    selects the robot model (:data:`wbj.sim.config.CONFIGS`), ``engine`` the physics engine
    (:data:`wbj.sim.ENGINES`: ``"pybullet"``, the default, or ``"mujoco"``); ``time_scale`` runs
    the case that many times faster (:func:`wbj.cases.time_scaled`: 2 is twice the speed).
    ``robot`` (a :class:`wbj.robots.Robot`, e.g. ``wbj.robots.load("solo12")``; ``None``:
    LittleDog's committed model) runs that robot: its generated model and controller ticks, and
    ``sim_config``, ``gains`` and ``protocol`` (LittleDog's) scaled to it by the rule of
    :mod:`wbj.robots.scales`; give it a case scaled to it too (``paper_case(n, robot=robot)``).
    """
    if not isinstance(case, Case):
        raise ValueError(f"case must be a wbj.Case, got {type(case).__name__}")
    if robot is not None and not isinstance(robot, (str, Path)):
        from wbj.robots import Robot

        if not isinstance(robot, Robot):
            raise ValueError(f"robot must be a wbj.robots.Robot, a name or a URDF path, got "
                             f"{type(robot).__name__}")  # fmt: skip
    return run(time_scaled(case, time_scale), controller, gains=gains, sim_config=sim_config,
               protocol=protocol, engine=engine, robot=robot).result  # fmt: skip
