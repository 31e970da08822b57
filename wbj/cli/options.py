"""The options every ``wbj`` command spells the same way, and the parser that refuses bad ones.

* ``--out DIR``: where ``results/`` and ``figures/`` go (default: the current directory); a file,
  or a path below a file, is refused;
* ``--workers N``: worker processes, a whole number >= 1;
* ``--case``/``--cases N [N ...]``: paper cases (either spelling, repeatable);
* ``--no-progress`` (no progress bar) and ``--quiet`` (no progress bar, and of the command's
  output only its last line);
* ``--html``: a 3D replay (:mod:`wbj.replay`) written to a file (:func:`html_file`, one walk) or
  into a folder (:func:`html_directory`, one page per run), checked writable before any work.

A refusal exits with status 2 and one line on stderr naming the flag and what it expected,
before any work, writing nothing.
"""

from __future__ import annotations

import argparse
import os
import re
from collections.abc import Sequence
from pathlib import Path
from typing import NoReturn

from wbj.experiments.paths import default_out

__all__ = [
    "Parser",
    "UsageError",
    "add_cases",
    "add_out",
    "add_progress",
    "add_workers",
    "directory",
    "html_directory",
    "html_file",
    "nonnegative_int",
    "out_of",
    "positive_int",
    "progress_of",
    "whole_number",
]


class UsageError(ValueError):
    """A refusal found after parsing (e.g. a flag that does not apply to the chosen mode): the
    command line prints ``<prog>: <message>`` and exits with status 2."""


class Parser(argparse.ArgumentParser):
    """An argument parser whose refusal is one line on stderr (the flag and what it expected),
    status 2."""

    def error(self, message: str) -> NoReturn:
        message = " ".join(message.split())
        # "argument --workers/--processes: must be ..." -> "--workers must be ..."
        found = re.fullmatch(r"argument (-[^/:\s]+)(?:/\S+)?: (must .*)", message)
        if found:
            message = f"{found[1]} {found[2]}"
        self.exit(2, f"{self.prog}: {message} (see --help)\n")


def whole_number(text: str, low: int) -> int:
    """``text`` as an int >= ``low`` (argparse.ArgumentTypeError otherwise)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number >= {low}, got {text!r}") from None
    if value < low:
        raise argparse.ArgumentTypeError(f"must be a whole number >= {low}, got {value}")
    return value


def positive_int(text: str) -> int:
    """An argparse type: a whole number >= 1."""
    return whole_number(text, 1)


def nonnegative_int(text: str) -> int:
    """An argparse type: a whole number >= 0."""
    return whole_number(text, 0)


def directory(text: str) -> Path:
    """An argparse type: a directory, or a path where one can be made (no file on the way)."""
    if not text:
        raise argparse.ArgumentTypeError("must be a directory, got an empty path")
    path = Path(text)
    for part in (path, *path.parents):
        try:
            exists, is_dir = part.exists(), part.is_dir()
        except OSError as exc:  # e.g. a name too long
            why = exc.strerror or type(exc).__name__
            raise argparse.ArgumentTypeError(f"must be a directory: {part}: {why}") from None
        if exists:
            if not is_dir:
                raise argparse.ArgumentTypeError(f"must be a directory, but {part} is a file")
            break
    return path


def html_file(text: str) -> Path:
    """An argparse type: a file a replay page can be written to (its folder exists and is
    writable; :func:`wbj.replay.html.check_target`)."""
    from wbj.replay.html import check_target

    try:
        return check_target(text)
    except (ValueError, OSError) as exc:
        raise argparse.ArgumentTypeError(f"must be a file that can be written ({exc})") from None


def html_directory(text: str) -> Path:
    """An argparse type: a folder for replay pages, or a path where one can be made (no file on
    the way, its nearest existing folder writable)."""
    path = directory(text)
    existing = next(p for p in (path, *path.parents, Path(".")) if p.exists())
    if not os.access(existing, os.W_OK | os.X_OK):
        raise argparse.ArgumentTypeError(f"must be a writable directory, but {existing} is not "
                                         "writable")  # fmt: skip
    return path


def add_out(parser: argparse.ArgumentParser, writes: str = "results/ and figures/") -> None:
    """``--out DIR`` (default: the current directory)."""
    parser.add_argument("--out", type=directory, default=None, metavar="DIR",
                        help=f"write {writes} under DIR (default: the current "
                             "directory)")  # fmt: skip


def out_of(args: argparse.Namespace) -> Path:
    """``args.out``, or the default (the current directory, read when the command runs)."""
    return default_out() if getattr(args, "out", None) is None else Path(args.out)


def add_workers(
    parser: argparse.ArgumentParser,
    default: int | None = None,
    aliases: Sequence[str] = (),
    what: str = "worker processes",
) -> None:
    """``--workers N`` (and ``aliases``), a whole number >= 1."""
    shown = "one per core" if default is None else str(default)
    parser.add_argument("--workers", *aliases, dest="workers", type=positive_int,
                        default=default, metavar="N",
                        help=f"{what} (default: {shown})")  # fmt: skip


def add_cases(
    parser: argparse.ArgumentParser, choices: Sequence[int] = (1, 2, 3, 4), default: str = "all"
) -> None:
    """``--case N`` and ``--cases N [N ...]``, the same option: paper cases, repeatable."""
    parser.add_argument("--case", "--cases", dest="cases", type=int, nargs="+", action="extend",
                        choices=tuple(choices), metavar="N",
                        help=f"paper case(s) {', '.join(map(str, choices))}; repeatable "
                             f"(default: {default})")  # fmt: skip


def add_progress(parser: argparse.ArgumentParser) -> None:
    """``--no-progress`` and ``--quiet``."""
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--quiet", action="store_true",
                        help="no progress bar, and print only the last line")  # fmt: skip


def progress_of(args: argparse.Namespace) -> bool:
    """Whether the command shows a progress bar."""
    return not (getattr(args, "no_progress", False) or getattr(args, "quiet", False))
