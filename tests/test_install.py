"""``pip install .`` gives a complete, working wbj: a wheel built from this checkout, installed in
a fresh virtual environment that cannot see the checkout, runs ``wbj reproduce --quick`` and a
4-step ``wbj walk`` from another directory, writing only under ``--out``.

The environment holds the wheel and exactly the distributions its core ``Requires-Dist`` needs
(their requirements followed recursively), linked from this test's own environment rather than
downloaded: it runs in about a minute and a half offline (the wheel's build fetches setuptools,
its build requirement, from the package index unless pip has it cached), and a runtime module
missing from pyproject's dependencies fails to import there, as it would after
``pip install wbj``. ``pip check`` then holds every declared bound against the linked versions
(the pins of requirements.txt). :func:`test_every_imported_package_is_declared` checks the same
for the extras, statically.
"""

from __future__ import annotations

import ast
import importlib.metadata as metadata
import os
import shutil
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

import pytest
from packaging.requirements import Requirement

ROOT = Path(__file__).resolve().parents[1]
TIMEOUT = 600  # [s] per command; the whole test takes ~90 s on two shared cores
SOURCES = ("pyproject.toml", "setup.py", "README.md", "wbj", "studies")
"""What the wheel is built from (derivations/ is not in a wheel)."""
IGNORED = shutil.ignore_patterns("__pycache__", "*.so", "*.egg-info")


def _run(command: list[str], cwd: Path, env: dict[str, str] | None = None):
    return subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=TIMEOUT, check=False)  # fmt: skip


def _closure(requirements: list[str]) -> dict[str, metadata.Distribution]:
    """The installed distributions ``requirements`` need (markers evaluated, no extras), with
    theirs, recursively; by normalised name."""
    found: dict[str, metadata.Distribution] = {}
    todo = [Requirement(r) for r in requirements]
    while todo:
        req = todo.pop()
        if req.marker is not None and not req.marker.evaluate({"extra": ""}):
            continue
        name = req.name.lower().replace("_", "-")
        if name in found:
            continue
        dist = metadata.distribution(req.name)
        assert dist.version in req.specifier or not req.specifier, (req, dist.version)
        found[name] = dist
        todo += [Requirement(r) for r in dist.requires or ()]
    return found


def _link(dists: dict[str, metadata.Distribution], site: Path) -> None:
    """Symlink every top-level file and directory of ``dists`` into ``site``."""
    for dist in dists.values():
        base = Path(dist.locate_file(""))
        tops = {Path(f).parts[0] for f in dist.files or () if not str(f).startswith("..")}
        for top in tops:
            source, target = base / top, site / top
            if source.exists() and not target.exists() and not top.endswith(".pth"):
                target.symlink_to(source)


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> tuple[Path, Path]:
    """A fresh virtual environment with the wheel of this checkout and its core dependencies;
    its ``bin/`` and its site-packages."""
    root = tmp_path_factory.mktemp("install")
    source, wheels = root / "source", root / "wheels"
    source.mkdir()
    for name in SOURCES:  # a copy: the build writes build/ and wbj.egg-info beside its sources
        if (ROOT / name).is_dir():
            shutil.copytree(ROOT / name, source / name, ignore=IGNORED)
        else:
            shutil.copy2(ROOT / name, source / name)
    built = _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(wheels),
                  str(source)], cwd=root, env=_clean_env())  # fmt: skip
    assert built.returncode == 0, built.stderr
    (wheel,) = wheels.glob("wbj-*.whl")
    env_dir = root / "venv"
    venv.EnvBuilder(with_pip=False, symlinks=True).create(env_dir)
    bin_dir = env_dir / "bin"
    purelib = sysconfig.get_path("purelib", vars={"base": str(env_dir),
                                                  "platbase": str(env_dir)})  # fmt: skip
    site = Path(purelib)
    from zipfile import ZipFile

    with ZipFile(wheel) as zf:
        meta = next(n for n in zf.namelist() if n.endswith(".dist-info/METADATA"))
        requires = [line.split(":", 1)[1].strip() for line in zf.read(meta).decode().splitlines()
                    if line.startswith("Requires-Dist:")]  # fmt: skip
    _link(_closure(requires), site)
    pip = [sys.executable, "-m", "pip", "--python", str(bin_dir / "python")]
    done = _run(
        [*pip, "install", "--no-deps", "--no-index", "-q", str(wheel)], cwd=root, env=_clean_env()
    )
    assert done.returncode == 0, done.stderr
    return bin_dir, site


