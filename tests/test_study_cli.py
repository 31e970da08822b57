"""``python -m wbj study``'s options refused before any work: ``--workers`` 0 or negative,
``--limit`` negative, ``--store`` a file. Each exits with status 2 and one line on stderr naming
the flag and what it expected, writes nothing, and :func:`run_study` raises ValueError with the
same message. Then random flags and values (hypothesis) never give a traceback: status 0 or 2.

In process, :func:`run_study` is replaced by a stand-in that computes nothing (and, in the
refusals, by one that fails the test if it is called at all)."""

from __future__ import annotations

import contextlib
import io
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from wbj.experiments.study import Run, Study, cli, run_study
from wbj.experiments.study import runner as runner_module
from wbj.experiments.study.runner import StudyReport

SPEC = 'cases = [3]\ncontrollers = ["hybrid"]\n'

REFUSALS = [
    (["--workers", "0"], "--workers must be a whole number >= 1, got 0"),
    (["--workers", "-3"], "--workers must be a whole number >= 1, got -3"),
    (["--limit", "-1"], "--limit must be a whole number >= 0, got -1"),
    (["--store", "{file}"], "--store must be a directory, but {file} is a file"),
    (["--store", "{file}/sub"], "--store must be a directory, but {file} is a file"),
]


def _files(root: Path) -> tuple[Path, Path, Path]:
    """A spec, a plain file, and a store path that does not exist, under ``root``."""
    spec, plain = root / "s.toml", root / "plain.txt"
    spec.write_text(SPEC)
    plain.write_text("not a directory\n")
    return spec, plain, root / "store"


def _argv(flags: list[str], spec: Path, plain: Path, store: Path) -> list[str]:
    argv = [str(spec), "--store", str(store), "--no-progress"]
    return argv + [f.replace("{file}", str(plain)) for f in flags]


