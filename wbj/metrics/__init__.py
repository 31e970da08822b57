"""Metrics on simulation logs: pure numpy functions, SI units, ``ValueError`` on bad input.

Every metric of a run is computed on the samples up to the fall (if any) and the end of the
commanded trajectory: see :func:`end_index` / :func:`truncate_at_fall`.
"""

from wbj.metrics.contact_events import ContactEvent, contact_events, contact_events_text
from wbj.metrics.falls import MAX_TILT, MIN_BODY_HEIGHT, Fall, body_tilt, detect_fall
from wbj.metrics.involvement import involvement, legs_not_in_task
from wbj.metrics.rotation import body_rotation_rms, rotation_angle
from wbj.metrics.slip import stance_indices, stance_slip, stance_slip_rms, stance_slip_series
from wbj.metrics.squeeze import internal_squeeze, squeeze_summary
from wbj.metrics.support import (
    polygon_centroid,
    stability_margin,
    stability_margin_series,
    support_polygon,
)
from wbj.metrics.tracking import rms_error
from wbj.metrics.window import end_index, truncate_at_fall
from wbj.metrics.zmp import MIN_TOTAL_NORMAL_FORCE, CenterOfPressure, center_of_pressure

__all__ = [
    "MAX_TILT",
    "MIN_BODY_HEIGHT",
    "MIN_TOTAL_NORMAL_FORCE",
    "CenterOfPressure",
    "ContactEvent",
    "Fall",
    "body_rotation_rms",
    "body_tilt",
    "center_of_pressure",
    "contact_events",
    "contact_events_text",
    "detect_fall",
    "end_index",
    "internal_squeeze",
    "involvement",
    "legs_not_in_task",
    "polygon_centroid",
    "rms_error",
    "rotation_angle",
    "squeeze_summary",
    "stability_margin",
    "stability_margin_series",
    "stance_indices",
    "stance_slip",
    "stance_slip_rms",
    "stance_slip_series",
    "support_polygon",
    "truncate_at_fall",
]
