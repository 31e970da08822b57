"""The MuJoCo world: the same LittleDog, ground and servos as :class:`wbj.sim.World`, on MuJoCo.

:class:`MujocoWorld` has :class:`~wbj.sim.World`'s interface (reset, step, settle, state,
snapshot/restore, fix_base, ground_height, terrain boxes, render, close, context manager) and
returns the same :class:`~wbj.sim.MeasuredState`, so the loop, the metrics, the figures and the
claims do not know which engine ran. The robot is ``wbj/assets/littledog*.xml``, generated from
:mod:`wbj.model` (``derivations/mjcf.py``); after loading, the numbers of the world's
:class:`~wbj.sim.config.SimConfig` (step, gravity, servo, torque limit, ground spring, friction)
and :class:`~wbj.sim.mujoco_params.MujocoParams` are written into the compiled model, so one
configuration drives both engines. Conventions as in :mod:`wbj.sim.world`.
"""

from __future__ import annotations

import ctypes
from importlib import resources
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from wbj import model, native
from wbj.sim.config import DEFAULT_CONFIG, SimConfig
from wbj.sim.mujoco_params import (
    DEFAULT_MUJOCO,
    MJCF_FILES,
    MujocoParams,
    contact_solref,
    servo_solref,
)
from wbj.sim.robot_model import SimRobot, robot_config, robot_params, sim_robot
from wbj.sim.state import MeasuredState, over_ground, touches
from wbj.sim.world import Terrain, TerrainBox, World, WorldSnapshot

if TYPE_CHECKING:
    from wbj.robots import Robot

_INTEGRATOR = {
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
}
_CONE = {"pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL, "elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC}
_ROBOT_CONTYPE, _ROBOT_CONAFFINITY = 2, 1  # as written by derivations/mjcf.py
_GROUND_CONTYPE, _GROUND_CONAFFINITY = 1, 2


def mjcf_path(foot: str = "point") -> Path:
    """Path of the LittleDog MJCF of the ``foot`` variant (``"point"`` or ``"ball"``) shipped
    inside the installed ``wbj`` package."""
    if foot not in MJCF_FILES:
        raise ValueError(f"unknown foot {foot!r}; choose one of {tuple(MJCF_FILES)}")
    return Path(str(resources.files("wbj") / "assets" / MJCF_FILES[foot]))


def _index(ids: np.ndarray) -> slice | np.ndarray:
    """``ids`` (integer ids) as an index: the slice of the same entries when they are a run of
    consecutive ids (a slice's assignment skips numpy's fancy indexing), else ``ids``."""
    if len(ids) and np.array_equal(ids, np.arange(ids[0], ids[0] + len(ids))):
        return slice(int(ids[0]), int(ids[0]) + len(ids))
    return ids


def _quat_wxyz_to_matrix(quat: np.ndarray) -> np.ndarray:
    out = np.empty(9)
    mujoco.mju_quat2Mat(out, quat)
    return out.reshape(3, 3)


