"""The store of a study: one record per computed run, and ``runs.parquet``.

Layout of ``DIR``:

* ``records/<key>.json``: one finished run (its inputs, row, error, wall time), written whole
  (temporary file, then ``os.replace``) by the client only, once per key: there is never a
  half-written record, and a record that exists is a run that finished;
* ``results/<key>.csv`` and ``.json``: the run's :class:`~wbj.results.SimResult`, when it
  asked to be kept (option ``keep``); a kept result with a ``to_store(results_dir, key)``
  method writes its own files instead (named by ``key``, each whole: e.g. the paper kind's
  folder ``results/<key>/``, realrobot's recorded command ``results/<key>.npz``);
* ``runs.parquet``: one row per run of the last study run on the store, in the study's order,
  rewritten whole as records arrive and at the end.

A run whose record holds no error is *cached*: running the study again does not compute it.
A failed run (error) is computed again by the next invocation.
"""

from __future__ import annotations

import io
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

import pandas as pd

from wbj.experiments.study.spec import Run
from wbj.io import write_bytes, write_text

__all__ = ["Record", "Store"]


class Record(NamedTuple):
    """One finished run."""

    key: str
    row: dict[str, Any]  # the kind's metrics ({} when the run failed)
    error: str | None  # why the run failed, None if it did not
    seconds: float  # [s] wall time of the run itself, in its worker
    inputs: dict[str, Any]  # Run.inputs(), for the reader


def _jsonable(value: Any) -> Any:
    if hasattr(value, "item") and not isinstance(value, str | bytes):
        value = value.item()  # numpy scalars
    if isinstance(value, tuple | list):
        return [_jsonable(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    return value


class Store:
    """A study's directory (created on the first write)."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        self.records = self.root / "records"
        self.results = self.root / "results"
        self.parquet = self.root / "runs.parquet"

    def _record_path(self, key: str) -> Path:
        return self.records / f"{key}.json"

    def get(self, key: str) -> Record | None:
        """The record of ``key``, or None if that run never finished here."""
        path = self._record_path(key)
        if not path.exists():
            return None
        data = json.loads(path.read_text())
        return Record(data["key"], data["row"], data["error"], data["seconds"], data["inputs"])

    def done(self, key: str) -> bool:
        """``key`` finished without error (and its kept result, if any, is there)."""
        record = self.get(key)
        return record is not None and record.error is None

    def put(self, record: Record, result=None) -> None:
        """Write ``record`` (and ``result``, first) whole."""
        if result is not None and hasattr(result, "to_store"):  # an artifact of its own files
            result.to_store(self.results, record.key)
        elif result is not None:
            result.to_csv(self.results / f"{record.key}.csv")
        text = json.dumps(_jsonable(record._asdict()), indent=1, allow_nan=True, sort_keys=True)
        write_text(self._record_path(record.key), text + "\n")

    def result(self, key: str):
        """The kept :class:`~wbj.results.SimResult` of ``key``."""
        from wbj.results import SimResult

        return SimResult.from_csv(self.results / f"{key}.csv")

    # ------------------------------------------------------------------ the table
    def frame(self, runs: Sequence[Run], keys: Sequence[str]) -> pd.DataFrame:
        """One row per run of ``runs`` that has a record: its columns (:meth:`Run.columns`),
        ``key``, the metrics, ``error`` and ``seconds``."""
        rows = []
        for run, key in zip(runs, keys, strict=True):
            record = self.get(key)
            if record is None:
                continue
            row = {"key": key, **run.columns()}
            clash = set(record.row) & set(row)
            if clash:
                raise ValueError(f"metric columns {sorted(clash)} clash with the run's columns")
            row.update(record.row)
            row["error"] = record.error
            row["seconds"] = record.seconds
            rows.append(row)
        frame = pd.DataFrame(rows)
        for column in frame.columns:  # mixed int/str targets and the like: one dtype per column
            if frame[column].dtype == object and _mixed(frame[column]):
                frame[column] = frame[column].map(lambda v: None if v is None else str(v))
        return frame

    def write_table(self, runs: Sequence[Run], keys: Sequence[str]) -> pd.DataFrame:
        """Rewrite ``runs.parquet`` whole from the records; returns the frame."""
        frame = self.frame(runs, keys)
        buffer = io.BytesIO()
        frame.to_parquet(buffer, index=False)
        write_bytes(self.parquet, buffer.getvalue())
        return frame

    def table(self) -> pd.DataFrame:
        """``runs.parquet`` as written last."""
        return pd.read_parquet(self.parquet)


def _mixed(column: pd.Series) -> bool:
    kinds = {
        type(v) for v in column if v is not None and not (isinstance(v, float) and math.isnan(v))
    }
    return len(kinds) > 1 and not kinds <= {int, float}
