"""The house stays ruff-clean: the package, derivations, tests and notebooks (pinned ruff)."""

from __future__ import annotations

import subprocess
import sys

from wbj.experiments import REPO_ROOT


def _ruff(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "ruff", *args], cwd=REPO_ROOT,
                          capture_output=True, text=True)  # fmt: skip


def test_ruff_check_passes():
    done = _ruff("check", "--no-cache", ".")
    assert done.returncode == 0, done.stdout + done.stderr


def test_ruff_format_leaves_every_file_as_it_is():
    done = _ruff("format", "--no-cache", "--check", ".")
    assert done.returncode == 0, done.stdout + done.stderr