class MujocoWorld:
    """A LittleDog simulation in MuJoCo, with :class:`~wbj.sim.World`'s interface.

    Servo (``config.servo``). ``"position"``: each joint's servo is a joint equality constraint
    solved with the contacts, its target moved every step so that one step gives PyBullet's
    ``qd+ = qd_cmd + servo_bandwidth (q_cmd - q)`` (:func:`~wbj.sim.mujoco_params.servo_solref`),
    within ``torque_limit`` by an active set (:meth:`_physics_step`). ``"pd"``: MuJoCo's affine
    actuator ``tau = k (q_cmd - q) + b (qd_cmd - qd)``, its damping implicit, clamped at the limit.
    Ground: MuJoCo's soft contact with the direct ``solref`` of
    :func:`~wbj.sim.mujoco_params.contact_solref`, friction ``config.foot_friction``.
    """

    engine = "mujoco"

    def __init__(
        self,
        config: SimConfig = DEFAULT_CONFIG,
        mjcf: str | Path | None = None,
        terrain: Terrain | None = None,
        params: MujocoParams = DEFAULT_MUJOCO,
        robot: Robot | None = None,
    ) -> None:
        """Load the robot of ``config.foot`` (or ``mjcf``), add ``terrain``'s boxes to the ground,
        apply ``config`` and ``params``, then reset. ``robot``: as :class:`~wbj.sim.World`'s (its
        generated MJCF; ``config`` and ``params`` scaled to it, :mod:`wbj.sim.robot_model`)."""
        self.sim_robot: SimRobot = sim_robot(robot)
        self._robot_description = robot
        if robot is not None:
            if config.foot != "point" or config.foot_radius_m is not None:
                raise ValueError("a robot's generated model has point feet only: config.foot "
                                 "must be 'point' and foot_radius_m None")  # fmt: skip
            self._unscaled_config = config
            config, params = robot_config(config, robot), robot_params(params, robot)
            if mjcf is None:
                mjcf = self.sim_robot.mjcf()
        self.config = config
        self.params = params
        self.terrain = terrain
        if mjcf is None and config.foot_radius_m is not None:
            raise ValueError("the MuJoCo engine has the foot variants' files only; "
                             "SimConfig.foot_radius_m needs engine='pybullet'")  # fmt: skip
        self._path = Path(mjcf) if mjcf is not None else mjcf_path(config.foot)
        self._closed = False
        self._twin: World | None = None  # a PyBullet world posed like this one, for render()
        self._build(fixed_height=None)
        self.reset()

    # ------------------------------------------------------------------ construction
    def _build(self, fixed_height: float | None) -> None:
        """Compile the model; ``fixed_height`` [m]: the body welded level at that height."""
        spec = mujoco.MjSpec.from_file(str(self._path))
        ground_class = spec.geom("ground")
        if self.terrain is not None:
            for k, box in enumerate(self.terrain.boxes()):
                self._add_box(spec, ground_class, k, box)
        for leg in model.LEGS:  # the config's foot radius (a study may set its own)
            spec.geom(f"{leg}_foot").size = [self.config.foot_radius, 0.0, 0.0]
        if fixed_height is not None:
            spec.delete(spec.joint("root"))
            spec.body(self.sim_robot.root_link).pos = [0.0, 0.0, fixed_height]
        self._model = spec.compile()
        self._data = mujoco.MjData(self._model)
        self._fixed = fixed_height is not None
        self._apply_config()
        self._map()

    @staticmethod
    def _add_box(spec: mujoco.MjSpec, like: mujoco.MjsGeom, k: int, box: TerrainBox) -> None:
        geom = spec.worldbody.add_geom()
        geom.name = f"terrain_{k}"
        geom.type = mujoco.mjtGeom.mjGEOM_BOX
        geom.size = list(box.half_extents)
        geom.pos = list(box.centre)
        geom.rgba = list(box.rgba)
        geom.contype, geom.conaffinity = _GROUND_CONTYPE, _GROUND_CONAFFINITY
        geom.condim = like.condim
        geom.friction = like.friction
        geom.solref = like.solref
        geom.solimp = like.solimp

    def _apply_config(self) -> None:
        """Write the configuration's numbers into the compiled model."""
        m, cfg, par = self._model, self.config, self.params
        unsupported = {
            name: getattr(cfg, name)
            for name in ("rolling_friction", "spinning_friction", "restitution", "link_damping")
            if getattr(cfg, name) != 0.0
        }
        if unsupported:
            raise ValueError(f"the MuJoCo world has no {sorted(unsupported)} (condim 3, no "
                             f"restitution, no drag); got {unsupported}")  # fmt: skip
        n_sub = cfg.servo_substeps
        m.opt.timestep = cfg.dt / n_sub
        m.opt.gravity[:] = (0.0, 0.0, -cfg.gravity)
        m.opt.integrator = _INTEGRATOR[par.integrator]
        m.opt.cone = _CONE[par.cone]
        self._elliptic = par.cone == "elliptic"
        m.opt.impratio = par.impratio
        m.opt.iterations = par.solver_iterations
        m.opt.tolerance = par.solver_tolerance
        self._act = np.empty(model.N_JOINTS, dtype=int)
        self._eq = np.empty(model.N_JOINTS, dtype=int)
        self._velocity_servo = cfg.servo == "position"
        for j, name in enumerate(self.sim_robot.joint_names):
            a = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
            e = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_EQUALITY, name)
            if a < 0 or e < 0:
                raise RuntimeError(f"MJCF lacks the actuator or servo constraint {name}")
            self._act[j], self._eq[j] = a, e
            m.actuator_forcerange[a] = (-cfg.torque_limit[j], cfg.torque_limit[j])
            m.actuator_forcelimited[a] = 1
            m.actuator_gainprm[a, :3] = 0.0
            m.actuator_biasprm[a, :3] = 0.0
            if self._velocity_servo:  # a torque motor, used when the servo saturates
                m.actuator_gainprm[a, 0] = 1.0
                m.eq_solref[e] = servo_solref(cfg)
                m.eq_solimp[e, :2] = (par.servo_impedance, par.servo_impedance)
            else:  # the PD, tau = b (ctrl - qd) - k q, ctrl = qd_cmd + (k / b) q_cmd; clamped
                m.actuator_gaintype[a] = mujoco.mjtGain.mjGAIN_FIXED
                m.actuator_biastype[a] = mujoco.mjtBias.mjBIAS_AFFINE
                m.actuator_gainprm[a, 0] = cfg.servo_damping[j]
                m.actuator_biasprm[a, 1:3] = (-cfg.servo_stiffness[j], -cfg.servo_damping[j])
            m.eq_active0[e] = self._velocity_servo
        self._k_over_d = np.array(cfg.servo_stiffness) / np.array(cfg.servo_damping)  # [1/s]
        self._bandwidth = cfg.servo_bandwidth  # [rad/s]
        self._tau_max = np.array(cfg.torque_limit)  # [N m]
        # the state a retaken step restarts from; as an int (the binding converts its enum
        # type at every call, ~1 µs)
        self._state_spec = int(mujoco.mjtState.mjSTATE_INTEGRATION)
        self._saved = np.empty(mujoco.mj_stateSize(m, self._state_spec))
        solref = contact_solref(cfg, par)
        for g in range(m.ngeom):
            if m.geom_contype[g] or m.geom_conaffinity[g]:
                m.geom_solref[g] = solref
                m.geom_solimp[g, :2] = (par.contact_impedance, par.contact_impedance)
                # PyBullet multiplies the foot's and the ground's coefficients; MuJoCo takes the
                # larger of two geoms': every contact geom gets the product
                m.geom_friction[g, 0] = cfg.foot_friction * cfg.ground_friction
        for b in range(1, m.nbody):  # the body, and every leg link
            scale = cfg.body_mass_scale if b == self._body_id(m, self.sim_robot.root_link) \
                else cfg.leg_mass_scale  # fmt: skip
            m.body_mass[b] *= scale
            m.body_inertia[b] *= scale
        self._delay = cfg.servo_delay_steps()  # [physics steps] in the position loop
        self._q_past: list[np.ndarray] = []

    @staticmethod
    def _body_id(m: mujoco.MjModel, name: str = "body") -> int:
        return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)

    def _map(self) -> None:
        """Addresses of the joints, actuators, feet and the ground in the compiled model."""
        m = self._model
        names = self.sim_robot.joint_names
        jid = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in names]
        if min(jid) < 0:
            raise RuntimeError(f"MJCF lacks a joint of {names}")
        self._qadr = np.array([m.jnt_qposadr[j] for j in jid])  # (12,) into qpos
        self._vadr = np.array([m.jnt_dofadr[j] for j in jid])  # (12,) into qvel
        self._body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, self.sim_robot.root_link)
        self._sites = np.array(
            [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"{leg}_foot") for leg in model.LEGS]
        )
        foot_geoms = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"{leg}_foot")
                      for leg in model.LEGS]  # fmt: skip
        self._foot_geom_to_leg = {g: i for i, g in enumerate(foot_geoms)}
        self._eq_to_joint = np.zeros(m.neq, dtype=int)
        self._eq_to_joint[self._eq] = np.arange(model.N_JOINTS)
        self._ground_geoms = frozenset(
            g for g in range(m.ngeom) if m.geom_bodyid[g] == 0 and m.geom_contype[g]
        )
        # Views into the model and data (each attribute read of MuJoCo's arrays builds a new
        # numpy view): what a physics step writes, indexed by slices where the servos and
        # actuators are contiguous ids, and the fixed-size arrays a state read takes (the
        # contacts' and the constraint rows' change size each step: read per period).
        d = self._data
        self._eq_target = m.eq_data[:, 0]  # [rad] the servo constraints' targets
        self._eq_active, self._ctrl = d.eq_active, d.ctrl
        self._eq_index, self._act_index = _index(self._eq), _index(self._act)
        self._xpos, self._xmat, self._site_xpos = d.xpos, d.xmat, d.site_xpos
        self._qpos, self._qvel = d.qpos, d.qvel
        # the servos are the model's only equalities, in joint order: with every one on, the
        # first efc rows are theirs, joint by joint (MuJoCo orders equality rows first, by id)
        self._servo_rows = m.neq == model.N_JOINTS and bool(
            np.array_equal(self._eq, np.arange(m.neq))
        )
        self._servo_reset = True  # ctrl and eq_active to be set (a retaken step changed them)
        # the compiled state read (wbj/native/mujoco_state.c) on this model's data: the
        # elliptic cone only (the pyramidal's contact forces take mj_contactForce)
        self._native = native.mujoco_state() if self._elliptic else None
        if self._native is not None:
            self._native_setup()
        self._advance_setup()

    def _native_setup(self) -> None:
        """The compiled state read's blocks (:data:`wbj.native.MUJOCO_STATE`) on this data."""
        lay, m = native.MUJOCO_STATE, self._model
        self._s = np.zeros(lay.s_size)
        geom_leg = [-1] * m.ngeom
        for g, leg in self._foot_geom_to_leg.items():
            geom_leg[g] = leg
        ground = [int(g in self._ground_geoms) for g in range(m.ngeom)]
        self._m = np.array([m.ngeom, self._body, int(self._fixed), *self._sites, *self._qadr,
                            *self._vadr, *geom_leg, *ground], dtype=np.int64)  # fmt: skip
        self._in_contact = np.zeros(4, dtype=bool)
        slots = {lay.io_s: self._s.ctypes.data, lay.io_m: self._m.ctypes.data,
                 lay.io_in_contact: self._in_contact.ctypes.data,
                 lay.io_data: self._data._address}  # fmt: skip
        self._io_table = (ctypes.c_void_p * lay.io_size)(*(slots[i] for i in range(lay.io_size)))
        self._io = ctypes.addressof(self._io_table)

    def _advance_setup(self) -> None:
        """The compiled period (``wbj_mj_advance`` of ``wbj/native/mujoco_loop.c``, on the
        world's slots of its layout :data:`wbj.native.MUJOCO_LOOP`) for the position servo
        without delay; ``self._adv`` ``None`` where :meth:`_advance` stays Python."""
        self._adv = None
        functions, mj = native.mujoco_loop(), native.mujoco_functions()
        if functions is None or mj is None or not self._velocity_servo or self._delay:
            return
        if self._model.neq != model.N_JOINTS:  # the servos are the only equalities
            return
        lay, n_j = native.MUJOCO_LOOP, model.N_JOINTS
        D = self._adv_d = np.zeros(lay.d_size)
        N = self._adv_n = np.zeros(lay.n_size, dtype=np.int64)
        D[lay.bandwidth] = self._bandwidth
        D[lay.tau_max : lay.tau_max + n_j] = self._tau_max
        N[lay.n_sub] = self.config.servo_substeps
        N[lay.eq : lay.eq + n_j] = self._eq
        N[lay.act : lay.act + n_j] = self._act
        N[lay.eq_to_joint : lay.eq_to_joint + n_j] = self._eq_to_joint
        # the world's slots of the table (a compiled case loop starts its own from them)
        self._adv_slots = {lay.io_model: self._model._address, lay.io_data: self._data._address,
                           lay.io_d: D.ctypes.data, lay.io_n: N.ctypes.data,
                           lay.io_saved: self._saved.ctypes.data, lay.io_mj_step: mj["mj_step"],
                           lay.io_mj_kinematics: mj["mj_kinematics"],
                           lay.io_mj_com_pos: mj["mj_comPos"],
                           lay.io_mj_get_state: mj["mj_getState"],
                           lay.io_mj_set_state: mj["mj_setState"]}  # fmt: skip
        self._adv_table = (ctypes.c_void_p * lay.io_size)(
            *(self._adv_slots.get(i) for i in range(lay.io_size))
        )
        self._adv_io = ctypes.addressof(self._adv_table)
        self._adv_tau = slice(lay.tau, lay.tau + n_j)
        self._adv_reset = lay.servo_reset
        self._adv = functions.advance

    # ------------------------------------------------------------------ lifecycle
    @property
    def mj_model(self) -> mujoco.MjModel:
        """The compiled MuJoCo model (for read-only inspection, e.g. in tests)."""
        return self._model

    @property
    def mj_data(self) -> mujoco.MjData:
        """The MuJoCo data (for read-only inspection)."""
        return self._data

    @property
    def t(self) -> float:
        """[s] simulated time since the last reset."""
        return self._t

    def close(self) -> None:
        """Release the model and the render twin; the world is unusable afterwards. Idempotent."""
        if not self._closed:
            if self._twin is not None:
                self._twin.close()
                self._twin = None
            self._closed = True

    def __enter__(self) -> MujocoWorld:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    # ------------------------------------------------------------------ reset
    def _set_pose(self, base: np.ndarray, quat_wxyz: np.ndarray, q: np.ndarray,
                  v: np.ndarray, omega_world: np.ndarray, qd: np.ndarray) -> None:  # fmt: skip
        d = self._data
        if not self._fixed:
            d.qpos[:3] = base
            d.qpos[3:7] = quat_wxyz
            d.qvel[:3] = v
            d.qvel[3:6] = _quat_wxyz_to_matrix(quat_wxyz).T @ omega_world  # body axes
        d.qpos[self._qadr] = q
        d.qvel[self._vadr] = qd

    def reset(self, q_a: np.ndarray | None = None) -> MeasuredState:
        """Place the robot: body level at x = y = 0, joints at ``q_a`` (12,) [rad] (default: the
        robot's standing posture), zero velocities, base height such that the lowest foot sphere
        just touches the ground (z = 0).

        The servos then hold ``q_a`` until the next :meth:`step`. Returns the state."""
        q = World._check(self.sim_robot.q_nominal if q_a is None else q_a, "q_a")
        if self._fixed:
            self._build(fixed_height=None)
        m, d = self._model, self._data
        mujoco.mj_resetData(m, d)
        level = np.array([1.0, 0.0, 0.0, 0.0])
        zero = np.zeros(3)
        self._set_pose(zero, level, q, zero, zero, np.zeros(model.N_JOINTS))
        mujoco.mj_kinematics(m, d)
        feet = d.site_xpos[self._sites]
        z0 = self.config.foot_radius + max(
            self.ground_height(f[0], f[1]) - f[2] for f in feet
        )  # [m] base height at which the lowest foot (over its ground) just touches
        self._set_pose(np.array([0.0, 0.0, z0]), level, q, zero, zero, np.zeros(model.N_JOINTS))
        self._start(q, step_count=0)
        return self.state()

    def _start(self, q_hold: np.ndarray, step_count: int) -> None:
        """Bookkeeping after the pose was set: a forward pass with the servos holding
        ``q_hold`` (its contact forces are those of the state), clock, held command."""
        if self._velocity_servo:
            self._model.eq_data[self._eq, 0] = q_hold
        mujoco.mj_forward(self._model, self._data)
        self._servo_reset = True
        self._contacts_valid = True
        self._step_count = step_count
        self._t = step_count * self.config.dt
        self._q_hold = np.array(q_hold, dtype=float)
        self._tau = np.zeros(model.N_JOINTS)
        self._q_past = []
        self._state: MeasuredState | None = None

    def fix_base(self, height: float = 0.4) -> None:
        """Put the body level at ``(0, 0, height)`` [m] and weld it to the world (a test stand):
        the legs then swing freely in the air. Joint angles and servo command are kept. The model
        is recompiled without the free joint (a rigid stand, not a soft weld)."""
        d = self._data
        q, qd = d.qpos[self._qadr].copy(), d.qvel[self._vadr].copy()
        hold, steps = self._q_hold, self._step_count
        self._build(fixed_height=height)
        self._set_pose(np.zeros(3), np.array([1.0, 0, 0, 0]), q, np.zeros(3), np.zeros(3), qd)
        self._start(hold, steps)

    # ------------------------------------------------------------------ state transfer
    def snapshot(self) -> WorldSnapshot:
        """The dynamic state of the robot, to :meth:`restore` in a world of the same config and
        terrain, of either engine (the snapshot is :class:`~wbj.sim.WorldSnapshot`)."""
        s = self.state()
        quat = self._data.xquat[self._body]  # (w, x, y, z)
        return WorldSnapshot(
            base_position=tuple(float(v) for v in s.x_b),
            base_orientation=(float(quat[1]), float(quat[2]), float(quat[3]), float(quat[0])),
            base_linear_velocity=tuple(float(v) for v in s.v_b),
            base_angular_velocity=tuple(float(v) for v in s.omega_b),
            q=tuple(float(v) for v in s.q_a),
            qd=tuple(float(v) for v in s.qd_a),
            q_hold=tuple(float(v) for v in self._q_hold),
            step_count=self._step_count,
            substep_count=self._step_count * self.config.servo_substeps,
        )

    def restore(self, snap: WorldSnapshot) -> MeasuredState:
        """Put the robot in the state of ``snap`` and return the measured state. MuJoCo's warm
        start is cleared, so the next steps match the original world's to the solver's tolerance,
        not bitwise."""
        x, y, z, w = snap.base_orientation
        mujoco.mj_resetData(self._model, self._data)
        self._set_pose(np.array(snap.base_position), np.array([w, x, y, z]), np.array(snap.q),
                       np.array(snap.base_linear_velocity), np.array(snap.base_angular_velocity),
                       np.array(snap.qd))  # fmt: skip
        self._start(np.array(snap.q_hold), snap.step_count)
        return self.state()

    def ground_height(self, x: float, y: float) -> float:
        """[m] height of the ground (the plane, or the terrain's top) at a world point."""
        if self.terrain is None:
            return 0.0
        return max(0.0, float(self.terrain.height_at(x, y)))

    # ------------------------------------------------------------------ stepping
    def step(self, q_cmd: np.ndarray, qd_cmd: np.ndarray) -> None:
        """Advance one control period ``config.dt`` [s] with servo commands ``q_cmd`` (12,) [rad]
        and ``qd_cmd`` (12,) [rad/s]. ``ValueError`` on a wrong shape or a non-finite value."""
        self._advance(World._check(q_cmd, "q_cmd"), World._check(qd_cmd, "qd_cmd"))

    def bare_step(self) -> None:
        """One engine step alone (no servo update, no state read): the floor a control period is
        timed against (:func:`wbj.timing.measure_period`)."""
        mujoco.mj_step(self._model, self._data)

    def bare_period(self, q_cmd: list[float], qd_cmd: list[float]) -> None:
        """One control period's MuJoCo calls alone, with none of the Python around them: the
        position servo's constraint targets from ``q_cmd``, ``qd_cmd`` (12 floats each, [rad],
        [rad/s]), the state saved for the servo's active set, the engine step, and the
        kinematics at the new pose; nothing read back (a measured state's reads are MuJoCo's
        arrays): the floor of a period that makes MuJoCo's calls from Python
        (:func:`wbj.timing.measure_period`), as :meth:`wbj.sim.World.bare_period` is
        PyBullet's. The case loop makes them from C (:mod:`wbj.compiled_loop`), and its whole
        period costs less than these calls do from Python.

        The physics advances as under :meth:`step` with the same command while no joint's
        servo saturates (no step is retaken here), but the world's clock and measured state do
        not: use a world for this alone. ``ValueError`` unless ``config.servo`` is
        ``"position"`` with no delay."""
        if not self._velocity_servo or self._delay:
            raise ValueError("bare_period needs the position servo without a delay")
        m, d = self._model, self._data
        target = np.add(q_cmd, np.divide(qd_cmd, self._bandwidth))
        for _ in range(self.config.servo_substeps):
            self._eq_target[self._eq_index] = target
            mujoco.mj_getState(m, d, self._saved, self._state_spec)
            mujoco.mj_step(m, d)
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        self._state = None

    def settle(self, duration: float, q_hold: np.ndarray | None = None) -> MeasuredState:
        """Run ``duration`` [s] with the servos holding ``q_hold`` (12,) [rad] at zero velocity
        (default: the last commanded posture, or the reset posture). Returns the final state."""
        if not (np.isfinite(duration) and duration >= 0):
            raise ValueError(f"duration must be finite and >= 0 [s], got {duration}")
        q = self._q_hold if q_hold is None else World._check(q_hold, "q_hold")
        zero = np.zeros(model.N_JOINTS)
        for _ in range(round(duration / self.config.dt)):
            self._advance(q, zero)
        return self.state()

    def _servo_torque(self) -> np.ndarray:
        """(12,) [N m] the torque each servo constraint applied in the step just taken."""
        d = self._data
        ne = d.ne  # MuJoCo orders the constraint rows equality first; one row per servo
        if ne == model.N_JOINTS and self._servo_rows:  # every servo on: rows in joint order
            return d.efc_force[:ne].copy()
        tau = np.zeros(model.N_JOINTS)
        tau[self._eq_to_joint[d.efc_id[:ne]]] = d.efc_force[:ne]  # row q - p: Jacobian +1
        return tau

    def _physics_step(self, target: np.ndarray) -> np.ndarray:
        """One MuJoCo step of the stiff servo toward the constraint ``target`` ``p`` (12,) [rad];
        returns the servo torques (12,) [N m].

        The torque limit is an active set, as PyBullet's constraint motor's bound: the step is
        taken with every servo constraint on; if a joint's constraint torque exceeded
        ``torque_limit``, the step is taken again from the same state with that joint's
        constraint off and its motor at the limit torque of the same sign (repeated while new
        joints saturate)."""
        m, d = self._model, self._data
        self._eq_target[self._eq_index] = target
        if self._servo_reset:  # every servo on, no motor torque (a retaken step's are left set)
            self._ctrl[self._act_index] = 0.0
            self._eq_active[self._eq_index] = 1
            self._servo_reset = False
        mujoco.mj_getState(m, d, self._saved, self._state_spec)
        mujoco.mj_step(m, d)
        tau = self._servo_torque()
        over = np.abs(tau) > self._tau_max
        if not over.any():
            return tau
        self._servo_reset = True
        clamped = np.zeros(model.N_JOINTS, dtype=bool)
        sign = np.zeros(model.N_JOINTS)
        for _ in range(model.N_JOINTS):
            clamped |= over
            sign[over] = np.sign(tau[over])
            mujoco.mj_setState(m, d, self._saved, self._state_spec)
            d.eq_active[self._eq[clamped]] = 0
            d.ctrl[self._act[clamped]] = sign[clamped] * self._tau_max[clamped]
            mujoco.mj_step(m, d)
            tau = self._servo_torque()
            tau[clamped] = sign[clamped] * self._tau_max[clamped]
            over = (np.abs(tau) > self._tau_max) & ~clamped
            if not over.any():
                break
        return tau

    def _delayed_target(self, q_cmd: np.ndarray, qd_cmd: np.ndarray) -> np.ndarray:
        """(12,) [rad] the constraint target that drives ``q'`` to
        ``qd_cmd + servo_bandwidth (q_cmd - q(t - servo_delay))`` in one step (the constraint
        gives ``q'+ = -omega (q - p)``, so ``p = q + target velocity / omega``), as PyBullet's
        delayed servo."""
        q = self._data.qpos[self._qadr].copy()
        self._q_past.append(q)
        if len(self._q_past) > self._delay + 1:
            self._q_past.pop(0)
        q_seen = self._q_past[0]  # the oldest kept: delay steps ago (the first angle early on)
        velocity = qd_cmd + self._bandwidth * (q_cmd - q_seen)
        return q + velocity / self._bandwidth

    def _advance(self, q_cmd: np.ndarray, qd_cmd: np.ndarray) -> None:
        if self._adv is not None:
            self._advance_native(q_cmd, qd_cmd)
            return
        m, d = self._model, self._data
        n_sub = self.config.servo_substeps
        tau_sum = np.zeros(model.N_JOINTS)
        if self._velocity_servo and not self._delay:  # the constraint's target of the period
            target = q_cmd + qd_cmd / self._bandwidth
        for _ in range(n_sub):
            if self._velocity_servo and self._delay:  # the position term from a past angle
                tau_sum += self._physics_step(self._delayed_target(q_cmd, qd_cmd))
            elif self._velocity_servo:  # PyBullet's motor: qd+ = qd_cmd + omega (q_cmd - q)
                tau_sum += self._physics_step(target)
            else:  # the PD, clamped by MuJoCo at the torque limit
                d.ctrl[self._act] = qd_cmd + self._k_over_d * q_cmd
                mujoco.mj_step(m, d)
                tau_sum += d.actuator_force[self._act]
        # mj_step leaves the kinematics at the start of its step: bring them to the new pose
        # (the contacts and their forces stay those of the step just taken).
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        tau = tau_sum if n_sub == 1 else tau_sum / n_sub  # the period's mean; x / 1 is x
        self._periods_done(self._step_count + 1, q_cmd, tau)

    def _advance_native(self, q_cmd: np.ndarray, qd_cmd: np.ndarray) -> None:
        """:meth:`_advance` by ``wbj_mj_advance`` (bitwise the same)."""
        q = np.ascontiguousarray(q_cmd, dtype=float)
        qd = np.ascontiguousarray(qd_cmd, dtype=float)
        self._adv_n[self._adv_reset] = self._servo_reset
        self._adv(self._adv_io, q.ctypes.data, qd.ctypes.data)
        self._servo_reset = bool(self._adv_n[self._adv_reset])
        self._periods_done(self._step_count + 1, q_cmd, self._adv_d[self._adv_tau].copy())

    def _periods_done(self, step_count: int, q_hold: np.ndarray, tau: np.ndarray) -> None:
        """The bookkeeping after the world's periods up to ``step_count`` (one by
        :meth:`_advance`, or many by :mod:`wbj.compiled_loop`): the clock, the held command
        ``q_hold`` (12,) [rad], the last period's mean servo torque ``tau`` (12,) [N m], a fresh
        array the states share read-only; the contacts' forces valid, the state to be read."""
        self._contacts_valid = True
        self._step_count = step_count
        self._t = step_count * self.config.dt
        self._q_hold = q_hold
        self._tau = tau
        self._state = None

    # ------------------------------------------------------------------ state
    def state(self) -> MeasuredState:
        """The measured state after the last period (see :class:`~wbj.sim.MeasuredState`)."""
        if self._state is None:
            self._state = self._read_state()
        return self._state

    def _contact_forces(self, ncon: int, adrs: list[int]) -> list[list[float] | None]:
        """Per contact ``i < ncon`` the contact-frame force ``[normal, tangent 1, tangent 2]``
        [N] of geom1 on geom2, or ``None`` where it has no constraint rows (``adrs[i] < 0``)."""
        if self._elliptic:  # the constraint force is the contact-frame force itself
            efc = self._data.efc_force.tolist()  # one read of every row
            return [efc[a : a + 3] if a >= 0 else None for a in adrs]
        out: list[list[float] | None] = []
        f6 = np.zeros(6)
        for i, a in enumerate(adrs):
            if a < 0:
                out.append(None)
            else:
                mujoco.mj_contactForce(self._model, self._data, i, f6)
                out.append(f6[:3].tolist())
        return out

    def _read_state_native(self) -> MeasuredState:
        """:meth:`_read_state` by ``wbj/native/mujoco_state.c`` (bitwise the same; the body's
        angular velocity by the same numpy product)."""
        self._native(self._io, self._contacts_valid)
        lay, b = native.MUJOCO_STATE, self._s.copy()  # this read's values, read-only
        b.setflags(write=False)
        R = b[lay.r_b : lay.r_b + 9].reshape(3, 3)
        omega = np.zeros(3) if self._fixed else R @ self._qvel[3:6]
        omega.setflags(write=False)
        in_contact = self._in_contact.copy()
        in_contact.setflags(write=False)
        point = b[lay.point : lay.point + 12].reshape(4, 3)
        if self.terrain is not None:  # airborne feet over their ground (the plane's is 0)
            point = over_ground(point, in_contact, self.ground_height)
        tau = self._tau
        tau.setflags(write=False)
        x_b = b[lay.x_b : lay.x_b + 3]
        return MeasuredState._of_read_only(
            t=self._t,
            x_b=x_b,
            R_b=R,
            v_b=b[lay.v_b : lay.v_b + 3],
            omega_b=omega,
            q_a=b[lay.q : lay.q + model.N_JOINTS],
            qd_a=b[lay.qd : lay.qd + model.N_JOINTS],
            tau=tau,
            foot_world=b[lay.feet : lay.feet + 12].reshape(4, 3),
            contact_force=b[lay.force : lay.force + 12].reshape(4, 3),
            contact_point=point,
            in_contact=in_contact,
            non_foot_contact=bool(b[lay.non_foot]),
            body_height=float(x_b[2] - self.ground_height(x_b[0], x_b[1])),
        )

    def _read_state(self) -> MeasuredState:
        """Read the state; the contacts in plain Python floats over the few contacts, each
        contact array of MuJoCo read once (numpy calls on 3-vectors dominate the cost otherwise),
        in the operations and order of their numpy form (``f_world = f_local @ frame``: the
        left-to-right sums of products, the same bits). With the compiled read:
        :meth:`_read_state_native`."""
        if self._native is not None:
            return self._read_state_native()
        d = self._data
        body, qvel = self._body, self._qvel
        pos = self._xpos[body].copy()
        R = self._xmat[body].reshape(3, 3).copy()
        if self._fixed:
            v, omega = np.zeros(3), np.zeros(3)
        else:
            v = qvel[:3].copy()
            omega = R @ qvel[3:6]
        feet = self._site_xpos[self._sites]  # fancy indexing: a copy
        force = [[0.0, 0.0, 0.0] for _ in range(4)]
        point_sum = [[0.0, 0.0, 0.0] for _ in range(4)]
        normal_sum = [0.0] * 4
        non_foot = False
        ncon = d.ncon
        if ncon:
            con = d.contact
            geoms = con.geom.tolist()
            adrs = con.efc_address.tolist()
            frames = con.frame.tolist()  # rows: normal (geom1 -> geom2), two tangents
            mids, dists = con.pos.tolist(), con.dist.tolist()
            valid = self._contacts_valid
            forces = self._contact_forces(ncon, adrs) if valid else [None] * ncon
            ground, foot_leg = self._ground_geoms, self._foot_geom_to_leg
            for i, (g1, g2) in enumerate(geoms):
                ground_first = g1 in ground
                leg = foot_leg.get(g2 if ground_first else g1)
                other = g1 if ground_first else g2
                f_local = forces[i]
                if leg is None or other not in ground:
                    # body, upper leg, shin, or the robot on itself: a fall where it touches
                    if not non_foot:
                        fn = f_local[0] if f_local is not None else 0.0
                        non_foot = touches(dists[i], fn)
                    continue
                if f_local is None:
                    continue
                fa, fb, fc = f_local
                n0, n1, n2, t0, t1, t2, s0, s1, s2 = frames[i]
                w0 = fa * n0 + fb * t0 + fc * s0  # f_local @ frame: force of geom1 on geom2
                w1 = fa * n1 + fb * t1 + fc * s1
                w2 = fa * n2 + fb * t2 + fc * s2
                f = force[leg]
                if ground_first:
                    f[0], f[1], f[2] = f[0] + w0, f[1] + w1, f[2] + w2
                else:
                    f[0], f[1], f[2] = f[0] - w0, f[1] - w1, f[2] - w2
                if fa > 0.0:
                    # the ground's surface point: the contact's midpoint moved half the distance
                    half = (-0.5 if ground_first else 0.5) * dists[i]
                    m0, m1, m2 = mids[i]
                    p = point_sum[leg]
                    p[0] += fa * (m0 + half * n0)
                    p[1] += fa * (m1 + half * n1)
                    p[2] += fa * (m2 + half * n2)
                    normal_sum[leg] += fa
        point = []
        for (fx, fy, _), p, total in zip(feet.tolist(), point_sum, normal_sum, strict=True):
            if total > 0.0:
                point.append((p[0] / total, p[1] / total, p[2] / total))
            else:  # airborne: foot centre projected onto the ground below it
                point.append((fx, fy, self.ground_height(fx, fy)))
        return MeasuredState(
            t=self._t,
            x_b=pos,
            R_b=R,
            v_b=v,
            omega_b=omega,
            q_a=self._qpos[self._qadr],  # fancy indexing: copies
            qd_a=qvel[self._vadr],
            tau=self._tau,  # a fresh array each period, never written: shared, read-only
            foot_world=feet,
            contact_force=np.array(force),
            contact_point=np.array(point),
            in_contact=np.array([n > 0.0 for n in normal_sum]),
            non_foot_contact=non_foot,
            body_height=float(pos[2] - self.ground_height(pos[0], pos[1])),
        )

    # ------------------------------------------------------------------ rendering
    def render(
        self, width: int = 640, height: int = 480, highlight_leg: str | None = None
    ) -> np.ndarray:
        """Image (height, width, 3) uint8 of the robot as :meth:`World.render` draws it: a PyBullet
        world of the same configuration and terrain is posed in this world's state and drawn by
        its TinyRenderer (MuJoCo's own renderer needs an OpenGL context, which a headless machine
        may not have), so the pictures of both engines are alike."""
        if self._twin is None:
            if self._robot_description is None:
                self._twin = World(self.config, terrain=self.terrain)
            else:  # the World scales the LittleDog configuration itself
                self._twin = World(self._unscaled_config, terrain=self.terrain,
                                   robot=self._robot_description)  # fmt: skip
        snap = self.snapshot()
        if self._fixed:
            self._twin.fix_base(float(self.state().x_b[2]))
        self._twin.restore(snap)
        return self._twin.render(width, height, highlight_leg=highlight_leg)
