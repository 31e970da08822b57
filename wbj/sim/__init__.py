"""PyBullet simulation of LittleDog: spring-damper ground, PD position servos, measured state."""

from wbj.sim.config import DEFAULT_CONFIG, SimConfig
from wbj.sim.state import MeasuredState
from wbj.sim.world import World, urdf_path

__all__ = ["DEFAULT_CONFIG", "MeasuredState", "SimConfig", "World", "urdf_path"]
