"""``python -m derivations``: regenerate ``wbj/generated/`` and ``wbj/assets/littledog*.urdf``
and ``littledog*.xml``."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from derivations import codegen
from derivations.mjcf import MJCF_FILES, mjcf_text
from derivations.urdf import URDF_FILES, urdf_text
from wbj.io import write_bytes

ASSETS = Path(__file__).resolve().parent.parent / "wbj" / "assets"


def main() -> int:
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


if __name__ == "__main__":
    sys.exit(main())
