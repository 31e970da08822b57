"""Input checks shared by the metrics: shapes and finiteness, with messages saying what is wrong."""

from __future__ import annotations

import numpy as np


def as_array(x: object, name: str, shape: tuple[int | None, ...]) -> np.ndarray:
    """``x`` as a float array of ``shape`` (``None`` = any length), finite; else ``ValueError``."""
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a numeric array of shape {_fmt(shape)}") from None
    if not _shape_ok(arr, shape):
        raise ValueError(f"{name} must have shape {_fmt(shape)}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.size(arr) - np.count_nonzero(np.isfinite(arr)))
        raise ValueError(f"{name} has {bad} non-finite value(s) (NaN or inf)")
    return arr


def as_bool_array(x: object, name: str, shape: tuple[int | None, ...]) -> np.ndarray:
    """``x`` as a bool array of ``shape``; numbers other than 0/1 are refused."""
    arr = np.asarray(x)
    if not _shape_ok(arr, shape):
        raise ValueError(f"{name} must have shape {_fmt(shape)}, got {arr.shape}")
    if arr.dtype != bool:
        num = as_array(arr, name, shape)
        if not np.all((num == 0) | (num == 1)):
            raise ValueError(f"{name} must be boolean (or 0/1)")
        arr = num.astype(bool)
    return arr


def _shape_ok(arr: np.ndarray, shape: tuple[int | None, ...]) -> bool:
    if arr.ndim != len(shape):
        return False
    return all(s is None or s == d for s, d in zip(shape, arr.shape, strict=True))


def same_length(**arrays: np.ndarray) -> int:
    """Common first dimension of ``arrays``; ``ValueError`` naming them if they differ."""
    lengths = {k: len(v) for k, v in arrays.items()}
    if len(set(lengths.values())) > 1:
        raise ValueError(f"inputs must have the same number of samples N, got {lengths}")
    return next(iter(lengths.values()))


def _fmt(shape: tuple[int | None, ...]) -> str:
    return (
        "("
        + ", ".join("N" if s is None else str(s) for s in shape)
        + ("," if len(shape) == 1 else "")
        + ")"
    )
