"""The paper's three controllers as one task hierarchy with interchangeable ``q'_ref``.

See ``docs/control_law.md`` for the exact law; :func:`make_tick` gives the generated tick.
"""

from wbj.controllers.gains import DEFAULT_GAINS, ControllerGains
from wbj.controllers.tick import CONTROLLERS, PACKED_SIZE, Tick, TickOutput, make_tick, pack, unpack

__all__ = [
    "CONTROLLERS",
    "DEFAULT_GAINS",
    "PACKED_SIZE",
    "ControllerGains",
    "Tick",
    "TickOutput",
    "make_tick",
    "pack",
    "unpack",
]
