"""The tick of a controller by name: :class:`~wbj.controllers.tick.Tick` for the generated
controllers, :class:`~wbj.controllers.hqp.HqpTick` for ``hqp`` (one place that knows both)."""

from __future__ import annotations

from collections.abc import Sequence

from wbj.controllers.gains import DEFAULT_GAINS, ControllerGains
from wbj.controllers.hqp import HqpTick
from wbj.controllers.tick import Tick, controller_name

__all__ = ["make_tick"]


def make_tick(
    controller: str, stance: Sequence[str], gains: ControllerGains = DEFAULT_GAINS, **kwargs
) -> Tick:
    """The tick of ``controller`` (a name in :data:`~wbj.controllers.ALL_CONTROLLERS`) for
    ``stance``; keywords ``R_ref``, ``q_0``, ``cob_offset`` (and ``dt``, ``v_max`` for ``hqp``).
    ``ValueError`` on an unknown controller or bad input."""
    if controller_name(controller) == "hqp":
        return HqpTick(controller, stance, gains, **kwargs)
    return Tick(controller, stance, gains, **kwargs)
