"""Running one command: its refusals as one line and status 2, ``--quiet``, and a missing
optional dependency named with the extra that installs it."""

from __future__ import annotations

import argparse
import contextlib
import io
import sys
from collections.abc import Callable, Iterator, Sequence

from wbj.cli.options import UsageError

__all__ = ["EXTRAS", "invoke", "missing_dependency", "one_line"]

EXTRAS = {
    "pinocchio": "peers", "pink": "peers", "placo": "peers", "qpsolvers": "peers",
    "SALib": "studies", "cma": "studies", "sympy": "robots", "example_robot_data": "robots",
    "jupyterlab": "notebooks", "nbval": "notebooks",
}  # fmt: skip
"""Top-level module -> the ``pip install 'wbj[EXTRA]'`` extra that provides it."""


def one_line(text: object) -> str:
    """``text`` with its whitespace runs (newlines too) as single spaces."""
    return " ".join(str(text).split())


def missing_dependency(exc: ModuleNotFoundError) -> str | None:
    """What to tell the user about ``exc`` if it is an optional dependency (or the checkout's
    ``derivations``) that this installation lacks; None for any other module."""
    top = (exc.name or "").split(".")[0]
    if top in EXTRAS:
        return f"needs {top}, which is not installed: pip install 'wbj[{EXTRAS[top]}]'"
    if top == "derivations":
        return ("needs derivations/ (the sympy derivations), which only a checkout of the "
                "repository has: run it from a checkout (pip install -e .)")  # fmt: skip
    return None


@contextlib.contextmanager
def _last_line_only(quiet: bool) -> Iterator[None]:
    """With ``quiet``: hold back what is printed, then print its last line only."""
    if not quiet:
        yield
        return
    held = io.StringIO()
    try:
        with contextlib.redirect_stdout(held):
            yield
    finally:
        lines = held.getvalue().rstrip("\n").splitlines()
        if lines:
            print(lines[-1])


def invoke(
    parser: argparse.ArgumentParser,
    run: Callable[[argparse.Namespace], int],
    argv: Sequence[str] | None,
) -> int:
    """Parse ``argv`` with ``parser`` and call ``run``; its exit status. A refusal of the
    parser, a :class:`UsageError` or an optional dependency that is missing is one line on
    stderr (status 2, 2 and 1); ``--help`` returns 0."""
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a refusal (its line already printed)
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    try:
        with _last_line_only(getattr(args, "quiet", False)):
            return run(args)
    except UsageError as exc:
        print(f"{parser.prog}: {one_line(exc)}", file=sys.stderr)
        return 2
    except ModuleNotFoundError as exc:
        message = missing_dependency(exc)
        if message is None:
            raise
        print(f"{parser.prog}: {message}", file=sys.stderr)
        return 1
