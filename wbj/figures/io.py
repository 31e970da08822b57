"""Whole-file writes for every output of ``python -m wbj reproduce``.

Each file is written to a temporary name in its own folder, flushed to disk and moved into place
with :func:`os.replace`, so an interrupted run leaves either the previous file or the new one,
never a partial file (and no temporary file behind).
"""

from __future__ import annotations

import io
import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.figure import Figure

__all__ = ["FIGURE_FORMATS", "save_figure", "write_bytes", "write_frame", "write_text"]

FIGURE_FORMATS = ("png", "pdf")
"""Every figure is saved in these formats, ``<base>.png`` and ``<base>.pdf``."""

# Metadata that would make the bytes depend on when or with what they were written.
_METADATA = {
    "png": {"Software": None},
    "pdf": {"Creator": None, "Producer": None, "CreationDate": None},
}
_DPI = 150  # [dots per inch] PNG resolution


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


def write_frame(path: str | os.PathLike[str], frame: pd.DataFrame) -> Path:
    """Write ``frame`` as CSV (no index, ``\\n`` line ends, shortest round-trip floats) whole."""
    return write_text(path, frame.to_csv(index=False, lineterminator="\n"))


def save_figure(fig: Figure, base: str | os.PathLike[str]) -> list[Path]:
    """Save ``fig`` as ``<base>.png`` and ``<base>.pdf``, each whole, with no time stamps or
    version strings in the metadata (the same figure gives the same bytes). Returns the paths."""
    paths = []
    for fmt in FIGURE_FORMATS:
        buf = io.BytesIO()
        fig.savefig(buf, format=fmt, dpi=_DPI, metadata=_METADATA[fmt])
        paths.append(write_bytes(f"{os.fspath(base)}.{fmt}", buf.getvalue()))
    return paths
