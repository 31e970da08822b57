"""The simulated LittleDog: spring-damper ground, stiff position servos, point feet, terrain,
measured state; one world interface with two engines behind it (PyBullet, the default, and
MuJoCo; :func:`make_world`)."""

from wbj.sim.config import DEFAULT_CONFIG, SimConfig
from wbj.sim.engines import DEFAULT_ENGINE, ENGINES, AnyWorld, check_engine, make_world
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


def __getattr__(name: str):
    """``MujocoWorld`` and ``mjcf_path`` on first use: MuJoCo is imported only when needed."""
    if name in ("MujocoWorld", "mjcf_path"):
        from wbj.sim import mujoco_world

        return getattr(mujoco_world, name)
    raise AttributeError(f"module 'wbj.sim' has no attribute {name!r}")
