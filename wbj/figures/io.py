"""Figure and table files of ``python -m wbj reproduce``, each written whole (:mod:`wbj.io`)."""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import TYPE_CHECKING

from wbj.io import write_bytes, write_text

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
