"""The ``wbj`` command line (:mod:`wbj.cli`): one parser, every command's options checked before
any work.

A refusal (a flag that does not apply to the chosen mode, ``--workers`` 0 or negative, ``--limit``
negative, a file where a directory is needed) exits with status 2 and one line on stderr naming
the flag and what it expected, and writes nothing. Then random commands, flags and values
(hypothesis) never give a traceback: status 0 or 2.

In process, every command's work is replaced by a stand-in that raises :class:`Reached` (the
command line checked its options and would now start): nothing is simulated.
"""

from __future__ import annotations

import contextlib
import io
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from wbj import cli
from wbj.replay.view import show as SHOW  # wbj view's work, before any stand-in replaces it


class Reached(Exception):
    """A command's work was about to start: its options passed every check."""


def _reached(*args, **kwargs):
    raise Reached


STUBS = [
    ("wbj.experiments.reproduce", "reproduce"),
    ("wbj.experiments.compare", "run_complete"),
    ("wbj.experiments.sweep", "sweep"),
    ("wbj.experiments.sensitivity", "run"),
    ("wbj.experiments.mechanisms", "gain_sweep"),
    ("wbj.experiments.mechanisms", "body_gain"),
    ("wbj.experiments.mechanisms", "case4_limits"),
    ("wbj.experiments.mechanisms", "time_scaling"),
    ("wbj.experiments.walk", "_one_walk"),
    ("wbj.experiments.walk_batch", "run_batch"),
    ("wbj.experiments.walk_blocks", "main"),
    ("wbj.experiments.walk_speed", "main"),
    ("wbj.experiments.walk_cost", "measure_walk"),
    ("wbj.experiments.realrobot.cli", "experiment"),
    ("wbj.experiments.study.runner", "run_study"),
    ("wbj.experiments.mujoco_creep", "creep"),
    ("wbj.experiments.engines", "read_claims"),
    ("wbj.reference.sampling", "random_states"),
    ("wbj.replay.view", "show"),
]
"""Where each command's work starts."""


@pytest.fixture(scope="module")
def stubbed(sandbox):
    """Every command's work replaced by :func:`_reached`, in the sandbox (the default --out)."""
    import importlib

    with pytest.MonkeyPatch.context() as patch:
        for module, name in STUBS:
            patch.setattr(importlib.import_module(module), name, _reached)
        patch.chdir(sandbox[0])
        yield


@pytest.fixture(scope="module")
def sandbox(tmp_path_factory):
    """A directory with a file, an empty directory, a spec and a walk table; the placeholders
    the tests' arguments use for them."""
    root = tmp_path_factory.mktemp("cli")
    (root / "plain.txt").write_text("not a directory\n")
    (root / "dir").mkdir()
    (root / "s.toml").write_text('cases = [3]\ncontrollers = ["hybrid"]\n')
    (root / "walk.csv").write_text("terrain\nflat\n")
    return root, {"{file}": str(root / "plain.txt"), "{dir}": str(root / "dir"),
                  "{spec}": str(root / "s.toml"), "{table}": str(root / "walk.csv"),
                  "{missing}": str(root / "missing")}  # fmt: skip


def _listing(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in root.rglob("*") if p.is_file()}


