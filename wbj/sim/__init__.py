"""The simulated LittleDog: spring-damper ground, stiff position servos, point feet, terrain,
measured state; one world interface with two engines behind it (PyBullet, the default, and
MuJoCo; :func:`make_world`)."""

from wbj.sim.config import DEFAULT_CONFIG, SimConfig
from wbj.sim.engines import DEFAULT_ENGINE, ENGINES, AnyWorld, check_engine, make_world
from wbj.sim.mujoco_world import MujocoWorld, mjcf_path
from wbj.sim.state import MeasuredState
from wbj.sim.world import Terrain, TerrainBox, World, WorldSnapshot, urdf_path

__all__ = [
    "DEFAULT_CONFIG",
    "DEFAULT_ENGINE",
    "ENGINES",
    "AnyWorld",
    "MeasuredState",
    "MujocoWorld",
    "SimConfig",
    "Terrain",
    "TerrainBox",
    "World",
    "WorldSnapshot",
    "check_engine",
    "make_world",
    "mjcf_path",
    "urdf_path",
]