def _main(argv: list[str]) -> tuple[int, str, str]:
    """``cli.main(argv)``: its status (argparse's exits too) and what it printed."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = cli.main(argv)
        except SystemExit as exc:
            status = exc.code
    return status, out.getvalue(), err.getvalue()


def _listing(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in root.rglob("*") if p.is_file()}


def _no_run(*args, **kwargs):
    raise AssertionError("the study ran")


@pytest.mark.parametrize(("flags", "message"), REFUSALS)
def test_a_bad_option_is_refused_in_one_line_before_any_work(tmp_path, monkeypatch, flags,
                                                             message):  # fmt: skip
    spec, plain, store = _files(tmp_path)
    monkeypatch.setattr(runner_module, "run_study", _no_run)
    before = _listing(tmp_path)
    status, out, err = _main(_argv(flags, spec, plain, store))
    expected = message.replace("{file}", str(plain))
    assert (status, out, err) == (2, "", f"python -m wbj study: {expected}\n")
    assert _listing(tmp_path) == before and not store.exists()


@pytest.mark.parametrize(("flags", "message"), REFUSALS)
def test_run_study_raises_the_same_message(tmp_path, flags, message):
    _, plain, store = _files(tmp_path)
    options = {"workers": None, "limit": None, "store": store}
    options[flags[0].lstrip("-")] = flags[1].replace("{file}", str(plain))
    for name in ("workers", "limit"):
        options[name] = None if options[name] is None else int(options[name])
    study = Study((Run(target=3, controller="hybrid"),))
    with pytest.raises(ValueError) as info:
        run_study(study, options.pop("store"), progress=False, **options)
    assert str(info.value) == message.replace("{file}", str(plain))
    assert not store.exists()


@pytest.mark.parametrize("flags", [["--workers", "0"], ["--limit", "-1"], ["--store", "{file}"]])
def test_the_command_exits_2_with_one_line_and_no_traceback(tmp_path, flags):
    spec, plain, store = _files(tmp_path)
    command = [sys.executable, "-m", "wbj", "study", *_argv(flags, spec, plain, store)]
    out = subprocess.run(command, capture_output=True, text=True, check=False, timeout=120)
    lines = [line for line in out.stderr.splitlines() if not line.startswith("pybullet build")]
    assert out.returncode == 2 and len(lines) == 1, out.stderr
    assert lines[0].startswith("python -m wbj study: --") and "Traceback" not in out.stderr
    assert not store.exists()


def test_an_argument_the_parser_refuses_is_one_line_too(tmp_path):
    spec, plain, store = _files(tmp_path)
    status, out, err = _main(_argv(["--limit", "many"], spec, plain, store))
    assert status == 2 and out == ""
    assert err == ("python -m wbj study: argument --limit: invalid int value: 'many' "
                   "(see --help)\n")  # fmt: skip


# ---------------------------------------------------------------------------- random flags
def _stand_in(study, store, **options) -> StudyReport:
    """run_study computing nothing: the options it got are the ones the command checked."""
    workers, limit = options["workers"], options["limit"]
    assert workers is None or workers >= 1
    assert limit is None or limit >= 0
    return StudyReport(len(study.runs), 0, 0, 0, 0.0, pd.DataFrame(), 0, 0.0, 0.0)


VALUES = st.one_of(
    st.integers(-3, 3).map(str),
    st.sampled_from(["{file}", "{file}/sub", "{store}", "{spec}", "{missing}.toml", "", "1.5",
                     "-", "--", "pybullet", "mujoco", "hqp", "x" * 300, "nan", "0x10"]),
    st.text(max_size=12),
)  # fmt: skip
FLAGS = st.sampled_from(["--workers", "--limit", "--store", "--engine", "--no-progress",
                         "--bogus", "-w", "--work", "--lim", ""])  # fmt: skip


@st.composite
def option_lists(draw) -> list[str]:
    """The command's own flags, each present or not, with a value sane three times in four,
    and at times a stray token."""
    words: list[str] = ["{spec}"] if draw(st.integers(0, 5)) else []
    sane = {"--store": st.sampled_from(["{store}", "{missing}"]),
            "--workers": st.integers(1, 4).map(str), "--limit": st.integers(0, 4).map(str),
            "--engine": st.just("pybullet")}  # fmt: skip
    insane = {"--store": st.sampled_from(["{file}", "{file}/sub", "", "x" * 300]),
              "--workers": VALUES, "--limit": VALUES,
              "--engine": st.sampled_from(["bullet", "", "MUJOCO"])}  # fmt: skip
    for flag in sane:
        if flag == "--store" or draw(st.booleans()):
            words += [flag, draw(sane[flag] if draw(st.integers(0, 3)) else insane[flag])]
    if draw(st.booleans()):
        words.append("--no-progress")
    if not draw(st.integers(0, 4)):
        words.insert(draw(st.integers(0, len(words))), draw(st.one_of(FLAGS, VALUES)))
    return words


TOKENS = st.one_of(st.lists(st.one_of(FLAGS, VALUES), max_size=7), option_lists())


@pytest.fixture(scope="module")
def sandbox(tmp_path_factory):
    root = tmp_path_factory.mktemp("cli")
    spec, plain, store = _files(root)
    return {"{file}": str(plain), "{store}": str(store), "{spec}": str(spec),
            "{missing}": str(root / "missing")}  # fmt: skip


@settings(max_examples=200, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])  # fmt: skip
@given(tokens=TOKENS)
def test_no_flags_or_values_give_a_traceback(sandbox, monkeypatch, tokens):
    """Whatever the flags: status 0 or 2, never an exception; a refusal is one line."""
    monkeypatch.setattr(runner_module, "run_study", _stand_in)
    argv = list(tokens)
    for name, path in sandbox.items():
        argv = [w.replace(name, path) for w in argv]
    status, _, err = _main(argv)
    event(f"status {status}")
    assert status in (0, 2), (argv, status, err)
    assert "Traceback" not in err
    if status == 2 and "usage:" not in err:
        assert err.count("\n") == 1, (argv, err)
    assert not Path(sandbox["{store}"]).exists()  # a stand-in ran, or nothing did
