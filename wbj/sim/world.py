"""The PyBullet world: LittleDog on a spring-damper ground (flat, or with terrain), driven by
stiff position servos (or, as a variant, compliant PD servos).

One :class:`World` owns one PyBullet DIRECT client, so several worlds can run in one process.
Conventions (SI units, world axes, z up): ``q_a`` and every ``(12,)`` array follow
``wbj.model.JOINT_NAMES``; rows of ``(4, 3)`` arrays follow ``wbj.LEGS``.
"""

from __future__ import annotations

import ctypes
import math
import tempfile
from collections.abc import Sequence
from importlib import resources
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING, NamedTuple, Protocol

import numpy as np

from wbj import model, native
from wbj.io import write_text
from wbj.sim._pybullet import pybullet as pb
from wbj.sim.config import DEFAULT_CONFIG, SimConfig
from wbj.sim.robot_model import SimRobot, robot_config, sim_robot
from wbj.sim.state import MeasuredState, over_ground, touches

if TYPE_CHECKING:
    from wbj.robots import Robot

_LEG_SLICES = tuple(model.leg_slice(leg) for leg in model.LEGS)
_FLOAT = np.dtype(float)  # float64, the dtype of a command array
_JOINTS_SHAPE = (model.N_JOINTS,)
_HIGHLIGHT_RGBA = (0.9, 0.1, 0.1, 1.0)
_GROUND_RGBA = (0.62, 0.72, 0.55, 1.0)


def urdf_path(foot: str = "point") -> Path:
    """Path of the LittleDog URDF of the ``foot`` variant (``"point"`` or ``"ball"``) shipped
    inside the installed ``wbj`` package."""
    if foot not in model.URDF_FILES:
        raise ValueError(f"unknown foot {foot!r}; choose one of {tuple(model.URDF_FILES)}")
    return Path(str(resources.files("wbj") / "assets" / model.URDF_FILES[foot]))


class TerrainBox(NamedTuple):
    """One static box of a terrain, world frame [m]; the world gives it the ground's contact
    stiffness, damping and friction."""

    centre: tuple[float, float, float]  # [m]
    half_extents: tuple[float, float, float]  # [m]
    rgba: tuple[float, float, float, float]  # colour [-]


class Terrain(Protocol):
    """Static ground geometry besides the plane z = 0 (for example a grid of blocks), as data.

    ``boxes`` lists the static boxes every engine builds (foot contacts with any of them count as
    ground contacts, like the plane's). ``height_at`` is the terrain's top surface [m] at a world
    point (used to put the feet on it at a reset).
    """

    def boxes(self) -> Sequence[TerrainBox]: ...

    def height_at(self, x: float, y: float) -> float: ...


def urdf_for(config: SimConfig) -> Path:
    """The URDF ``config`` loads: the shipped file of ``config.foot`` or, with
    ``config.foot_radius_m``, the point-foot file with every foot sphere (visual and collision)
    set to that radius, written once (atomically) into a cache directory and reused."""
    if config.foot_radius_m is None:
        return urdf_path(config.foot)
    source = urdf_path("point")
    old = f'<sphere radius="{model.FOOT_RADII["point"]:.6g}"/>'
    new = f'<sphere radius="{config.foot_radius_m:.6g}"/>'
    text = source.read_text()
    if text.count(old) != 2 * len(model.LEGS):
        raise RuntimeError(f"{source} does not have one visual and one collision sphere per foot")
    cache = Path(tempfile.gettempdir()) / "wbj-urdf"
    path = cache / f"littledog_r{config.foot_radius_m:.6g}.urdf"
    wanted = text.replace(old, new)
    if not path.exists() or path.read_text() != wanted:
        cache.mkdir(parents=True, exist_ok=True)
        write_text(path, wanted)
    return path


def _quat_to_matrix(quat: tuple[float, float, float, float]) -> np.ndarray:
    """World-from-frame rotation (3, 3) from a PyBullet quaternion ``(x, y, z, w)``."""
    return np.array(pb.getMatrixFromQuaternion(quat)).reshape(3, 3)


class WorldSnapshot(NamedTuple):
    """The dynamic state of a :class:`World`'s robot (picklable): :meth:`World.snapshot`."""

    base_position: tuple[float, ...]  # (3,) [m]
    base_orientation: tuple[float, ...]  # (4,) quaternion (x, y, z, w)
    base_linear_velocity: tuple[float, ...]  # (3,) [m/s]
    base_angular_velocity: tuple[float, ...]  # (3,) [rad/s]
    q: tuple[float, ...]  # (12,) [rad]
    qd: tuple[float, ...]  # (12,) [rad/s]
    q_hold: tuple[float, ...]  # (12,) [rad] the servo command held by settle()
    step_count: int  # control periods since the reset
    substep_count: int  # physics steps since the reset


