"""``python -m wbj <command>``: the ``wbj`` command (:mod:`wbj.cli`)."""

from __future__ import annotations

from wbj.cli import main

__all__ = ["main"]

if __name__ == "__main__":
    raise SystemExit(main(prog="python -m wbj"))
