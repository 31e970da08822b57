"""PyBullet simulation of LittleDog: spring-damper ground, stiff position servos, point feet,
terrain, measured state."""

from wbj.sim.config import DEFAULT_CONFIG, SimConfig
from wbj.sim.state import MeasuredState
from wbj.sim.world import Terrain, TerrainBox, World, WorldSnapshot, urdf_path

__all__ = [
    "DEFAULT_CONFIG",
    "MeasuredState",
    "SimConfig",
    "Terrain",
    "TerrainBox",
    "World",
    "WorldSnapshot",
    "urdf_path",
]
