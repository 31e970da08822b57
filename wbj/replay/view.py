"""``wbj view DIR_OR_FILE`` (``python -m wbj view``): open a replay in the default browser.

A file opens as it is. A folder: with one replay in it, that one; with several, an index page
(``DIR/index.html``, every replay linked with its title, rewritten each time) opens, and the list
is printed; ``--pick N`` opens the N-th of that list instead. ``--no-open`` prints what would be
opened and opens nothing. A path with nothing to open, or a ``--pick`` out of range, is refused
(one line, status 2) before anything is written.

:func:`add_arguments`, :func:`check` and :func:`show` are the command's options, checks and work;
``wbj view`` (:mod:`wbj.cli.view`) and :func:`main` both use them.
"""

from __future__ import annotations

import argparse
import html
import re
import sys
import webbrowser
from collections.abc import Sequence
from pathlib import Path

from wbj.io import write_text

__all__ = ["INDEX", "add_arguments", "check", "index_page", "main", "replays_in", "show"]

INDEX = "index.html"
_TITLE = re.compile(r"<title>(.*?)</title>", re.S)


def replays_in(folder: Path) -> list[Path]:
    """The replay files in ``folder`` (``*.html`` but the index), sorted by name."""
    return sorted(p for p in folder.glob("*.html") if p.name != INDEX)


def _title(path: Path) -> str:
    with path.open(encoding="utf-8", errors="replace") as fh:
        head = fh.read(4096)
    m = _TITLE.search(head)
    return html.unescape(m.group(1)) if m else path.stem


def index_page(folder: Path, files: Sequence[Path]) -> Path:
    """Write ``folder/index.html``, a list of links to ``files``; returns its path."""
    items = "".join(
        f'<li><a href="{html.escape(p.name, quote=True)}">{html.escape(_title(p))}</a></li>'
        for p in files
    )
    page = (
        '<!DOCTYPE html>\n<html><head><meta charset="utf-8"><title>wbj replays</title></head>'
        f'<body style="font: 14px system-ui, sans-serif"><h1>wbj replays</h1><ol>{items}</ol>'
        "</body></html>\n"
    )
    return write_text(folder / INDEX, page)


def _pick(text: str) -> int:
    """An argparse type: a whole number >= 1 (the spelling of :mod:`wbj.cli.options`)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 1, got {value}")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``wbj view`` (and of :func:`main`)."""
    parser.add_argument("path", type=Path, metavar="DIR_OR_FILE",
                        help="a replay file, or a folder of them")  # fmt: skip
    parser.add_argument("--pick", type=_pick, default=None, metavar="N",
                        help="a folder: open its N-th replay (1-based)")  # fmt: skip
    parser.add_argument("--no-open", action="store_true",
                        help="print what would open, open nothing")  # fmt: skip


def check(path: Path, pick: int | None) -> list[Path]:
    """The replays of the folder ``path`` (``[]`` for a file), ``pick`` checked against them;
    ``ValueError`` (one line, nothing written) if there is nothing to open."""
    try:
        is_dir, is_file = path.is_dir(), path.is_file()
    except OSError as exc:  # e.g. a name too long
        raise ValueError(f"{path}: {exc.strerror or type(exc).__name__}") from None
    if is_file:
        if pick is not None:
            raise ValueError(f"--pick applies to a folder only, not the file {path}")
        return []
    if not is_dir:
        raise ValueError(f"{path} does not exist")
    files = replays_in(path)
    if not files:
        raise ValueError(f"no replay (*.html) in {path}")
    if pick is not None and pick > len(files):
        raise ValueError(f"--pick must be 1..{len(files)} ({path} has {len(files)} replays), "
                         f"got {pick}")  # fmt: skip
    return files


def show(path: Path, files: Sequence[Path], pick: int | None, open_it: bool = True) -> int:
    """Open ``path`` (``files``: its replays if a folder, from :func:`check`): a folder's list
    printed, then its one replay, its ``pick``-th or its index page (written); returns 0."""
    if files:
        for k, f in enumerate(files, 1):
            print(f"{k:3d}  {f.name}  {_title(f)}")
        if pick is not None:
            target = files[pick - 1]
        elif len(files) == 1:
            target = files[0]
        else:
            target = index_page(path, files)
    else:
        target = path
    uri = target.resolve().as_uri()
    print(f"open {uri}")
    if open_it:
        webbrowser.open(uri)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """``view`` alone, without the ``wbj`` parser (``wbj view`` is :mod:`wbj.cli.view`); returns
    the exit status (2: a bad command line, one line on stderr)."""
    prog = "python -m wbj view"
    parser = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n")[0])
    add_arguments(parser)
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, or a refusal (argparse's message printed)
        return exc.code if isinstance(exc.code, int) else 2
    try:
        files = check(args.path, args.pick)
    except ValueError as exc:
        print(f"{prog}: {exc}", file=sys.stderr)
        return 2
    return show(args.path, files, args.pick, open_it=not args.no_open)
