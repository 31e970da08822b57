"""``wbj engines``: what :func:`wbj.experiments.engines.main` does (that module is left as it is),
with the options every command spells the same way: the two engines' claims tables, read from
``OUT/results/claims.csv`` and ``OUT/results/mujoco/results/claims.csv``, side by side in
``OUT/results/engines.csv`` and ``engines.md``; ``--out`` defaults to the current directory."""

from __future__ import annotations

import argparse

from wbj.cli.options import UsageError, add_out, add_progress, out_of

__all__ = ["DESCRIPTION", "add_arguments", "run"]

DESCRIPTION = (
    "The two engines' verdicts, margins and conditions side by side, from the claims tables "
    "that 'wbj reproduce' and 'wbj reproduce --engine mujoco --out OUT/results/mujoco' wrote "
    "under OUT: OUT/results/engines.csv and engines.md."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``wbj engines``."""
    add_out(parser, "results/engines.csv and engines.md (reading the claims tables there)")
    add_progress(parser)


def run(args: argparse.Namespace) -> int:
    """Read the claims tables under ``--out``, write the comparison; returns 0."""
    from wbj.experiments.engines import engine_table, markdown_text, read_claims
    from wbj.io import write_text

    out = out_of(args)
    try:
        claims = read_claims(out)
    except ValueError as exc:  # a claims table missing: nothing written
        raise UsageError(f"--out: {exc}") from None
    table = engine_table(claims)
    results = out / "results"
    write_text(results / "engines.csv", table.to_csv(index=False, float_format="%.6g"))
    write_text(results / "engines.md", markdown_text(table))
    print(f"wrote {results / 'engines.csv'} and {results / 'engines.md'}: the engines agree on "
          f"{int(table['agree'].sum())} of {len(table)} verdicts")  # fmt: skip
    return 0
