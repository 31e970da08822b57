"""Read a standing posture from an SRDF ``<group_state>`` (as example-robot-data ships them)."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

STANDING_STATE = "standing"
"""The ``<group_state name=...>`` taken as the standing posture."""


def group_state(path: str | Path, name: str = STANDING_STATE) -> dict[str, float]:
    """The joint values [rad] of the group state ``name``, by joint name (1-DOF joints only;
    the ``root_joint`` pose and any multi-value entry are skipped).

    Raises:
        ValueError: the file has no group state of that name.
    """
    root = ET.parse(path).getroot()
    for state in root.iter("group_state"):
        if state.get("name") == name:
            values = {}
            for joint in state.findall("joint"):
                numbers = (joint.get("value") or "").split()
                if len(numbers) == 1:
                    values[joint.get("name", "")] = float(numbers[0])
            return values
    raise ValueError(f"{path}: no <group_state name={name!r}>")
