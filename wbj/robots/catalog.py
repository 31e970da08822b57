"""The robots wbj knows by name: LittleDog (its own asset) and example-robot-data's quadrupeds.

example-robot-data (pip ``example-robot-data``, a cmeel wheel) installs its robots under
``<site-packages>/cmeel.prefix/share/example-robot-data/robots``; version 6.0.0 ships no Python
loader (no ``example_robot_data.robots_loader``), so the files are found from the package's
installed metadata. ``$EXAMPLE_ROBOT_DATA_MODEL_DIR`` (the variable example-robot-data's own
loader honours) points elsewhere. Only URDF and SRDF text is read; meshes are never opened.
"""

from __future__ import annotations

import os
from importlib import metadata, resources
from pathlib import Path
from typing import NamedTuple

ERD_DISTRIBUTION = "example-robot-data"
ERD_ROBOTS = "cmeel.prefix/share/example-robot-data/robots"


class KnownRobot(NamedTuple):
    """Where a named robot's files are, relative to example-robot-data's ``robots`` folder."""

    urdf: str
    srdf: str | None


EXAMPLE_ROBOT_DATA: dict[str, KnownRobot] = {
    "solo12": KnownRobot("solo_description/robots/solo12.urdf", "solo_description/srdf/solo.srdf"),
    "a1": KnownRobot("a1_description/urdf/a1.urdf", "a1_description/srdf/a1.srdf"),
    "go1": KnownRobot("go1_description/urdf/go1.urdf", "go1_description/srdf/go1.srdf"),
    "go2": KnownRobot("go2_description/urdf/go2.urdf", "go2_description/srdf/go2.srdf"),
    "laikago": KnownRobot("laikago_description/urdf/laikago.urdf", None),
    "b1": KnownRobot("b1_description/urdf/b1.urdf", "b1_description/srdf/b1.srdf"),
    "anymal_b": KnownRobot(
        "anymal_b_simple_description/robots/anymal.urdf",
        "anymal_b_simple_description/srdf/anymal.srdf",
    ),
    "anymal_c": KnownRobot(
        "anymal_c_simple_description/urdf/anymal.urdf",
        "anymal_c_simple_description/srdf/anymal.srdf",
    ),
    "hyq": KnownRobot(
        "hyq_description/robots/hyq_no_sensors.urdf", "hyq_description/srdf/hyq.srdf"
    ),
}
"""example-robot-data's 3-DOF point-foot quadrupeds (6.0.0)."""

KNOWN = ("littledog", *EXAMPLE_ROBOT_DATA)
"""Every name :func:`wbj.robots.load` accepts."""


def littledog_urdf() -> Path:
    """The installed package's ``wbj/assets/littledog.urdf`` (point feet)."""
    ref = resources.files("wbj").joinpath("assets", "littledog.urdf")
    with resources.as_file(ref) as path:
        return Path(path)


def example_robot_data_dir() -> Path:
    """example-robot-data's ``robots`` folder.

    Raises:
        ValueError: the package is not installed (and the variable is not set).
    """
    override = os.environ.get("EXAMPLE_ROBOT_DATA_MODEL_DIR")
    if override:
        return Path(override)
    try:
        dist = metadata.distribution(ERD_DISTRIBUTION)
    except metadata.PackageNotFoundError:
        raise ValueError(
            "example-robot-data is not installed: `pip install example-robot-data` "
            "(requirements.txt pins it), or set EXAMPLE_ROBOT_DATA_MODEL_DIR"
        ) from None
    return Path(str(dist.locate_file(ERD_ROBOTS)))


def files(name: str) -> tuple[Path, Path | None]:
    """The URDF and SRDF (or ``None``) of the known robot ``name``."""
    if name == "littledog":
        return littledog_urdf(), None
    if name not in EXAMPLE_ROBOT_DATA:
        raise ValueError(f"unknown robot {name!r}; known robots are {KNOWN}, or give a URDF path")
    known = EXAMPLE_ROBOT_DATA[name]
    root = example_robot_data_dir()
    urdf = root / known.urdf
    if not urdf.is_file():
        raise ValueError(
            f"{name}: no {known.urdf} under {root} (example-robot-data 6.0.0's layout; "
            "requirements.txt pins it)"
        )
    return urdf, (root / known.srdf if known.srdf else None)