class World:
    """A LittleDog simulation in its own PyBullet DIRECT client.

    Typical use::

        with World() as world:
            world.reset()                 # nominal posture, feet just touching the ground
            world.settle(0.5)             # [s] let the ground spring take the load
            for _ in range(1000):         # one 1 ms control period per step
                s = world.state()
                world.step(q_cmd, qd_cmd)

    Servo per joint (``config.servo``, see :class:`~wbj.sim.config.SimConfig`): ``"position"``
    drives ``q'`` to ``qd_cmd + servo_bandwidth (q_cmd - q)`` within the torque limit, inside the
    contact solver; ``"pd"`` applies ``tau = k (q_cmd - q) + b (qd_cmd - qd)`` clipped at the
    limit, its damping evaluated implicitly for legs off the ground.
    """

    def __init__(
        self,
        config: SimConfig = DEFAULT_CONFIG,
        urdf: str | Path | None = None,
        terrain: Terrain | None = None,
        robot: Robot | None = None,
    ) -> None:
        """Connect a DIRECT client, build the ground (the plane z = 0, plus ``terrain``'s bodies)
        and load the robot of ``config.foot`` (or ``urdf``), then reset it.

        ``robot`` (a :class:`wbj.robots.Robot`; ``None``: LittleDog's committed model): its
        generated simulation URDF is loaded, and ``config`` (a LittleDog configuration) is
        scaled to it (:func:`wbj.sim.robot_model.robot_config`; ``self.config`` is the scaled
        one). Its thighs never collide with its body (vendors' shapes overlap at the hip; the
        generated MJCF excludes the same pairs)."""
        self.sim_robot: SimRobot = sim_robot(robot)
        if robot is not None:
            if config.foot != "point" or config.foot_radius_m is not None:
                raise ValueError("a robot's generated model has point feet only: config.foot "
                                 "must be 'point' and foot_radius_m None")  # fmt: skip
            config = robot_config(config, robot)
            if urdf is None:
                urdf = self.sim_robot.urdf()
        self.config = config
        self._foot_point_rows = tuple(
            tuple(float(v) for v in row) for row in self.sim_robot.foot_points
        )
        self.terrain = terrain
        self._client = pb.connect(pb.DIRECT)
        if self._client < 0:
            raise RuntimeError("could not connect a PyBullet DIRECT client")
        self._closed = False
        cid = self._client
        pb.setGravity(0.0, 0.0, -config.gravity, physicsClientId=cid)
        pb.setPhysicsEngineParameter(
            fixedTimeStep=config.dt / config.servo_substeps,
            numSubSteps=0,
            numSolverIterations=config.solver_iterations,
            deterministicOverlappingPairs=1,
            physicsClientId=cid,
        )
        self._plane = self._make_ground()
        self._ground = {self._plane}
        if terrain is not None:
            for box in terrain.boxes():
                body = self._make_box(box)
                self._set_ground_dynamics(body)
                self._ground.add(body)
        path = str(urdf if urdf is not None else urdf_for(config))
        # Self-collision between every pair of links but a link and its parent (the upper and
        # lower leg share the knee); body and upper leg collide where geometry says so
        # (wbj.model.LEG_CYLINDERS). Any robot-robot contact is a non-foot contact.
        flags = (
            pb.URDF_USE_INERTIA_FROM_FILE
            | pb.URDF_USE_SELF_COLLISION
            | pb.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT
        )
        self._robot = pb.loadURDF(path, [0.0, 0.0, 0.5], flags=flags, physicsClientId=cid)
        self._map_joints()
        self._filter_thighs()
        self._set_dynamics()
        self._scale_masses()
        self._k = np.array(config.servo_stiffness)
        self._b = np.array(config.servo_damping)
        self._tau_max = np.array(config.torque_limit)
        self._tau_max_list = [float(t) for t in config.torque_limit]
        self._position_servo = config.servo == "position"
        # [m^2] a lower-leg contact within this squared distance of the foot centre is the foot's
        reach = config.foot_radius + self.sim_robot.scales.foot_contact_tolerance
        self._reach2 = reach * reach
        # Position servo: Bullet's motor drives qd to kd (qd_cmd - qd) + qd + kp (q_cmd - q) / h
        # per physics step h, i.e. with kd = 1 to qd_cmd + (kp / h) (q_cmd - q).
        h = config.dt / config.servo_substeps  # [s] physics step
        self._position_gains = [config.servo_bandwidth * h] * model.N_JOINTS
        self._velocity_gains = [1.0] * model.N_JOINTS
        # Servo delay (config.servo_delay): the position term from the angle delay steps ago
        self._delay = config.servo_delay_steps()
        self._q_past: list[np.ndarray] = []
        self._link_mass = np.array(
            [pb.getDynamicsInfo(self._robot, j, physicsClientId=cid)[0] for j in self._pb_joint]
        )  # (12,) [kg] mass of the child link of each joint
        self._g_vec = np.array([0.0, 0.0, -config.gravity])
        self._visual_colours: list[tuple[int, int, tuple[float, ...]]] = []  # (link, shape, rgba)
        per_link: dict[int, int] = {}
        for shape in pb.getVisualShapeData(self._robot, physicsClientId=cid):
            link = shape[1]
            per_link[link] = per_link.get(link, -1) + 1
            self._visual_colours.append((link, per_link[link], tuple(shape[7])))
        self._native = native.pybullet_state() if self._position_servo and not self._delay else None
        self._native_fresh = False  # the native block holds the last step's reads
        if self._native is not None:
            self._native_setup()
        self.reset()

    def _native_setup(self) -> None:
        """The compiled state read's blocks (:data:`wbj.native.PYBULLET_STATE`)."""
        lay = native.PYBULLET_STATE
        self._s = np.zeros(lay.s_size)
        c = self._c = np.zeros(lay.c_size)
        c[lay.foot_point : lay.foot_point + 12] = np.ravel(self._foot_point_rows)
        c[lay.reach2] = self._reach2
        n_links = 2 + max(self._foot_link_to_leg)  # entries link + 1 (the base is -1)
        link_leg = [-1] * n_links
        for link, leg in self._foot_link_to_leg.items():
            link_leg[link + 1] = leg
        ground = sorted(self._ground)
        self._m = np.array([model.N_JOINTS, n_links, len(ground), *link_leg, *ground],
                           dtype=np.int64)  # fmt: skip
        self._in_contact = np.zeros(4, dtype=bool)
        blocks = {lay.io_s: self._s, lay.io_c: self._c, lay.io_m: self._m,
                  lay.io_in_contact: self._in_contact}  # fmt: skip
        self._io_table = (ctypes.c_void_p * lay.io_size)(
            *(blocks[i].ctypes.data for i in range(lay.io_size))
        )
        self._io = ctypes.addressof(self._io_table)

    # ------------------------------------------------------------------ construction
    def _make_ground(self) -> int:
        cid = self._client
        collision = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=cid)
        # TinyRenderer does not draw planes: a thin box whose top face is z = 0 shows the ground.
        visual = pb.createVisualShape(
            pb.GEOM_BOX,
            halfExtents=[3.0, 3.0, 0.0005],
            visualFramePosition=[0.0, 0.0, -0.0005],
            rgbaColor=_GROUND_RGBA,
            physicsClientId=cid,
        )
        plane = pb.createMultiBody(0.0, collision, visual, physicsClientId=cid)
        self._set_ground_dynamics(plane)
        return plane

    def _make_box(self, box: TerrainBox) -> int:
        cid = self._client
        col = pb.createCollisionShape(
            pb.GEOM_BOX, halfExtents=box.half_extents, physicsClientId=cid
        )
        vis = pb.createVisualShape(
            pb.GEOM_BOX, halfExtents=box.half_extents, rgbaColor=box.rgba, physicsClientId=cid
        )
        return pb.createMultiBody(0.0, col, vis, basePosition=box.centre, physicsClientId=cid)

    def _set_ground_dynamics(self, body: int) -> None:
        """Friction of a ground body; its stiffness stays Bullet's rigid default, in series with
        the feet's spring-damper, so the contact is the feet's."""
        pb.changeDynamics(
            body,
            -1,
            lateralFriction=self.config.ground_friction,
            restitution=self.config.restitution,
            rollingFriction=self.config.rolling_friction,
            spinningFriction=self.config.spinning_friction,
            physicsClientId=self._client,
        )

    def _scale_masses(self) -> None:
        """Scale the body's and the leg links' mass and inertia by ``config.body_mass_scale`` and
        ``config.leg_mass_scale`` (a robot that differs from the model the controllers use)."""
        cid, robot, cfg = self._client, self._robot, self.config
        for link, scale in [(-1, cfg.body_mass_scale)] + [(j, cfg.leg_mass_scale)
                                                          for j in self._pb_joint]:  # fmt: skip
            if scale == 1.0:
                continue
            info = pb.getDynamicsInfo(robot, link, physicsClientId=cid)
            pb.changeDynamics(
                robot, link, mass=info[0] * scale,
                localInertiaDiagonal=[v * scale for v in info[2]], physicsClientId=cid,
            )  # fmt: skip

    def _filter_thighs(self) -> None:
        """No collision between the body and a thigh link (a robot's, not LittleDog's)."""
        thighs = set(self.sim_robot.thighs)
        for j in range(pb.getNumJoints(self._robot, physicsClientId=self._client)):
            info = pb.getJointInfo(self._robot, j, physicsClientId=self._client)
            if info[12].decode() in thighs:
                pb.setCollisionFilterPair(self._robot, self._robot, -1, j, 0,
                                          physicsClientId=self._client)  # fmt: skip

    def _map_joints(self) -> None:
        """Map PyBullet joint indices to ``JOINT_NAMES`` order, by name."""
        cid, robot = self._client, self._robot
        by_name: dict[str, int] = {}
        for j in range(pb.getNumJoints(robot, physicsClientId=cid)):
            info = pb.getJointInfo(robot, j, physicsClientId=cid)
            by_name[info[1].decode()] = j
        names = self.sim_robot.joint_names
        missing = [name for name in names if name not in by_name]
        if missing:
            raise RuntimeError(f"URDF lacks joints {missing}")
        self._pb_joint = [by_name[name] for name in names]  # (12,) PyBullet indices
        self._axis_local = np.array(
            [pb.getJointInfo(robot, j, physicsClientId=cid)[13] for j in self._pb_joint]
        )  # (12, 3) joint axes in the child link frame
        # In PyBullet the child link of joint j has link index j; the lower leg is the knee's child.
        self._foot_link = [self._pb_joint[3 * i + 2] for i in range(4)]
        self._foot_link_to_leg = {link: i for i, link in enumerate(self._foot_link)}

    def _set_dynamics(self) -> None:
        cid, robot, cfg = self._client, self._robot, self.config
        pb.changeDynamics(
            robot, -1, linearDamping=cfg.link_damping, angularDamping=cfg.link_damping,
            physicsClientId=cid,
        )  # fmt: skip
        for j in self._pb_joint:
            pb.changeDynamics(
                robot, j, linearDamping=cfg.link_damping, angularDamping=cfg.link_damping,
                jointDamping=0.0, physicsClientId=cid,
            )  # fmt: skip
        for link in self._foot_link:
            pb.changeDynamics(
                robot,
                link,
                lateralFriction=cfg.foot_friction,
                restitution=cfg.restitution,
                rollingFriction=cfg.rolling_friction,
                spinningFriction=cfg.spinning_friction,
                contactStiffness=cfg.contact_stiffness,
                contactDamping=cfg.contact_damping,
                frictionAnchor=int(cfg.friction_anchor),
                physicsClientId=cid,
            )
        # PyBullet's default velocity motors hold every joint: release them, drive torques.
        pb.setJointMotorControlArray(
            robot, self._pb_joint, pb.VELOCITY_CONTROL, forces=[0.0] * model.N_JOINTS,
            physicsClientId=cid,
        )  # fmt: skip

    # ------------------------------------------------------------------ lifecycle
    @property
    def client(self) -> int:
        """PyBullet client id (for read-only inspection, e.g. in tests)."""
        return self._client

    @property
    def robot(self) -> int:
        """PyBullet body id of the robot."""
        return self._robot

    @property
    def plane(self) -> int:
        """PyBullet body id of the ground."""
        return self._plane

    @property
    def t(self) -> float:
        """[s] simulated time since the last reset."""
        return self._t

    def close(self) -> None:
        """Disconnect the PyBullet client; the world is unusable afterwards. Idempotent."""
        if not self._closed:
            pb.disconnect(physicsClientId=self._client)
            self._closed = True

    def __enter__(self) -> World:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:  # interpreter shutdown: pybullet may already be gone
            pass

    # ------------------------------------------------------------------ reset
    def reset(self, q_a: np.ndarray | None = None) -> MeasuredState:
        """Place the robot: body level at x = y = 0, joints at ``q_a`` (12,) [rad] (default: the
        robot's standing posture), zero velocities, base height such that the lowest foot sphere
        just touches the ground (z = 0).

        The servos then hold ``q_a`` until the next :meth:`step`. Returns the state.
        """
        q = self._check(self.sim_robot.q_nominal if q_a is None else q_a, "q_a")
        cid, robot = self._client, self._robot
        pb.resetBasePositionAndOrientation(robot, [0, 0, 0], [0, 0, 0, 1], physicsClientId=cid)
        for k, j in enumerate(self._pb_joint):
            pb.resetJointState(robot, j, float(q[k]), 0.0, physicsClientId=cid)
        feet = self._foot_centres(compute_fk=True)
        z0 = self.config.foot_radius + max(
            self.ground_height(f[0], f[1]) - f[2] for f in feet
        )  # [m] base height at which the lowest foot (over its ground) just touches
        pb.resetBasePositionAndOrientation(robot, [0, 0, z0], [0, 0, 0, 1], physicsClientId=cid)
        pb.resetBaseVelocity(robot, [0, 0, 0], [0, 0, 0], physicsClientId=cid)
        # Refresh PyBullet's cached link transforms at the new base pose.
        pb.getLinkStates(robot, self._pb_joint, computeForwardKinematics=True, physicsClientId=cid)
        self._step_count = 0
        self._substep_count = 0
        self._mass_cache: tuple[int, list[tuple[np.ndarray, np.ndarray]]] | None = None
        self._t = 0.0
        self._q_hold = q.copy()
        self._q = q.copy()
        self._q_past = []
        self._qd = np.zeros(model.N_JOINTS)
        self._tau = np.zeros(model.N_JOINTS)
        self._contacts: tuple = ()
        self._classified: tuple[list, list] | None = None  # _classify()'s, for _contacts
        # four bools, each foot on the ground: for the pd servo's implicit swing damping (the
        # position servo's steps do not update it)
        self._foot_down = self._feet_touching(self._foot_centres(compute_fk=False))
        self._state: MeasuredState | None = None
        self._native_fresh = False
        return self.state()

    def fix_base(self, height: float = 0.4) -> None:
        """Put the body level at ``(0, 0, height)`` [m] and weld it to the world (a test stand):
        the legs then swing freely in the air. Joint angles and servo command are kept."""
        cid, robot = self._client, self._robot
        pb.resetBasePositionAndOrientation(robot, [0, 0, height], [0, 0, 0, 1], physicsClientId=cid)
        pb.resetBaseVelocity(robot, [0, 0, 0], [0, 0, 0], physicsClientId=cid)
        pb.createConstraint(
            robot, -1, -1, -1, pb.JOINT_FIXED, [0, 0, 0], [0, 0, 0], [0, 0, height],
            physicsClientId=cid,
        )  # fmt: skip
        self._foot_down = self._feet_touching(self._foot_centres(compute_fk=True))
        self._contacts = ()
        self._classified = None
        self._state = None
        self._native_fresh = False

    # ------------------------------------------------------------------ state transfer
    def snapshot(self) -> WorldSnapshot:
        """The dynamic state of the robot, to :meth:`restore` in another world of the same config
        and terrain (for example a planning simulation of one step)."""
        cid, robot = self._client, self._robot
        pos, quat = pb.getBasePositionAndOrientation(robot, physicsClientId=cid)
        lin, ang = pb.getBaseVelocity(robot, physicsClientId=cid)
        return WorldSnapshot(
            tuple(pos), tuple(quat), tuple(lin), tuple(ang), tuple(self._q), tuple(self._qd),
            tuple(self._q_hold), self._step_count, self._substep_count,
        )  # fmt: skip

    def restore(self, snap: WorldSnapshot) -> MeasuredState:
        """Put the robot in the state of ``snap`` (base pose and velocity, joints, the servo's
        held command, the clock) and return the measured state. The contact solver's warm start
        is not carried over, so the next steps match the original world's to the solver's
        tolerance, not bitwise."""
        cid, robot = self._client, self._robot
        pb.resetBasePositionAndOrientation(robot, snap.base_position, snap.base_orientation,
                                           physicsClientId=cid)  # fmt: skip
        pb.resetBaseVelocity(robot, snap.base_linear_velocity, snap.base_angular_velocity,
                             physicsClientId=cid)  # fmt: skip
        for k, j in enumerate(self._pb_joint):
            pb.resetJointState(robot, j, snap.q[k], snap.qd[k], physicsClientId=cid)
        pb.getLinkStates(robot, self._pb_joint, computeForwardKinematics=True, physicsClientId=cid)
        pb.performCollisionDetection(physicsClientId=cid)
        self._contacts = pb.getContactPoints(bodyA=robot, physicsClientId=cid)
        self._classified = None
        self._foot_down = self._feet_down(-np.inf)  # after collision detection alone: no force yet
        self._q, self._qd = np.array(snap.q), np.array(snap.qd)
        self._q_past = []
        self._q_hold = np.array(snap.q_hold)
        self._tau = np.zeros(model.N_JOINTS)
        self._step_count, self._substep_count = snap.step_count, snap.substep_count
        self._t = self._step_count * self.config.dt
        self._mass_cache = None
        self._state = None
        self._native_fresh = False
        return self.state()

    def ground_height(self, x: float, y: float) -> float:
        """[m] height of the ground (the plane, or the terrain's top) at a world point."""
        if self.terrain is None:
            return 0.0
        return max(0.0, float(self.terrain.height_at(x, y)))

    def _feet_touching(self, feet: np.ndarray) -> list[bool]:
        """Four bools: foot spheres touching their ground geometrically (before any step)."""
        r = self.config.foot_radius
        return [bool(f[2] - r - self.ground_height(f[0], f[1]) <= 1e-6) for f in feet]

    # ------------------------------------------------------------------ stepping
    def step(self, q_cmd: np.ndarray, qd_cmd: np.ndarray) -> None:
        """Advance one control period ``config.dt`` [s] with servo commands ``q_cmd`` (12,) [rad]
        and ``qd_cmd`` (12,) [rad/s]. ``ValueError`` on a wrong shape or a non-finite value."""
        q_cmd = self._check(q_cmd, "q_cmd")
        qd_cmd = self._check(qd_cmd, "qd_cmd")
        self._advance(q_cmd, qd_cmd)

    def bare_step(self) -> None:
        """One engine step alone (no servo update, no state read): the floor a control period is
        timed against (:func:`wbj.timing.measure_period`)."""
        pb.stepSimulation(physicsClientId=self._client)

    def bare_period(self, q_cmd: list[float], qd_cmd: list[float]) -> None:
        """One control period's PyBullet calls alone, with none of the Python around them: the
        position servo's command ``q_cmd``, ``qd_cmd`` (12 floats each, [rad], [rad/s]), the
        engine step, and the reads a measured state needs (joint states, contact points, the
        feet's link states, the base's pose and velocity), their results dropped. The floor a
        period written natively around PyBullet would reach (:mod:`wbj.experiments.walk_cost`).

        The physics advances exactly as under :meth:`step` with the same command (the position
        servo without a delay), but the world's clock and measured state do not: use a world
        for this alone. ``ValueError`` unless ``config.servo`` is ``"position"`` with no delay."""
        if not self._position_servo or self._delay:
            raise ValueError("bare_period needs the position servo without a delay")
        cid, robot, joints = self._client, self._robot, self._pb_joint
        self._position_targets(q_cmd, qd_cmd)
        for _ in range(self.config.servo_substeps):
            pb.stepSimulation(physicsClientId=cid)
            pb.getJointStates(robot, joints, physicsClientId=cid)
            pb.getContactPoints(bodyA=robot, physicsClientId=cid)
        pb.getLinkStates(robot, self._foot_link, computeForwardKinematics=False,
                         physicsClientId=cid)  # fmt: skip
        pb.getBasePositionAndOrientation(robot, physicsClientId=cid)
        pb.getBaseVelocity(robot, physicsClientId=cid)
        self._state = None
        self._native_fresh = False

    def settle(self, duration: float, q_hold: np.ndarray | None = None) -> MeasuredState:
        """Run ``duration`` [s] with the servos holding ``q_hold`` (12,) [rad] at zero velocity
        (default: the last commanded posture, or the reset posture). Returns the final state."""
        if not (np.isfinite(duration) and duration >= 0):
            raise ValueError(f"duration must be finite and >= 0 [s], got {duration}")
        q = self._q_hold if q_hold is None else self._check(q_hold, "q_hold")
        zero = np.zeros(model.N_JOINTS)
        for _ in range(round(duration / self.config.dt)):
            self._advance(q, zero)
        return self.state()

    def _advance(self, q_cmd: np.ndarray, qd_cmd: np.ndarray) -> None:
        if self._native is not None:
            self._advance_native(q_cmd, qd_cmd)
            return
        self._native_fresh = False
        cid, robot, joints = self._client, self._robot, self._pb_joint
        n_sub = self.config.servo_substeps
        position = self._position_servo
        tau_sum = np.zeros(model.N_JOINTS)  # [N m] summed over the physics steps
        if position and not self._delay:  # the motor's targets hold for the whole period
            self._position_targets(q_cmd.tolist(), qd_cmd.tolist())
        for _ in range(n_sub):
            if position and self._delay:
                self._delayed_servo(q_cmd, qd_cmd)
            elif not position:
                tau = self._pd_torque(q_cmd, qd_cmd)
                pb.setJointMotorControlArray(
                    robot, joints, pb.TORQUE_CONTROL, forces=tau.tolist(), physicsClientId=cid
                )
            pb.stepSimulation(physicsClientId=cid)
            self._substep_count += 1
            js = pb.getJointStates(robot, joints, physicsClientId=cid)
            q, qd, _, motor = zip(*js, strict=True)
            self._q = np.array(q)
            self._qd = np.array(qd)
            tau_sum += motor if position else tau
            self._contacts = pb.getContactPoints(bodyA=robot, physicsClientId=cid)
            self._classified = None
            if position:  # classified now all the same (the state read shares it)
                self._classify()
            else:  # the feet down: only the pd servo's implicit swing damping asks
                self._foot_down = self._feet_down(0.0)
        self._step_count += 1
        self._t = self._step_count * self.config.dt
        self._q_hold = q_cmd
        # the mean torque over the period (impulse / dt); x / 1 is x
        self._tau = tau_sum if n_sub == 1 else tau_sum / n_sub
        self._state = None

    def _advance_native(self, q_cmd: np.ndarray, qd_cmd: np.ndarray) -> None:
        """:meth:`_advance` for the undelayed position servo with the reads assembled by
        ``wbj/native/pybullet_state.c`` (bitwise the Python form's): the joints after every
        physics step, the feet and contacts after the last (reading them is free of side
        effects, and the state takes the last step's)."""
        cid, robot, joints = self._client, self._robot, self._pb_joint
        n_sub = self.config.servo_substeps
        nat, io = self._native, self._io
        self._position_targets(q_cmd.tolist(), qd_cmd.tolist())
        for i in range(n_sub):
            pb.stepSimulation(physicsClientId=cid)
            self._substep_count += 1
            nat.joints(pb.getJointStates(robot, joints, physicsClientId=cid), io, i == 0)
        self._contacts = pb.getContactPoints(bodyA=robot, physicsClientId=cid)
        links = pb.getLinkStates(robot, self._foot_link, computeForwardKinematics=False,
                                 physicsClientId=cid)  # fmt: skip
        nat.contacts(self._contacts, links, io)
        self._classified = None  # _classify() recomputes it on demand
        pos, quat = pb.getBasePositionAndOrientation(robot, physicsClientId=cid)
        lin, ang = pb.getBaseVelocity(robot, physicsClientId=cid)
        nat.base(pos, quat, lin, ang, io)
        lay, b = native.PYBULLET_STATE, self._s.copy()  # this period's reads, read-only
        b.setflags(write=False)
        self._read = b
        self._read_in_contact = self._in_contact.copy()
        self._read_in_contact.setflags(write=False)
        self._q = b[lay.q : lay.q + model.N_JOINTS]
        self._qd = b[lay.qd : lay.qd + model.N_JOINTS]
        tau = b[lay.tau : lay.tau + model.N_JOINTS]
        if n_sub != 1:
            tau = tau / n_sub
            tau.setflags(write=False)
        self._tau = tau
        self._step_count += 1
        self._t = self._step_count * self.config.dt
        self._q_hold = q_cmd
        self._native_fresh = True
        self._state = None

    def _position_targets(self, q_cmd: list[float], qd_cmd: list[float]) -> None:
        """The undelayed position servo's targets (12 floats each, [rad], [rad/s]), held by the
        motors until the next command."""
        pb.setJointMotorControlArray(
            self._robot, self._pb_joint, pb.POSITION_CONTROL, targetPositions=q_cmd,
            targetVelocities=qd_cmd, positionGains=self._position_gains,
            velocityGains=self._velocity_gains, forces=self._tau_max_list,
            physicsClientId=self._client,
        )  # fmt: skip

    def _classify(self) -> tuple[list[tuple[float, float, float]], list[int | None]]:
        """The foot centres (four ``(x, y, z)`` [m], ``LEGS`` order) and, per contact of the last
        contact set (PyBullet contact points of the robot as body A), the leg whose *foot* makes
        it with the ground, or ``None``: a contact on a lower-leg link counts as the foot's only
        within the foot radius plus ``model.FOOT_CONTACT_TOLERANCE`` of the foot centre (the
        rest of that link is the shin, ``model.LEG_CYLINDERS``). Computed once per contact set
        (the servo's contact test and the state read share it)."""
        if self._classified is None:
            feet = self._foot_rows(compute_fk=False)
            link_leg, ground, reach2 = self._foot_link_to_leg, self._ground, self._reach2
            legs: list[int | None] = []
            for c in self._contacts:
                leg = link_leg.get(c[3])
                if leg is not None:
                    if c[2] in ground:
                        f, p = feet[leg], c[5]
                        dx, dy, dz = p[0] - f[0], p[1] - f[1], p[2] - f[2]
                        if not dx * dx + dy * dy + dz * dz <= reach2:
                            leg = None
                    else:
                        leg = None
                legs.append(leg)
            self._classified = (feet, legs)
        return self._classified

    def _feet_down(self, min_force: float) -> list[bool]:
        """Four bools: each foot has a ground contact of normal force above ``min_force`` [N] in
        the last contact set."""
        down = [False] * 4
        if self._contacts:
            for c, leg in zip(self._contacts, self._classify()[1], strict=True):
                if leg is not None and c[9] > min_force:
                    down[leg] = True
        return down

    def _delayed_servo(self, q_cmd: np.ndarray, qd_cmd: np.ndarray) -> None:
        """The position servo with a delay in its loop: drive ``q'`` to
        ``qd_cmd + servo_bandwidth (q_cmd - q(t - delay))`` within the torque limit (the motor's
        velocity constraint alone, position gain 0)."""
        self._q_past.append(self._q.copy())
        if len(self._q_past) > self._delay + 1:
            self._q_past.pop(0)
        q_seen = self._q_past[0]  # the oldest kept: delay steps ago (the first angle early on)
        target = qd_cmd + self.config.servo_bandwidth * (q_cmd - q_seen)
        pb.setJointMotorControlArray(
            self._robot, self._pb_joint, pb.POSITION_CONTROL, targetPositions=self._q.tolist(),
            targetVelocities=target.tolist(), positionGains=[0.0] * model.N_JOINTS,
            velocityGains=self._velocity_gains, forces=self._tau_max_list,
            physicsClientId=self._client,
        )  # fmt: skip

    def _pd_torque(self, q_cmd: np.ndarray, qd_cmd: np.ndarray) -> np.ndarray:
        """The "pd" servo's torques (12,) [N m] for the current physics step, clipped."""
        tau = self._k * (q_cmd - self._q) + self._b * (qd_cmd - self._qd)
        if self.config.implicit_swing_damping and not all(self._foot_down):
            tau = self._implicit_swing(tau, q_cmd, qd_cmd)
        return np.clip(tau, -self._tau_max, self._tau_max)

    def _implicit_swing(self, tau: np.ndarray, q_cmd: np.ndarray, qd_cmd: np.ndarray) -> np.ndarray:
        """Servo torques of the legs off the ground with the damping evaluated implicitly.

        Per swing leg, with its (3, 3) joint-space inertia ``M`` (body held fixed) and gravity
        generalized force ``G`` (3,): ``(M + dt B) qd+ = M qd + dt (K (q_cmd - q) + B qd_cmd + G)``,
        ``tau = K (q_cmd - q) + B (qd_cmd - qd+)`` [N m].
        """
        cid, robot = self._client, self._robot
        dt = self.config.dt / self.config.servo_substeps  # [s] physics step
        q, qd = self._q, self._qd
        cached = self._mass_cache
        if cached is None or self._substep_count - cached[0] >= self.config.swing_inertia_period:
            q_pb = np.empty(model.N_JOINTS)  # joint angles in PyBullet order
            q_pb[self._pb_joint] = q
            mass = np.array(pb.calculateMassMatrix(robot, q_pb.tolist(), physicsClientId=cid))
            # per leg: its (3, 3) block M and the implicit system's matrix M + dt B
            legs = []
            for sl in _LEG_SLICES:
                pbi = np.array(self._pb_joint[sl]) + 6  # floating base: 6 base dofs first
                m_leg = mass[np.ix_(pbi, pbi)]
                legs.append((m_leg, m_leg + dt * np.diag(self._b[sl])))
            cached = self._mass_cache = (self._substep_count, legs)
        tau = tau.copy()
        g0 = self.config.gravity
        for i, sl in enumerate(_LEG_SLICES):
            if self._foot_down[i]:
                continue
            links = pb.getLinkStates(robot, self._pb_joint[sl], physicsClientId=cid)
            m_leg, implicit = cached[1][i]
            # Gravity generalized force on joint a: sum over the links l distal to it of
            # m_l g . (axis_a x (c_l - o_a)) = -g0 m_l (axis_x r_y - axis_y r_x), g = (0, 0, -g0).
            grav = np.zeros(3)
            for a in range(3):
                rot = pb.getMatrixFromQuaternion(links[a][5])  # row-major world-from-link
                ax_l = self._axis_local[sl.start + a]
                ax = rot[0] * ax_l[0] + rot[1] * ax_l[1] + rot[2] * ax_l[2]
                ay = rot[3] * ax_l[0] + rot[4] * ax_l[1] + rot[5] * ax_l[2]
                ox, oy = links[a][4][0], links[a][4][1]
                total = 0.0
                for link in range(a, 3):
                    cx, cy = links[link][0][0], links[link][0][1]
                    total += self._link_mass[sl.start + link] * (ax * (cy - oy) - ay * (cx - ox))
                grav[a] = -g0 * total
            k, b = self._k[sl], self._b[sl]
            e = q_cmd[sl] - q[sl]
            rhs = m_leg @ qd[sl] + dt * (k * e + b * qd_cmd[sl] + grav)
            qd_next = np.linalg.solve(implicit, rhs)
            tau[sl] = k * e + b * (qd_cmd[sl] - qd_next)
        return tau

    # ------------------------------------------------------------------ state
    def state(self) -> MeasuredState:
        """The measured state after the last period (see :class:`MeasuredState`)."""
        if self._state is None:
            self._state = self._read_state()
        return self._state

    def _foot_rows(self, compute_fk: bool) -> list[tuple[float, float, float]]:
        """Foot-sphere centres in the world, four ``(x, y, z)`` [m] in ``LEGS`` order."""
        links = pb.getLinkStates(
            self._robot, self._foot_link, computeForwardKinematics=compute_fk,
            physicsClientId=self._client,
        )  # fmt: skip
        rows = []
        for i, link in enumerate(links):
            rot = pb.getMatrixFromQuaternion(link[5])  # row-major world-from-link
            fx, fy, fz = self._foot_point_rows[i]
            ox, oy, oz = link[4]
            rows.append(
                (
                    ox + rot[0] * fx + rot[1] * fy + rot[2] * fz,
                    oy + rot[3] * fx + rot[4] * fy + rot[5] * fz,
                    oz + rot[6] * fx + rot[7] * fy + rot[8] * fz,
                )
            )
        return rows

    def _foot_centres(self, compute_fk: bool) -> np.ndarray:
        """(4, 3) [m] foot-sphere centres in the world, ``LEGS`` order."""
        return np.array(self._foot_rows(compute_fk))

    def _read_state_native(self) -> MeasuredState:
        """:meth:`_read_state` from the last step's reads, assembled by
        ``wbj/native/pybullet_state.c`` (bitwise the same)."""
        lay, b = native.PYBULLET_STATE, self._read
        in_contact = self._read_in_contact
        point = b[lay.point : lay.point + 12].reshape(4, 3)
        if self.terrain is not None:  # airborne feet over their ground (the plane's is 0)
            point = over_ground(point, in_contact, self.ground_height)
        x, y, z = b[lay.x_b : lay.x_b + 3].tolist()
        return MeasuredState._of_read_only(
            t=self._t,
            x_b=b[lay.x_b : lay.x_b + 3],
            R_b=b[lay.r_b : lay.r_b + 9].reshape(3, 3),
            v_b=b[lay.v_b : lay.v_b + 3],
            omega_b=b[lay.omega_b : lay.omega_b + 3],
            q_a=self._q,
            qd_a=self._qd,
            tau=self._tau,
            foot_world=b[lay.feet : lay.feet + 12].reshape(4, 3),
            contact_force=b[lay.force : lay.force + 12].reshape(4, 3),
            contact_point=point,
            in_contact=in_contact,
            non_foot_contact=bool(b[lay.non_foot]),
            body_height=z - self.ground_height(x, y),
        )

    def _read_state(self) -> MeasuredState:
        """Read the state with plain Python arithmetic on PyBullet's tuples (numpy calls on
        3-vectors dominate the cost otherwise); the contacts as :meth:`_classify` sorted them.
        Right after a step with the native reads: :meth:`_read_state_native`."""
        if self._native_fresh:
            return self._read_state_native()
        cid, robot = self._client, self._robot
        pos, quat = pb.getBasePositionAndOrientation(robot, physicsClientId=cid)
        lin, ang = pb.getBaseVelocity(robot, physicsClientId=cid)
        feet, legs = self._classify()
        per_leg: list[list[tuple]] = [[], [], [], []]  # each foot's contacts, in contact order
        non_foot = False
        for c, leg in zip(self._contacts, legs, strict=True):
            if leg is None:  # body, upper leg, shin, or the robot on itself
                if not non_foot and touches(c[8], c[9]):  # not a near miss inside the margin
                    non_foot = True
            else:
                per_leg[leg].append(c)
        force, point, in_contact = [], [], []
        for leg, contacts in enumerate(per_leg):
            if not contacts:  # airborne: foot centre projected onto the ground below it
                force.append((0.0, 0.0, 0.0))
                fx, fy, _ = feet[leg]
                point.append((fx, fy, self.ground_height(fx, fy)))
                in_contact.append(False)
                continue
            f0 = f1 = f2 = p0 = p1 = p2 = total = 0.0
            for c in contacts:
                # Force on the robot (body A): normal along contactNormalOnB (B -> A), friction
                # along the two lateral directions (sign checked in tests/test_sim_world.py,
                # test_friction_opposes_a_push).
                fn, n, t1, d1, t2, d2 = c[9], c[7], c[10], c[11], c[12], c[13]
                f0 += fn * n[0] + t1 * d1[0] + t2 * d2[0]
                f1 += fn * n[1] + t1 * d1[1] + t2 * d2[1]
                f2 += fn * n[2] + t1 * d1[2] + t2 * d2[2]
                if fn > 0.0:
                    pt = c[6]
                    p0 += fn * pt[0]
                    p1 += fn * pt[1]
                    p2 += fn * pt[2]
                    total += fn
            force.append((f0, f1, f2))
            if total > 0.0:  # the force-weighted mean of the contact points
                point.append((p0 / total, p1 / total, p2 / total))
            else:  # airborne: foot centre projected onto the ground below it
                fx, fy, _ = feet[leg]
                point.append((fx, fy, self.ground_height(fx, fy)))
            in_contact.append(total > 0.0)
        return MeasuredState(
            t=self._t,
            x_b=np.array(pos),
            R_b=_quat_to_matrix(quat),
            v_b=np.array(lin),
            omega_b=np.array(ang),
            q_a=self._q,  # fresh arrays each period, never written: shared, read-only
            qd_a=self._qd,
            tau=self._tau,
            foot_world=np.array(feet),
            contact_force=np.array(force),
            contact_point=np.array(point),
            in_contact=np.array(in_contact),
            non_foot_contact=non_foot,
            body_height=pos[2] - self.ground_height(pos[0], pos[1]),
        )

    # ------------------------------------------------------------------ rendering
    def render(
        self, width: int = 640, height: int = 480, highlight_leg: str | None = None
    ) -> np.ndarray:
        """Image (height, width, 3) uint8 from a camera at the robot's front (TinyRenderer), on the
        side of ``highlight_leg`` (front left without one).

        ``highlight_leg`` (a name in ``wbj.LEGS``, e.g. the swing leg) is drawn red.
        """
        if width <= 0 or height <= 0:
            raise ValueError(f"image size must be positive, got {width}x{height}")
        cid, robot = self._client, self._robot
        leg_links: set[int] = set()
        if highlight_leg is not None:
            i = model.leg_index(highlight_leg)
            leg_links = set(self._pb_joint[3 * i : 3 * i + 3])
            for link in leg_links:
                pb.changeVisualShape(
                    robot, link, shapeIndex=-1, rgbaColor=_HIGHLIGHT_RGBA, physicsClientId=cid
                )
        target = np.array(pb.getBasePositionAndOrientation(robot, physicsClientId=cid)[0])
        target[2] *= 0.6
        # [m] camera in front and above, on the side of the highlighted leg (front left without
        # one), so that a raised swing leg is not hidden behind the body
        side = -1.0 if highlight_leg is not None and highlight_leg[1] == "R" else 1.0
        ex, ey, ez = self.sim_robot.scales.camera_offset
        eye = target + np.array([ex, ey * side, ez])
        view = pb.computeViewMatrix(eye.tolist(), target.tolist(), [0, 0, 1], physicsClientId=cid)
        proj = pb.computeProjectionMatrixFOV(
            fov=45.0, aspect=width / height, nearVal=0.02, farVal=5.0, physicsClientId=cid
        )
        img = pb.getCameraImage(
            width, height, view, proj, renderer=pb.ER_TINY_RENDERER,
            lightDirection=[0.5, 0.8, 1.0], shadow=1, physicsClientId=cid,
        )  # fmt: skip
        for link, shape_index, rgba in self._visual_colours:
            if link in leg_links:
                pb.changeVisualShape(
                    robot, link, shapeIndex=shape_index, rgbaColor=rgba, physicsClientId=cid
                )
        rgba = np.asarray(img[2], dtype=np.uint8).reshape(height, width, 4)
        return np.ascontiguousarray(rgba[:, :, :3])

    # ------------------------------------------------------------------ validation
    @staticmethod
    def _check(value: np.ndarray, name: str) -> np.ndarray:
        """A float copy of ``value``; ``ValueError`` unless it is (12,) and finite.

        Fast path (a period's commands): a float64 (12,) array is copied, and its entries are
        all finite when their sum is (a NaN or an infinity makes the sum non-finite; only a sum
        that overflowed, or a non-finite one, takes the entry-by-entry test)."""
        if type(value) is np.ndarray and value.dtype is _FLOAT and value.shape == _JOINTS_SHAPE:
            arr = value.copy()
            if math.isfinite(sum(arr.tolist())):
                return arr
        else:
            arr = np.array(value, dtype=float)
        if arr.shape != (model.N_JOINTS,):
            raise ValueError(f"{name} must have shape ({model.N_JOINTS},), got {arr.shape}")
        if not np.isfinite(arr).all():
            bad = [model.JOINT_NAMES[k] for k in np.flatnonzero(~np.isfinite(arr))]
            raise ValueError(f"{name} must be finite; non-finite entries at {bad}")
        return arr
