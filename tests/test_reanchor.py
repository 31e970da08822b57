"""The servo command's re-anchoring in plain floats (wbj.simulation.reanchored_command, issue 18)
against its numpy form (the SVD Kabsch fit and a batched solve, e41def7), kept here as the
reference: the same command and residual to 1e-12 rad and m."""

from __future__ import annotations

import numpy as np
import pytest
from drive_fakes import FakeTick, FakeWorld
from scipy.spatial.transform import Rotation

from wbj import kinematics
from wbj.model import JOINT_LOWER, JOINT_UPPER, LEGS, Q_NOMINAL, STANCE_SETS
from wbj.sim.state import MeasuredState
from wbj.simulation import ANCHOR_FORCE, Drive, _kabsch_rotation, reanchored_command

TOL = 1e-12  # [rad] for the command, [m] for the residual
STANCES = [tuple(LEGS.index(leg) for leg in s) for s in STANCE_SETS]


# ------------------------------------------------------------------ the numpy form (reference)
def _rigid_fit_numpy(source: np.ndarray, target: np.ndarray) -> np.ndarray:
    cs, ct = source.mean(axis=0), target.mean(axis=0)
    u, _, vt = np.linalg.svd((source - cs).T @ (target - ct))
    d = np.sign(np.linalg.det(vt.T @ u.T))
    rot = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    return (source - cs) @ rot.T + ct


def _reanchored_numpy(q_cmd, state, stance_idx, anchors) -> tuple[np.ndarray, np.ndarray]:
    idx = list(stance_idx)
    feet_cmd = kinematics.feet_body(q_cmd)[idx]
    jac = kinematics.leg_jacobians(q_cmd)
    anchored = (anchors[idx] - state.x_b) @ state.R_b
    r = feet_cmd - _rigid_fit_numpy(anchored, feet_cmd)
    r_world = r @ state.R_b.T
    r_world[:, 2] = 0.0
    r = r_world @ state.R_b
    out = np.array(q_cmd, dtype=float)
    delta = np.linalg.solve(jac[idx], r[:, :, None])[:, :, 0]
    rows = (3 * np.asarray(idx)[:, None] + np.arange(3)).ravel()
    out[rows] -= delta.ravel()
    residual = np.zeros((4, 3))
    residual[idx] = r
    return out, residual


# ------------------------------------------------------------------------------ seeded states
def _state(x_b, R_b, q_a, foot_world, contact_force) -> MeasuredState:
    z3, z12 = np.zeros(3), np.zeros(12)
    return MeasuredState(
        t=0.0, x_b=np.asarray(x_b, float), R_b=np.asarray(R_b, float), v_b=z3, omega_b=z3,
        q_a=np.asarray(q_a, float), qd_a=z12, tau=z12, foot_world=np.asarray(foot_world, float),
        contact_force=np.asarray(contact_force, float), contact_point=np.asarray(foot_world),
        in_contact=np.ones(4, bool), non_foot_contact=False, body_height=0.2,
    )  # fmt: skip


def _seeded(seed: int, body_tilt: float, fit_angle: float):
    """A measured state (body rotated up to ``body_tilt``), a drifted command and anchors: the
    measured feet moved by up to 3 mm and seen from a body turned by up to ``fit_angle``."""
    rng = np.random.default_rng(seed)
    q_a = np.clip(Q_NOMINAL + rng.uniform(-0.3, 0.3, 12), JOINT_LOWER, JOINT_UPPER)
    R_b = Rotation.from_rotvec(rng.normal(size=3) / np.sqrt(3) * body_tilt).as_matrix()
    x_b = np.array([0.1, -0.05, 0.2]) + rng.uniform(-0.05, 0.05, 3)
    feet = x_b + kinematics.feet_body(q_a) @ R_b.T
    state = _state(x_b, R_b, q_a, feet, np.tile([0.0, 0.0, 6.7], (4, 1)))
    q_cmd = q_a + rng.uniform(-0.03, 0.03, 12)  # the open-loop integration's drift [rad]
    turn = Rotation.from_rotvec(rng.normal(size=3) / np.sqrt(3) * fit_angle).as_matrix()
    anchors = x_b + (feet - x_b) @ turn.T + rng.uniform(-3e-3, 3e-3, (4, 3))
    return state, q_cmd, anchors


CASES = [(seed, tilt, fit) for seed in range(12) for tilt, fit in ((0.0, 0.0), (0.5, 0.02),
         (0.8, 0.3))]  # fmt: skip


