"""``wbj view``: :mod:`wbj.replay.view` (its options, checks and work) with the options every
command spells the same way; a path with nothing to open, or a ``--pick`` out of range, is
refused in one line (status 2) before anything is written."""

from __future__ import annotations

import argparse

from wbj.cli.options import UsageError, add_progress

__all__ = ["DESCRIPTION", "add_arguments", "run"]

DESCRIPTION = (
    "Open a 3D replay (written by 'wbj walk --html PATH' or 'wbj reproduce --html DIR') in the "
    "default browser. A file opens as it is; a folder with one replay opens that one, with "
    "several an index page (DIR/index.html, rewritten) after listing them, or with --pick N "
    "the N-th of that list."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``wbj view``."""
    from wbj.replay import view

    view.add_arguments(parser)
    add_progress(parser)


def run(args: argparse.Namespace) -> int:
    """Check the path and ``--pick``, then open; returns 0."""
    from wbj.replay import view

    try:
        files = view.check(args.path, args.pick)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    return view.show(args.path, files, args.pick, open_it=not args.no_open)
