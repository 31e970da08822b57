"""Whole-file writes: every output of wbj is written to a temporary name in its own folder,
flushed to disk and moved into place with :func:`os.replace`, so an interrupted run leaves
either the previous file or the new one, never a partial file (and no temporary file behind).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["write_bytes", "write_text"]


def _file_mode() -> int:
    """Mode of a newly created file under the current umask (``mkstemp`` alone gives 0600)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` whole (temporary file in the same folder, fsync, replace).

    The file gets the usual mode of a new file (0644 under umask 022)."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, _file_mode())
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return target


def write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write UTF-8 ``text`` to ``path`` whole (see :func:`write_bytes`)."""
    return write_bytes(path, text.encode("utf-8"))