@pytest.mark.parametrize("stance", STANCES, ids=["".join(LEGS[i] for i in s) for s in STANCES])
@pytest.mark.parametrize(("seed", "tilt", "fit"), CASES)
def test_the_float_reanchoring_equals_the_numpy_form(stance, seed, tilt, fit):
    state, q_cmd, anchors = _seeded(seed, tilt, fit)
    q_ref, residual_ref = _reanchored_numpy(q_cmd, state, stance, anchors)
    out = reanchored_command(q_cmd, state, stance, anchors)
    assert np.abs(out.q_cmd - q_ref).max() <= TOL
    assert np.abs(out.residual - residual_ref).max() <= TOL
    assert np.abs(out.q_cmd - q_cmd).max() > 1e-5  # the drift was there to remove


def test_far_rotations_take_the_svd_and_still_agree():
    """A fit rotation of ~2.6 rad is outside the Newton iteration's certified start: the float
    form falls back to the SVD and gives the reference's command."""
    state, q_cmd, _ = _seeded(3, 0.4, 0.0)
    turn = Rotation.from_rotvec([0.0, 0.3, 2.6]).as_matrix()
    anchors = state.x_b + (state.foot_world - state.x_b) @ turn.T
    source = (anchors - state.x_b) @ state.R_b
    target = kinematics.feet_body(q_cmd)
    h = ((source - source.mean(0)).T @ (target - target.mean(0))).ravel().tolist()
    assert _kabsch_rotation(h) is None
    for stance in STANCES:
        q_ref, _ = _reanchored_numpy(q_cmd, state, stance, anchors)
        assert np.abs(reanchored_command(q_cmd, state, stance, anchors).q_cmd - q_ref).max() <= TOL


def test_the_newton_rotation_is_the_svd_rotation():
    """Up to 0.2 rad (a period's fit turns the feet by milliradians) the Newton iteration
    certifies its rotation, and it is the SVD's."""
    rng = np.random.default_rng(7)
    for _ in range(200):
        points = rng.normal(size=(4, 3)) * 0.1
        axis = rng.normal(size=3)
        turn = Rotation.from_rotvec(axis / np.linalg.norm(axis) * rng.uniform(0, 0.2)).as_matrix()
        moved = points @ turn.T + rng.normal(size=(4, 3)) * 2e-3
        h = (points - points.mean(0)).T @ (moved - moved.mean(0))
        u, _, vt = np.linalg.svd(h)
        d = np.sign(np.linalg.det(vt.T @ u.T))
        rot = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
        newton = _kabsch_rotation(h.ravel().tolist())
        assert newton is not None
        assert np.abs(np.reshape(newton, (3, 3)) - rot).max() < 1e-13


def test_bad_inputs_are_named():
    state, q_cmd, anchors = _seeded(0, 0.0, 0.0)
    with pytest.raises(ValueError, match="q_cmd"):
        reanchored_command(np.full(12, np.nan), state, STANCES[0], anchors)
    with pytest.raises(ValueError, match="anchors"):
        reanchored_command(q_cmd, state, STANCES[0], anchors[:3])


# ---------------------------------------------------------------------------- the drive's path
def test_the_drive_reanchors_as_the_numpy_form_with_latched_and_followed_anchors():
    """Ten periods of a drive, one stance change, feet that unload and reload: the commands sent
    equal the numpy form's, with anchors latched at the stance change and following only loaded
    feet (``ANCHOR_FORCE``)."""
    rng = np.random.default_rng(11)
    world = FakeWorld()
    _, q0, _ = _seeded(5, 0.3, 0.0)
    drive = Drive(world, q0)
    q_ref = q0.copy()
    anchors_ref = None
    stance_ref = None
    for k in range(10):
        stance = STANCES[0] if k < 5 else STANCES[4]
        state, _, _ = _seeded(100 + k, 0.3, 0.0)
        forces = np.tile([0.0, 0.0, 6.7], (4, 1))
        forces[rng.integers(4), 2] = 0.5 * ANCHOR_FORCE  # one foot unloading
        state = _state(state.x_b, state.R_b, state.q_a, state.foot_world, forces)
        qd = rng.uniform(-1.0, 1.0, 12)
        drive.step(FakeTick(stance, qd), state, None, None)
        # the reference drive (e41def7)
        q_next = np.clip(q_ref + qd * 1e-3, state.q_a - 0.05, state.q_a + 0.05)
        if stance_ref != stance:
            stance_ref, anchors_ref = stance, state.foot_world.copy()
        firm = state.contact_force[:, 2] >= ANCHOR_FORCE
        anchors_ref[firm] = state.foot_world[firm]
        q_next = _reanchored_numpy(q_next, state, stance, anchors_ref)[0]
        q_ref = np.clip(q_next, JOINT_LOWER, JOINT_UPPER)
        assert np.abs(world.sent[-1] - q_ref).max() <= TOL
        q_ref = world.sent[-1].copy()  # both go on from the same command
