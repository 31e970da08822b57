"""PyBullet, imported once without its banner.

PyBullet's C extension prints ``pybullet build time: ...`` when it is first imported, in every
process (each Dask worker too): to file descriptor 2 in the pinned 3.2.7 wheel (1 in some other
builds). Every wbj module imports it from here::

    from wbj.sim._pybullet import pybullet as pb

which imports it with descriptors 1 and 2 pointed at the null device (the C library's buffered
output flushed before they are restored, so the banner cannot leak out later). An import that
fails still raises its exception, printed after the descriptors are back.
"""

from __future__ import annotations

import ctypes
import os
import sys
from types import ModuleType

__all__ = ["import_quietly", "pybullet"]


def _flush_c_stdout() -> None:
    """Flush the C library's stdout buffer (where the banner waits when stdout is not a
    terminal)."""
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):  # no C library to call: nothing buffered there either
        pass


def import_quietly() -> ModuleType:
    """``import pybullet`` with its banner sent to the null device; the module."""
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    try:
        for stream in (sys.stdout, sys.stderr):
            stream.flush()
        saved = [os.dup(1), os.dup(2)]
    except (OSError, ValueError, AttributeError):  # no descriptors to silence
        import pybullet

        return pybullet
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        os.dup2(null, 2)
        import pybullet
    finally:
        _flush_c_stdout()
        for fd, copy in zip((1, 2), saved, strict=True):
            os.dup2(copy, fd)
            os.close(copy)
        os.close(null)
    return pybullet


pybullet = import_quietly()
