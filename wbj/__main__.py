"""``python -m wbj <command>``: the drivers of :mod:`wbj.experiments` (``reproduce``, ``sweep``,
``realrobot``, ``sensitivity``, ``compare``, ``walk``, ``study``), ``bench`` and ``view`` (a 3D
replay, :mod:`wbj.replay`)."""

from __future__ import annotations

import sys
from collections.abc import Sequence

_COMMANDS = {
    "reproduce": "run the paper's cases, write figures/ and results/",
    "bench": "time the controller tick against the reference and peers",
    "sweep": "every controller on the paper cases at 0.2-1.0 of their size, case 3 to 4x",
    "realrobot": "the paper's real-robot experiment (recorded trajectories replayed)",
    "sensitivity": "case 2 under one changed parameter at a time (gains, servos, friction)",
    "compare": "every controller, paper's and beyond, on cases 1-4 and custom cases",
    "walk": "a crawl on flat or rough terrain; --batch: the whole table results/walk.*",
    "study": "a study of many runs (a TOML spec) on a Dask cluster: DIR/runs.parquet",
    "view": "open a 3D replay (--html of reproduce or walk) in the browser",
}


def _usage() -> str:
    lines = ["usage: python -m wbj <command> [options]", "", "commands:"]
    lines += [f"  {name:<10} {text}" for name, text in _COMMANDS.items()]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Dispatch to a subcommand's ``main(argv)``; returns its exit status."""
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help"):
        print(_usage())
        return 0 if args else 2
    command, rest = args[0], args[1:]
    if command == "reproduce":
        from wbj.experiments import reproduce

        return reproduce.main(rest)
    if command == "bench":
        from wbj import bench

        return bench.main(rest)
    if command == "sweep":
        from wbj.experiments import sweep

        return sweep.main(rest)
    if command == "sensitivity":
        from wbj.experiments import sensitivity

        return sensitivity.main(rest)
    if command == "compare":
        from wbj.experiments import compare

        return compare.main(rest)
    if command == "walk":
        from wbj.experiments import walk

        return walk.main(rest)
    if command == "study":
        from wbj.experiments.study import cli

        return cli.main(rest)
    if command == "realrobot":
        from wbj.experiments import realrobot

        return realrobot.main(rest)
    if command == "view":
        from wbj.replay import view

        return view.main(rest)
    print(f"unknown command {command!r}\n\n{_usage()}", file=sys.stderr)
    return 2


if __name__ == "__main__":
    raise SystemExit(main())
