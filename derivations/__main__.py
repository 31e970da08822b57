"""``python -m derivations``: regenerate ``wbj/generated/`` and ``wbj/assets/littledog*.urdf``
and ``littledog*.xml``.

``python -m derivations --robot NAME_OR_PATH [--out DIR]`` instead writes one robot's code and
simulation models (:mod:`derivations.robot_files`): a known name of :mod:`wbj.robots` or a URDF
path; ``DIR`` defaults to the robot's folder in the compile cache.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from derivations import codegen
from derivations.mjcf import MJCF_FILES, mjcf_text
from derivations.urdf import URDF_FILES, urdf_text
from wbj.io import write_bytes

ASSETS = Path(__file__).resolve().parent.parent / "wbj" / "assets"


def littledog() -> int:
    """LittleDog's committed files (``wbj/assets/`` and ``wbj/generated/``)."""
    start = time.perf_counter()
    urdfs = []
    for foot, name in URDF_FILES.items():
        urdfs.append(ASSETS / name)
        write_bytes(urdfs[-1], urdf_text(foot).encode())
    for foot, name in MJCF_FILES.items():
        urdfs.append(ASSETS / name)
        write_bytes(urdfs[-1], mjcf_text(foot).encode())
    written = codegen.generate()
    for path in [*urdfs, *written]:
        print(f"wrote {path.relative_to(ASSETS.parents[1])} ({path.stat().st_size} bytes)")
    print(f"derivation and code generation took {time.perf_counter() - start:.1f} s")
    return 0


def robot(name_or_path: str, out: Path | None) -> int:
    """One robot's code and simulation models (:func:`derivations.robot_files.write_robot`)."""
    from derivations.robot_files import write_robot
    from wbj import robots

    start = time.perf_counter()
    description = robots.load(name_or_path)
    files = write_robot(description, out)
    for path in files.paths():
        print(f"wrote {path} ({path.stat().st_size} bytes)")
    print(
        f"{description.name}: derivation and code generation took "
        f"{time.perf_counter() - start:.1f} s"
    )
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m derivations", description=__doc__)
    parser.add_argument(
        "--robot",
        metavar="NAME_OR_PATH",
        help="write this robot's code and simulation models instead of LittleDog's committed files",
    )
    parser.add_argument(
        "--out",
        type=Path,
        metavar="DIR",
        help="with --robot: the folder to write (default: the robot's compile-cache folder)",
    )
    args = parser.parse_args(argv)
    if args.robot is None:
        if args.out is not None:
            parser.error("--out needs --robot (LittleDog's files have their committed places)")
        return littledog()
    return robot(args.robot, args.out)


if __name__ == "__main__":
    sys.exit(main())
