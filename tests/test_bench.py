"""``wbj.bench.main(["--quick"])`` runs, agrees with the reference and ends with the summary line.

No timing assertions: only the harness and the wbj-vs-reference agreement (exit status 0).
"""

from __future__ import annotations

import re

from wbj import bench

LAST_LINE = re.compile(r"^tick_us=(\S+) baseline_us=(\S+) speedup=(\S+) placo_us=(\S+)$")


def test_bench_quick(capsys):
    status = bench.main(["--quick"])
    out = capsys.readouterr().out
    lines = out.strip().splitlines()
    match = LAST_LINE.match(lines[-1])
    assert match, f"last line is {lines[-1]!r}"
    for value in match.groups():
        float(value)  # every field is a number
    assert "BLAS" in out
    assert status == 0
