"""``python -m wbj view FILE_OR_DIR``: open a replay in the default browser.

A file opens as it is. A folder: with one replay in it, that one; with several, an index page
(``DIR/index.html``, every replay linked with its title, rewritten each time) opens, and the list
is printed; ``--pick N`` opens the N-th of that list instead. ``--no-open`` prints what would be
opened and opens nothing.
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

__all__ = ["INDEX", "index_page", "main", "replays_in"]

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


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``python -m wbj view``; returns the exit status."""
    p = argparse.ArgumentParser(prog="python -m wbj view", description=__doc__.split("\n")[0])
    p.add_argument("path", help="a replay file, or a folder of them")
    p.add_argument("--pick", type=int, default=None, help="folder: open its N-th replay (1-based)")
    p.add_argument("--no-open", action="store_true", help="print what would open, open nothing")
    args = p.parse_args(argv)
    path = Path(args.path)
    if path.is_dir():
        files = replays_in(path)
        if not files:
            print(f"python -m wbj view: no replay (*.html) in {path}", file=sys.stderr)
            return 2
        for k, f in enumerate(files, 1):
            print(f"{k:3d}  {f.name}  {_title(f)}")
        if args.pick is not None:
            if not 1 <= args.pick <= len(files):
                print(f"python -m wbj view: --pick must be 1..{len(files)}", file=sys.stderr)
                return 2
            target = files[args.pick - 1]
        elif len(files) == 1:
            target = files[0]
        else:
            target = index_page(path, files)
    elif path.is_file():
        target = path
    else:
        print(f"python -m wbj view: {path} does not exist", file=sys.stderr)
        return 2
    uri = target.resolve().as_uri()
    print(f"open {uri}")
    if not args.no_open:
        webbrowser.open(uri)
    return 0