def _clean_env() -> dict[str, str]:
    """This process's environment without anything that would put the checkout on the path."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME",
                                                             "VIRTUAL_ENV")}  # fmt: skip
    env["PATH"] = os.pathsep.join(p for p in env.get("PATH", "").split(os.pathsep)
                                  if ".venv" not in p)  # fmt: skip
    return env


def _listing(site: Path) -> set[str]:
    return {str(p.relative_to(site)) for p in site.rglob("*")
            if "__pycache__" not in p.parts and not p.is_symlink()}  # fmt: skip


def test_the_wheel_installs_and_runs_from_anywhere(installed, tmp_path):
    bin_dir, site = installed
    env, elsewhere = _clean_env(), tmp_path / "elsewhere"
    elsewhere.mkdir()
    python, wbj = str(bin_dir / "python"), str(bin_dir / "wbj")
    check = _run([sys.executable, "-m", "pip", "--python", python, "check"], cwd=elsewhere, env=env)
    assert check.returncode == 0, check.stdout + check.stderr  # every bound holds
    where = _run([python, "-c", "import wbj, sys; print(wbj.__file__);"
                  "import importlib.util as u; print(u.find_spec('derivations'))"],
                 cwd=elsewhere, env=env)  # fmt: skip
    assert where.returncode == 0, where.stderr
    assert where.stdout.splitlines() == [str(site / "wbj" / "__init__.py"), "None"]
    version = _run([wbj, "--version"], cwd=elsewhere, env=env)
    assert version.stdout == f"wbj {metadata.version('wbj')}\n", version

    before = _listing(site)
    out = tmp_path / "out"
    rep = _run([wbj, "reproduce", "--quick", "--out", str(out), "--workers", "2",
                "--no-progress"], cwd=elsewhere, env=env)  # fmt: skip
    assert rep.returncode == 0, rep.stderr[-3000:]
    assert "pybullet build time" not in rep.stdout + rep.stderr
    assert (out / "results" / "summary.csv").is_file()
    assert len(list((out / "figures").glob("fig*_case*.png"))) == 5  # figures 1-5
    assert (out / "results" / "claims.md").is_file()

    walk = _run([wbj, "walk", "--steps", "4", "--no-progress"], cwd=elsewhere, env=env)
    assert walk.returncode == 0, walk.stderr[-3000:]
    assert walk.stdout.splitlines()[-1].startswith("steps=4 "), walk.stdout
    assert walk.stderr == ""  # no banner, no bar
    assert _listing(site) == before  # nothing written into the installed package
    assert sorted(p.name for p in elsewhere.iterdir()) == []  # nor into the current directory


def test_the_installed_copy_finds_its_specs_and_names_missing_extras(installed, tmp_path):
    bin_dir, site = installed
    env, wbj = _clean_env(), str(bin_dir / "wbj")
    spec = _run([str(bin_dir / "python"), "-c", "from wbj.experiments.paths import study_spec;"
                 "print(study_spec('ensemble.toml'))"], cwd=tmp_path, env=env)  # fmt: skip
    assert spec.stdout.strip() == str(site / "wbj" / "studies" / "ensemble.toml"), spec
    # a spec named by its checkout path is found among the installed ones
    study = _run([wbj, "study", "studies/period.toml", "--store", str(tmp_path / "s"),
                  "--limit", "-1"], cwd=tmp_path, env=env)  # fmt: skip
    assert (study.returncode, study.stderr) == (
        2,
        "wbj study: --limit must be a whole number >= 0, got -1\n",
    )
    helped = _run([wbj, "bench", "--help"], cwd=tmp_path, env=env)
    assert helped.returncode == 0 and "peers" in helped.stdout, helped.stderr
    bench = _run([wbj, "bench", "--quick"], cwd=tmp_path, env=env)
    assert (bench.returncode, bench.stderr) == (
        1,
        "wbj bench: needs pinocchio, which is not installed: pip install 'wbj[peers]'\n",
    )


def _imports(path: Path) -> set[str]:
    """The top-level modules ``path`` imports (absolute imports only)."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            names.add(node.module.split(".")[0])
    return names


def test_every_imported_package_is_declared():
    """Every third-party module wbj imports belongs to a distribution that pyproject.toml
    declares, as a dependency or in an extra."""
    import tomllib

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    declared = [*project["dependencies"]]
    for extra in project["optional-dependencies"].values():
        declared += [r for r in extra if not r.startswith("wbj[")]
    names = {Requirement(r).name.lower().replace("_", "-") for r in declared}
    owners = {**metadata.packages_distributions(), "pinocchio": ["pin"]}  # pin: a cmeel wheel
    modules = set().union(*(_imports(p) for p in (ROOT / "wbj").rglob("*.py")))
    third_party = modules - set(sys.stdlib_module_names) - {"wbj", "derivations", "__future__"}

    def owned(module: str) -> set[str]:
        return {d.lower().replace("_", "-") for d in owners.get(module, [module])}

    missing = {m: owners.get(m) for m in third_party if not owned(m) & names}
    assert not missing, missing