def _main(argv: list[str]) -> tuple[int | str, str, str]:
    """``wbj.cli.main(argv)``: its status (``"reached"`` if the work would start) and what it
    printed."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status: int | str = cli.main(argv, prog="wbj")
        except Reached:
            status = "reached"
    return status, out.getvalue(), err.getvalue()


def _fill(words: list[str], names: dict[str, str]) -> list[str]:
    for name, path in names.items():
        words = [w.replace(name, path) for w in words]
    return words


# ---------------------------------------------------------------------------- refusals
REFUSALS = [
    ("walk --seed 5", "wbj walk: --seed applies to --terrain rough only, not flat"),
    ("walk --seed -5", "wbj walk: --seed applies to --terrain rough only, not flat"),
    ("walk --terrain stairs --max-height 0.02",
     "wbj walk: --max-height applies to --terrain rough only, not stairs"),
    ("walk --max-height -0.1",
     "wbj walk: --max-height must be a height >= 0 m, got '-0.1' (see --help)"),
    ("walk --out {dir}",
     "wbj walk: --out applies to one walk only with --gif (one walk writes nothing else)"),
    ("walk --workers 2", "wbj walk: --workers does not apply to one walk (only to --batch or "
     "--blocks or --speed-study)"),
    ("walk --blocks --steps 3", "wbj walk: --steps does not apply to --blocks (only to one walk)"),
    ("walk --batch --quick",
     "wbj walk: --quick does not apply to --batch (only to --blocks or --speed-study)"),
    ("walk --steps 0", "wbj walk: --steps must be a whole number >= 1, got 0 (see --help)"),
    ("walk --controller bogus", "wbj walk: --controller: unknown controller 'bogus'; choose "
     "one of ('partial-ik', 'partial-ik-com', 'centering', 'hybrid', 'task-priority', 'hqp')"),
    ("walk --gif --engine mujoco",
     "wbj walk: --gif renders PyBullet worlds only (--engine pybullet)"),
    ("walk --batch --workers 0",
     "wbj walk: --workers must be a whole number >= 1, got 0 (see --help)"),
    ("walk --html {missing}/w.html", "wbj walk: --html must be a file that can be written "
     "(cannot write the replay to {missing}/w.html: folder {missing} does not exist) "
     "(see --help)"),
    ("walk --html {dir}", "wbj walk: --html must be a file that can be written (cannot write "
     "the replay to {dir}: it is a folder) (see --help)"),
    ("walk --fps 10", "wbj walk: --fps applies to one walk only with --html"),
    ("walk --html {dir}/w.html --fps 0",
     "wbj walk: --fps must be a number > 0, got '0' (see --help)"),
    ("walk --batch --html {dir}/w.html",
     "wbj walk: --html does not apply to --batch (only to one walk)"),
    ("reproduce --html {file}",
     "wbj reproduce: --html must be a directory, but {file} is a file (see --help)"),
    ("reproduce --html {file}/sub",
     "wbj reproduce: --html must be a directory, but {file} is a file (see --help)"),
    ("view {dir}", "wbj view: no replay (*.html) in {dir}"),
    ("view {missing}", "wbj view: {missing} does not exist"),
    ("view {file} --pick 1", "wbj view: --pick applies to a folder only, not the file {file}"),
    ("view {dir} --pick 0", "wbj view: --pick must be a whole number >= 1, got 0 (see --help)"),
    ("reproduce --workers 0",
     "wbj reproduce: --workers must be a whole number >= 1, got 0 (see --help)"),
    ("reproduce --workers -2",
     "wbj reproduce: --workers must be a whole number >= 1, got -2 (see --help)"),
    ("reproduce --out {file}",
     "wbj reproduce: --out must be a directory, but {file} is a file (see --help)"),
    ("reproduce --out {file}/sub",
     "wbj reproduce: --out must be a directory, but {file} is a file (see --help)"),
    ("compare --out {file}",
     "wbj compare: --out must be a directory, but {file} is a file (see --help)"),
    ("sweep --store {file}",
     "wbj sweep: --store must be a directory, but {file} is a file (see --help)"),
    ("realrobot --processes 0",
     "wbj realrobot: --workers must be a whole number >= 1, got 0 (see --help)"),
    ("mechanisms --workers 0",
     "wbj mechanisms: --workers must be a whole number >= 1, got 0 (see --help)"),
    ("mechanisms gain bogus",
     "wbj mechanisms: unknown measurement(s) bogus; choose from gain, body, case4, rate"),
    ("sensitivity --out {file}",
     "wbj sensitivity: --out must be a directory, but {file} is a file (see --help)"),
    ("ensemble --workers 0",
     "wbj ensemble: --workers must be a whole number >= 1, got 0 (see --help)"),
    ("walk-cost --table {missing}", "wbj walk-cost: --table must be a walk table "
     "(results/walk.csv, from 'wbj walk --batch'), but {missing} is not a file"),
    ("bench --ticks 0", "wbj bench: --ticks must be a whole number >= 1, got 0 (see --help)"),
    ("study {spec} --store {dir} --limit -1",
     "wbj study: --limit must be a whole number >= 0, got -1"),
    ("study {spec} --store {dir} --workers 0",
     "wbj study: --workers must be a whole number >= 1, got 0"),
    ("study {spec} --out {file}", "wbj study: --store must be a directory, but {file} is a file"),
    ("nosuch", "wbj: unknown command 'nosuch'; choose from " + ", ".join(cli.COMMANDS)
     + " (see --help)"),
    ("--quiet walk", "wbj: options go after the command: wbj walk [options] (see --help)"),
]  # fmt: skip


@pytest.mark.parametrize(("line", "message"), REFUSALS)
def test_a_bad_option_is_refused_in_one_line_before_any_work(stubbed, sandbox, line, message):
    root, names = sandbox
    before = _listing(root)
    status, out, err = _main(_fill(line.split(), names))
    assert (status, out, err) == (2, "", _fill([message], names)[0] + "\n")
    assert _listing(root) == before and not Path(names["{missing}"]).exists()


ACCEPTED = [
    "reproduce --quick --case 3 --cases 1 2 --out {missing} --workers 1 --no-progress",
    "reproduce --quiet --controller hybrid --model soft --engine mujoco",
    "compare --quick --workers 2 --store {dir}",
    "sweep --quick --case 3 --out {dir}",
    "realrobot --quick --case 1 --cases 2 3 --processes 1",
    "sensitivity --workers 1",
    "mechanisms gain rate --processes 1 --out {dir}",
    "ensemble --engine mujoco --workers 1 --out {dir}",
    "ensemble --robot solo12 --variants --engine mujoco --workers 1 --out {dir}",
    "walk --terrain rough --seed 5 --max-height 0.05 --steps 4",
    "walk --terrain stairs --speed 0.03 --no-progress",
    "walk --gif --out {missing}",
    "walk --terrain rough --seed 3 --steps 4 --html {dir}/walk.html --fps 30",
    "reproduce --case 1 --html {missing}",
    "view {file} --no-open",
    "walk --blocks --quick --speed 0.03 --max-height 0.04 --seeds 2 --workers 1",
    "walk --speed-study --quick --no-figure --workers 1",
    "walk --batch --seeds 2 --rough-steps 3 --workers 1",
    "walk-cost --table {table} --workers 2",
    "study {spec} --store {missing} --limit 0 --workers 1",
    "study {spec} --out {missing} --quiet",
    "bench --quick",
    "engines --out {dir}",
    "mujoco-creep --out {dir} --quiet",
]
"""Command lines whose options pass: each reaches its work (the stand-in)."""


@pytest.mark.parametrize("line", ACCEPTED)
def test_every_command_and_flag_the_readme_uses_is_accepted(stubbed, sandbox, line):
    _, names = sandbox
    status, _, err = _main(_fill(line.split(), names))
    assert status == "reached", err


def test_quiet_prints_only_the_last_line(stubbed, monkeypatch, capsys):
    from wbj.experiments import walk

    def three_lines(args, out, progress):
        assert progress is False  # --quiet: no bar either
        print("one\ntwo")
        print("steps=4 distance_m=0.1")
        return 0

    monkeypatch.setattr(walk, "_one_walk", three_lines)
    assert cli.main(["walk", "--quiet"]) == 0
    assert capsys.readouterr().out == "steps=4 distance_m=0.1\n"


def test_help_and_version_exit_0(capsys):
    for argv in (["--help"], ["--version"], *[[name, "--help"] for name in cli.COMMANDS]):
        assert cli.main(argv) == 0, argv
    text = capsys.readouterr().out
    assert "wbj " in text and all(name in text for name in cli.COMMANDS)
    assert "``" not in text and ":func:" not in text and ":mod:" not in text  # no RST markup
    assert cli.main([]) == 2


def test_every_command_has_the_shared_options(capsys):
    """``--no-progress`` and ``--quiet`` everywhere; ``--workers`` wherever a command runs more
    than one process; ``--out`` wherever it writes files (``study``'s is ``--store``)."""
    printing = {"walk-cost", "bench", "view"}  # print only (view: a folder's index, in it)
    # in this process (bench: its timings)
    one_process = {"bench", "engines", "mujoco-creep", "view"}
    for name in cli.COMMANDS:
        assert cli.main([name, "--help"]) == 0
        text = capsys.readouterr().out
        assert "--no-progress" in text and "--quiet" in text, name
        assert ("--out" in text) == (name not in printing), name
        assert ("--workers" in text) == (name not in one_process), name


def test_the_banner_is_not_printed(tmp_path):
    """PyBullet's 'pybullet build time' line, printed when it is imported, is silenced (the
    refusal below imports it: wbj.experiments.walk reaches wbj.sim.world)."""
    command = [sys.executable, "-m", "wbj", "walk", "--seed", "3"]
    out = subprocess.run(command, capture_output=True, text=True, check=False, timeout=120,
                         cwd=tmp_path)  # fmt: skip
    assert out.returncode == 2 and out.stdout == "", out
    assert out.stderr == "python -m wbj walk: --seed applies to --terrain rough only, not flat\n"
    child = subprocess.run([sys.executable, "-c", "import wbj.sim.world"], capture_output=True,
                           text=True, check=True, timeout=120)  # fmt: skip
    assert child.stdout == "" and child.stderr == ""


def test_view_lists_a_folder_and_refuses_a_pick_out_of_range(tmp_path, capsys, monkeypatch):
    from wbj.replay import view

    monkeypatch.setattr(view, "show", SHOW)  # its own work, even after the stand-ins
    for name in ("a.html", "b.html"):
        (tmp_path / name).write_text(f"<!DOCTYPE html><title>{name[0]} run</title>")
    assert cli.main(["view", str(tmp_path), "--pick", "3", "--no-open"], prog="wbj") == 2
    assert capsys.readouterr() == ("", f"wbj view: --pick must be 1..2 ({tmp_path} has 2 "
                                       "replays), got 3\n")  # fmt: skip
    assert not (tmp_path / "index.html").exists()  # refused before any work
    assert cli.main(["view", str(tmp_path), "--no-open", "--quiet"], prog="wbj") == 0
    assert capsys.readouterr().out == f"open {(tmp_path / 'index.html').as_uri()}\n"
    command = [sys.executable, "-m", "wbj", "view", str(tmp_path), "--pick", "2", "--no-open"]
    out = subprocess.run(command, capture_output=True, text=True, check=False, timeout=120)
    assert (out.returncode, out.stderr) == (0, ""), out
    assert out.stdout.splitlines() == ["  1  a.html  a run", "  2  b.html  b run",
                                       f"open {(tmp_path / 'b.html').as_uri()}"]  # fmt: skip


# ---------------------------------------------------------------------------- random flags
VALUES = st.one_of(
    st.integers(-3, 5).map(str),
    st.sampled_from(["{file}", "{file}/sub", "{dir}", "{missing}", "{spec}", "{table}", "", "1.5",
                     "-0.1", "0.05", "nan", "inf", "-", "--", "x" * 300, "flat", "rough",
                     "stairs", "mujoco", "pybullet", "hybrid", "hqp", "gain", "soft", "0x10"]),
    st.text(max_size=8),
)  # fmt: skip
FLAGS = st.sampled_from([
    "--out", "--workers", "--processes", "--case", "--cases", "--no-progress", "--quiet",
    "--quick", "--store", "--scheduler", "--seed", "--max-height", "--terrain", "--steps",
    "--speed", "--batch", "--blocks", "--speed-study", "--seeds", "--rough-steps", "--gif",
    "--engine", "--controller", "--option", "--limit", "--model", "--table", "--ticks",
    "--peer-ticks", "--no-figure", "--html", "--fps", "--pick", "--no-open", "--bogus", "-w",
])  # fmt: skip


@st.composite
def command_lines(draw) -> list[str]:
    """A command (alone, or one of :data:`ACCEPTED`), then flags each with a value or not, and
    at times a stray word."""
    if draw(st.booleans()):
        words = draw(st.sampled_from(ACCEPTED)).split()
    else:
        words = [draw(st.sampled_from(sorted(cli.COMMANDS)))]
        if words[0] == "study" and draw(st.integers(0, 5)):
            words.append("{spec}")
    for _ in range(draw(st.integers(0, 3))):
        words.append(draw(FLAGS))
        if draw(st.integers(0, 3)):
            words.append(draw(VALUES))
    if not draw(st.integers(0, 4)):
        words.insert(draw(st.integers(0, len(words))), draw(st.one_of(FLAGS, VALUES)))
    return words


@settings(max_examples=300, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])  # fmt: skip
@given(words=command_lines())
def test_no_command_line_gives_a_traceback(stubbed, sandbox, words):
    """Whatever the command, flags and values: the work is reached, or status 0 or 2, never an
    exception; a refusal is one line, and nothing is written."""
    root, names = sandbox
    before = _listing(root)
    status, _, err = _main(_fill(words, names))
    event(f"status {status}")
    assert status in ("reached", 0, 2), (words, status, err)
    assert "Traceback" not in err
    if status == 2:
        assert err.count("\n") == 1, (words, err)
    assert _listing(root) == before and not Path(names["{missing}"]).exists()
