"""``python -m derivations``: regenerate ``wbj/generated/`` and ``wbj/assets/littledog.urdf``."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from derivations import codegen
from derivations.urdf import urdf_text
from wbj.io import write_bytes

URDF_PATH = Path(__file__).resolve().parent.parent / "wbj" / "assets" / "littledog.urdf"


def main() -> int:
    start = time.perf_counter()
    write_bytes(URDF_PATH, urdf_text().encode())
    written = codegen.generate()
    for path in [URDF_PATH, *written]:
        print(f"wrote {path.relative_to(URDF_PATH.parents[2])} ({path.stat().st_size} bytes)")
    print(f"derivation and code generation took {time.perf_counter() - start:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
