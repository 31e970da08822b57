"""A study as data: :class:`Run` (one simulation's every input), :class:`Study` (runs in order),
and the TOML form (:func:`load_study`, :func:`study_from_mapping`).

TOML keys (every one optional but ``cases`` or ``walks``)::

    name = "my study"
    cases = [1, 2, "com8_fast"]      # paper cases by number, custom cases by registered name
    walks = ["flat", "rough"]        # crawls on these terrains (kind "walk"), on each robot
    controllers = ["partial-ik", "hybrid"]
    model = "stiff"                  # or models = [...]: names in wbj.sim.config.CONFIGS
    engine = "pybullet"              # or engines = [...]: "pybullet" (default) or "mujoco"
    robot = "solo12"                 # or robots = [...]: a robot's name (wbj.robots.KNOWN) or
                                     # URDF path, its paper cases and its crawl (walks) scaled
                                     # to it; default "littledog", the committed model (see
                                     # Run.robot)
    seeds = [0]                      # or seed = 0 (a walk's rough terrain)
    time_scale = 1.0                 # the case run this many times faster
    time_limit_s = 600               # [s] per run; a run past it becomes a row with its error
    [sim]        # SimConfig fields replaced, for every run
    [gains]      # ControllerGains fields replaced
    [protocol]   # Protocol fields replaced (max_case_time = 0.3 cuts every case short)
    [options]    # options of the kinds (case: scale, keep, residual; walk: steps, option)
    [labels]     # free columns copied to every row (not inputs: they do not enter the key)
    [vary]       # lists of values, every combination: any field above, time_scale, seed,
                 # model, engine or robot
    [sample]     # n points drawn in ranges (scipy.stats.qmc): n, method, seed, ranges
    sample.ranges = { servo_bandwidth = { low = 5.0, high = 400.0, log = true } }
    [design]     # instead of cases/walks/vary/sample: runs built by a function of this table,
    design.function = "module:function"   # function(table) -> sequence of Run (e.g. a Morris
                                          # design of robots, wbj.experiments.claim_map)
    [report]     # after the runs: report.function(study, study_report, store_dir,
    report.function = "module:function"   # scheduler=, workers=, **the rest of the table)

With both ``[vary]`` and ``[sample]`` every combination is crossed with every sample point.
Every value is checked against its field's type before any run, and a list that gives a value
twice, or two runs that are one (equal inputs), are refused; a bad spec raises
:class:`ValueError` naming what was wrong.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import math
import tomllib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from wbj.controllers import DEFAULT_GAINS, ControllerGains
from wbj.controllers.tick import controller_name
from wbj.experiments.study.kinds import CASES, KINDS, resolve
from wbj.protocol import DEFAULT_PROTOCOL, Protocol
from wbj.sim.config import CONFIGS, SimConfig
from wbj.sim.engines import DEFAULT_ENGINE, check_engine

__all__ = ["Run", "Study", "load_study", "study_from_mapping"]

Pairs = tuple[tuple[str, Any], ...]

_GROUPS: dict[str, type] = {"sim": SimConfig, "gains": ControllerGains, "protocol": Protocol}
_DEFAULTS: dict[str, Any] = {"sim": CONFIGS["stiff"], "gains": DEFAULT_GAINS,
                             "protocol": DEFAULT_PROTOCOL}  # fmt: skip
_FIELD_GROUP: dict[str, str] = {
    f.name: group for group, cls in _GROUPS.items() for f in dataclasses.fields(cls)
}
"""Which dataclass a field name belongs to (SimConfig, ControllerGains and Protocol share none)."""
_TOP_KEYS = {"name", "cases", "walks", "controllers", "model", "models", "engine", "engines",
             "robot", "robots", "seed", "seeds",
             "time_scale", "time_limit_s", "sim", "gains", "protocol", "options", "labels",
             "vary", "sample", "design", "report"}  # fmt: skip
SAMPLE_METHODS = ("sobol", "lhs")


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _typed(name: str, value: Any, default: Any) -> Any:
    """``value`` checked against the type of ``default`` (the field's default), normalised:
    numbers to float, arrays to tuples. Raises ValueError naming ``name``."""

    def bad(what: str) -> ValueError:
        return ValueError(f"{name} must be {what}, got {value!r} ({type(value).__name__})")

    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise bad("true or false")
        return value
    if isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise bad("a whole number")
        return value
    if isinstance(default, float) or default is None:
        if not _is_number(value) or not math.isfinite(value):
            raise bad("a finite number")
        return float(value)
    if isinstance(default, str):
        if not isinstance(value, str):
            raise bad("a string")
        return value
    if isinstance(default, tuple):
        if not isinstance(value, list | tuple) or len(value) != len(default):
            raise bad(f"a list of {len(default)} numbers")
        if not all(_is_number(v) and math.isfinite(v) for v in value):
            raise bad(f"a list of {len(default)} finite numbers")
        return tuple(float(v) for v in value)
    raise bad(f"like {default!r}")


def _pairs(values: Mapping[str, Any] | Pairs | None) -> Pairs:
    if not values:
        return ()
    items = values.items() if isinstance(values, Mapping) else values
    return tuple(sorted((str(k), tuple(v) if isinstance(v, list) else v) for k, v in items))


@dataclass(frozen=True)
class Run:
    """Every input of one run (hashable, picklable). Mappings are kept as sorted pairs.

    Attributes:
        kind: a name of :data:`~wbj.experiments.study.kinds.KINDS` (``"case"``, ``"walk"``...).
        target: what the kind runs: a paper case number or a custom case name (``"case"``), a
            terrain (``"walk"``).
        controller: a controller of :mod:`wbj.controllers`.
        model: a name of :data:`wbj.sim.config.CONFIGS`; ``sim`` replaces fields of it.
        sim, gains, protocol: fields of SimConfig, ControllerGains and Protocol replaced.
        seed: the run's seed (a walk's rough terrain; the case kind is deterministic).
        time_scale: [-] the case run this many times faster (:func:`wbj.cases.time_scaled`).
        options: options of the kind (:attr:`Kind.options`), the others at their defaults.
        labels: free columns for the tables; not inputs (they never enter the key).
        engine: the physics engine, a name of :data:`wbj.sim.engines.ENGINES`.
        robot: the robot, a name of :data:`wbj.robots.KNOWN` or a URDF path: its model, and
            the paper cases (:func:`wbj.cases.paper_case`) or the crawl
            (:func:`wbj.locomotion.scale.crawl_scale`) scaled to it; ``""`` (the default)
            and ``"littledog"`` are LittleDog's committed model, whose runs keep the keys they
            had before robots existed. Another robot enters the key by its description's hash
            (:attr:`wbj.robots.RobotDescription.model_hash`), so one robot named two ways (a
            name, a path) is one robot, and a URDF file edited in place is another. Only kinds
            with :attr:`Kind.robots` take one.
    """

    kind: str = "case"
    target: int | str = 1
    controller: str = "hybrid"
    model: str = "stiff"
    sim: Pairs = ()
    gains: Pairs = ()
    protocol: Pairs = ()
    seed: int = 0
    time_scale: float = 1.0
    options: Pairs = ()
    labels: Pairs = field(default=(), compare=False)
    engine: str = DEFAULT_ENGINE
    robot: str = ""

    def __post_init__(self) -> None:
        for name in ("sim", "gains", "protocol", "options", "labels"):
            object.__setattr__(self, name, _pairs(getattr(self, name)))
        self.validate()

    # ------------------------------------------------------------------ checks
    def validate(self) -> None:
        """Raise ValueError naming the first bad input (unknown kind, case, controller, model,
        field or option; a value of the wrong type)."""
        kind = KINDS.get(self.kind)
        if kind is None:
            raise ValueError(f"unknown kind {self.kind!r}; choose one of {sorted(KINDS)}")
        if not isinstance(self.controller, str):
            raise ValueError(f"controller must be a string, got {self.controller!r}")
        object.__setattr__(self, "controller", controller_name(self.controller))
        if self.model not in CONFIGS:
            raise ValueError(f"unknown model {self.model!r}; choose one of {sorted(CONFIGS)}")
        if not isinstance(self.engine, str):
            raise ValueError(f"engine must be a string, got {self.engine!r}")
        check_engine(self.engine)
        object.__setattr__(self, "robot", check_robot(self.robot))
        if self.robot and not kind.robots:
            raise ValueError(f"kind {self.kind!r} runs LittleDog only; it takes no robot "
                             f"({self.robot!r})")  # fmt: skip
        for group in ("sim", "gains", "protocol"):
            cls, base = _GROUPS[group], self._base(group)
            names = {f.name for f in dataclasses.fields(cls)}
            typed = []
            for name, value in getattr(self, group):
                if name not in names:
                    raise ValueError(f"unknown {cls.__name__} field {name!r}")
                typed.append((name, _typed(name, value, getattr(base, name))))
            object.__setattr__(self, group, tuple(typed))
        options = []
        for name, value in self.options:
            if name == "robot" and name not in kind.options:
                raise ValueError(ROBOT_NOT_AN_OPTION)
            if name not in kind.options:
                raise ValueError(f"unknown option {name!r} of kind {self.kind!r}; "
                                 f"its options are {sorted(kind.options)}")  # fmt: skip
            options.append((name, _typed(name, value, kind.options[name])))
        object.__setattr__(self, "options", tuple(options))
        object.__setattr__(self, "seed", _typed("seed", self.seed, 0))
        object.__setattr__(self, "time_scale", _typed("time_scale", self.time_scale, 1.0))
        if not self.time_scale > 0:
            raise ValueError(f"time_scale must be > 0, got {self.time_scale}")
        for group in ("sim", "gains", "protocol"):  # the dataclasses' own checks
            self._resolved(group)
        if kind.check is not None:
            resolve(kind.check)(self)

    def _base(self, group: str):
        return CONFIGS[self.model] if group == "sim" else _DEFAULTS[group]

    def _resolved(self, group: str):
        try:
            return dataclasses.replace(self._base(group), **dict(getattr(self, group)))
        except TypeError as exc:
            raise ValueError(f"{_GROUPS[group].__name__}: {exc}") from None

    # ------------------------------------------------------------------ resolved inputs
    def sim_config(self) -> SimConfig:
        """The robot: the named model with :attr:`sim` replaced."""
        return self._resolved("sim")

    def controller_gains(self) -> ControllerGains:
        return self._resolved("gains")

    def run_protocol(self) -> Protocol:
        return self._resolved("protocol")

    def option(self, name: str) -> Any:
        """The option ``name``: as given, or the kind's default."""
        return dict(self.options).get(name, KINDS[self.kind].options[name])

    def inputs(self) -> dict[str, Any]:
        """Everything that determines the run's result, resolved (the content of its key): the
        full SimConfig, gains and protocol (so one robot named two ways is one robot), every
        option with its default."""
        return {
            "kind": self.kind, "target": self.target, "controller": self.controller,
            "engine": self.engine, "sim": dataclasses.asdict(self.sim_config()),
            "gains": dataclasses.asdict(self.controller_gains()),
            "protocol": dataclasses.asdict(self.run_protocol()),
            "seed": self.seed, "time_scale": self.time_scale,
            "options": {n: self.option(n) for n in sorted(KINDS[self.kind].options)},
            **self._robot_inputs(),
        }  # fmt: skip

    def _robot_inputs(self) -> dict[str, str]:
        """The robot's description hash (the robot itself, however named: a URDF path whose
        file changed is another robot); nothing for LittleDog's default ``""``, so its runs'
        keys are those from before robots existed."""
        if not self.robot:
            return {}
        from wbj.robots import load_cached

        return {"robot_sha256": load_cached(self.robot).model_hash}

    def robot_model(self):
        """The run's :class:`wbj.robots.Robot` (``None``: LittleDog's committed model)."""
        if not self.robot:
            return None
        from wbj.robots import load_cached

        return load_cached(self.robot)

    def columns(self) -> dict[str, Any]:
        """The run's columns in ``runs.parquet``: what it names, and every field it sets."""
        out: dict[str, Any] = {
            "kind": self.kind, "case": _case_label(self.kind, self.target),
            "controller": self.controller, "model": self.model, "engine": self.engine,
            "seed": self.seed, "time_scale": self.time_scale,
        }  # fmt: skip
        if self.robot:  # LittleDog's rows keep the columns they had (Store.frame fills them)
            out["robot"] = self.robot
        for group in ("sim", "gains", "protocol", "options"):
            out.update({k: list(v) if isinstance(v, tuple) else v for k, v in getattr(self, group)})
        out.update(dict(self.labels))
        return out


ROBOT_NOT_AN_OPTION = (
    "robot is not an option: a run names its robot by its robot field (Run(robot=...)), a spec "
    'by robot = "NAME_OR_PATH" or robots = [...] (or [vary] robot), for walks as for cases'
)
"""The refusal of an option ``robot`` (a walk's robot was once one)."""

LITTLEDOG = "littledog"
"""The known name of LittleDog's committed model, the default robot (``Run.robot == ""``)."""


def check_robot(robot: Any) -> str:
    """``robot`` as a run names it: ``""`` for LittleDog (``""`` or ``"littledog"``), else the
    name or URDF path, checked by loading it (:func:`wbj.robots.load_cached`). ValueError
    naming what was wrong: not a string, an unknown name, a missing file, a URDF that is not a
    3-DOF point-foot quadruped."""
    if not isinstance(robot, str):
        raise ValueError(f"robot must be a robot's name or a URDF path, got {robot!r} "
                         f"({type(robot).__name__})")  # fmt: skip
    if robot.strip().lower() in ("", LITTLEDOG):
        return ""
    from wbj.robots import load_cached

    try:
        load_cached(robot)
    except ValueError as exc:
        raise ValueError(f"robot {robot!r}: {exc}") from None
    return robot


def _case_label(kind: str, target: int | str) -> str:
    if kind == "case" and isinstance(target, int):
        return f"case{target}"
    return str(target)


@dataclass(frozen=True)
class Study:
    """Runs in order, a name, the per-run time limit [s] (``None``: none) and the spec's
    ``[report]`` table (``function`` and its options; empty: no report)."""

    runs: tuple[Run, ...]
    name: str = "study"
    time_limit_s: float | None = 600.0
    report: Pairs = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "runs", tuple(self.runs))
        object.__setattr__(self, "report", _pairs(self.report))
        if self.report:
            function = dict(self.report).get("function")
            if not isinstance(function, str):
                raise ValueError(f"report.function must be a 'module:function' string, "
                                 f"got {function!r}")  # fmt: skip
            resolve(function)
        if not self.runs:
            raise ValueError("a study needs at least one run")
        if not all(isinstance(r, Run) for r in self.runs):
            raise ValueError("a study's runs must be Run instances")
        limit = self.time_limit_s
        if limit is not None and not (_is_number(limit) and limit > 0):
            raise ValueError(f"time_limit_s must be a number > 0 [s], got {limit!r}")


# ---------------------------------------------------------------------------- TOML
def load_study(path: str | Path) -> Study:
    """Read and check the TOML spec at ``path`` (see the module docstring)."""
    try:
        data = tomllib.loads(Path(path).read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not valid TOML: {exc}") from None
    except OSError as exc:
        raise ValueError(f"{path}: cannot read the spec: {exc.strerror}") from None
    return study_from_mapping(data, name=Path(path).stem)


def _list(data: Mapping[str, Any], one: str, many: str, default: list) -> list:
    if one in data and many in data:
        raise ValueError(f"give {one!r} or {many!r}, not both")
    if many in data:
        values = data[many]
        if not isinstance(values, list) or not values:
            raise ValueError(f"{many} must be a non-empty list, got {values!r}")
        return values
    return [data[one]] if one in data else default


def _table(data: Mapping[str, Any], name: str) -> dict[str, Any]:
    value = data.get(name, {})
    if not isinstance(value, dict):
        raise ValueError(f"[{name}] must be a table, got {value!r}")
    return dict(value)


def _check_case(target: Any) -> int | str:
    if isinstance(target, bool) or not isinstance(target, int | str):
        raise ValueError(f"a case is a paper case number or a custom case name, got {target!r}")
    if isinstance(target, int) and target not in (1, 2, 3, 4):
        raise ValueError(f"unknown case {target!r}: paper cases are 1, 2, 3 and 4")
    if isinstance(target, str) and target not in CASES:
        raise ValueError(f"unknown case {target!r}; custom cases are {sorted(CASES)}")
    return target


def _place(name: str, kinds: Iterable[str]) -> str:
    """Where a varied or sampled name goes: a field group, an option, or the run itself."""
    if name in ("time_scale", "seed", "model", "engine", "robot"):
        return name
    if name in _FIELD_GROUP:
        return _FIELD_GROUP[name]
    if any(name in KINDS[k].options for k in kinds):
        return "options"
    raise ValueError(
        f"unknown field {name!r}: not a SimConfig, ControllerGains or Protocol field, an option "
        f"of {sorted(set(kinds))}, time_scale, seed, model, engine or robot"
    )


def _sample_points(sample: Mapping[str, Any], kinds: set[str]) -> list[dict[str, float]]:
    unknown = set(sample) - {"n", "method", "seed", "ranges"}
    if unknown:
        raise ValueError(f"unknown key(s) in [sample]: {sorted(unknown)}")
    n, method, seed = sample.get("n"), sample.get("method", "sobol"), sample.get("seed", 0)
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"sample.n must be a whole number >= 1, got {n!r}")
    if method not in SAMPLE_METHODS:
        raise ValueError(f"sample.method must be one of {SAMPLE_METHODS}, got {method!r}")
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise ValueError(f"sample.seed must be a whole number, got {seed!r}")
    ranges = sample.get("ranges")
    if not isinstance(ranges, dict) or not ranges:
        raise ValueError("sample.ranges must be a table of {low, high[, log]} per field")
    bounds = []
    for name, r in ranges.items():
        _place(name, kinds)
        if (
            not isinstance(r, dict)
            or set(r) - {"low", "high", "log"}
            or not {"low", "high"} <= set(r)
        ):
            raise ValueError(f"sample.ranges.{name} must be {{ low, high[, log] }}, got {r!r}")
        low, high, log = r["low"], r["high"], r.get("log", False)
        if not (_is_number(low) and _is_number(high)):
            raise ValueError(f"sample.ranges.{name}: low and high must be numbers")
        if not low < high:
            raise ValueError(f"sample.ranges.{name}: low ({low}) must be < high ({high})")
        if not isinstance(log, bool):
            raise ValueError(f"sample.ranges.{name}.log must be true or false")
        if log and not low > 0:
            raise ValueError(f"sample.ranges.{name}: a log range needs low > 0, got {low}")
        bounds.append((name, float(low), float(high), log))
    from scipy.stats import qmc

    d = len(bounds)
    engine = (
        qmc.Sobol(d, scramble=True, seed=seed)
        if method == "sobol"
        else qmc.LatinHypercube(d, seed=seed)
    )
    unit = engine.random(n) if method == "lhs" else engine.random_base2(math.ceil(math.log2(n)))[:n]
    points = []
    for u in unit:
        point = {}
        for (name, low, high, log), x in zip(bounds, u, strict=True):
            value = (
                math.exp(math.log(low) + x * (math.log(high) - math.log(low)))
                if log
                else low + x * (high - low)
            )
            point[name] = value
        points.append(point)
    return points


def study_from_mapping(data: Mapping[str, Any], name: str = "study") -> Study:
    """The :class:`Study` of a parsed TOML spec; ValueError names the first bad entry."""
    unknown = set(data) - _TOP_KEYS
    if unknown:
        raise ValueError(f"unknown key(s) {sorted(unknown)}; the keys are {sorted(_TOP_KEYS)}")
    report = _table(data, "report")
    limit = data.get("time_limit_s", 600.0)
    if "design" in data:
        return _designed_study(data, str(data.get("name", name)), limit, report)
    targets = [("case", _check_case(c)) for c in _list(data, "case", "cases", [])]
    targets += [("walk", w) for w in _list(data, "walk", "walks", [])]
    if not targets:
        raise ValueError("a study needs cases = [...] or walks = [...]")
    kinds = {k for k, _ in targets}
    controllers = _list(data, "controller", "controllers", ["hybrid"])
    models = _list(data, "model", "models", ["stiff"])
    engines = _list(data, "engine", "engines", [DEFAULT_ENGINE])
    robots = _list(data, "robot", "robots", [""])
    seeds = _list(data, "seed", "seeds", [0])
    base = {group: _table(data, group) for group in ("sim", "gains", "protocol", "options")}
    for key in base["options"]:
        if key == "robot" and not any(key in KINDS[k].options for k in kinds):
            raise ValueError(ROBOT_NOT_AN_OPTION)
        if not any(key in KINDS[k].options for k in kinds):
            raise ValueError(f"unknown option {key!r} of {sorted(kinds)}")
    lists = {"cases": [t for k, t in targets if k == "case"],
             "walks": [t for k, t in targets if k == "walk"], "controllers": controllers,
             "models": models, "engines": engines, "robots": robots,
             "seeds": seeds}  # fmt: skip
    for many, values in lists.items():
        _check_once(many, values)
    labels = _table(data, "labels")
    vary = _table(data, "vary")
    for key, values in vary.items():
        _place(key, kinds)
        if not isinstance(values, list) or not values:
            raise ValueError(f"vary.{key} must be a non-empty list of values, got {values!r}")
        _check_once(f"vary.{key}", values)
    points = _sample_points(_table(data, "sample"), kinds) if "sample" in data else [{}]
    both = sorted(set(vary) & set(points[0]))
    if both:
        raise ValueError(f"{both} both varied and sampled; give each field in one of them")
    combos = [dict(zip(vary, values, strict=True)) for values in itertools.product(*vary.values())]
    runs = []
    for kind, target in targets:
        for combo, point, robot, model, engine, seed, controller in itertools.product(
            combos, points, robots, models, engines, seeds, controllers
        ):
            fields = {"time_scale": data.get("time_scale", 1.0), "seed": seed, "model": model,
                      "engine": engine, "robot": robot}  # fmt: skip
            groups = {g: dict(v) for g, v in base.items()}
            for key, value in {**combo, **point}.items():
                place = _place(key, kinds)
                if place in fields:
                    fields[place] = value
                elif place != "options" or key in KINDS[kind].options:
                    groups[place][key] = value
            groups["options"] = {k: v for k, v in groups["options"].items()
                                 if k in KINDS[kind].options}  # fmt: skip
            runs.append(Run(kind=kind, target=target, controller=controller, labels=labels,
                            **groups, **fields))  # fmt: skip
    _check_distinct(runs)
    return Study(tuple(runs), name=str(data.get("name", name)), time_limit_s=limit,
                 report=report)  # fmt: skip


def _check_once(name: str, values: Sequence[Any]) -> None:
    """ValueError if the spec's list ``name`` gives one value twice (of one type: 50 and 50.0
    are left to :func:`_check_distinct`, which sees them once read)."""
    for i, value in enumerate(values):
        if any(type(v) is type(value) and v == value for v in values[:i]):
            raise ValueError(f"{name} lists {value!r} twice; give each value once")


def _check_distinct(runs: Sequence[Run]) -> None:
    """ValueError if two runs of the spec are one run (equal inputs, so one key): a value
    repeated once read (50 and 50.0 of a float field) or a varied option that one
    kind of the spec does not take."""
    seen: dict[str, int] = {}
    for i, run in enumerate(runs):
        text = json.dumps(run.inputs(), sort_keys=True, allow_nan=True)
        if text in seen:
            what = _case_label(run.kind, run.target)
            what = what if run.kind == "case" else f"{run.kind} {what}"
            raise ValueError(
                f"runs {seen[text] + 1} and {i + 1} of the spec are the same run ({what}, "
                f"{run.controller}): a value given twice (once read), or a varied option its "
                f"kind does not take; give each run once"
            )
        seen[text] = i


def _designed_study(data: Mapping[str, Any], name: str, limit: Any,
                    report: Mapping[str, Any]) -> Study:  # fmt: skip
    """A study whose runs ``design.function(table)`` builds (the rest of ``[design]``)."""
    alone = {"name", "time_limit_s", "design", "report"}
    if set(data) - alone:
        raise ValueError(f"[design] builds the runs itself; remove {sorted(set(data) - alone)}")
    table = _table(data, "design")
    function = table.pop("function", None)
    if not isinstance(function, str):
        raise ValueError(f"design.function must be a 'module:function' string, got {function!r}")
    runs = resolve(function)(table)
    if isinstance(runs, Run) or not all(isinstance(r, Run) for r in runs):
        raise ValueError(f"design.function {function} must give a sequence of Run")
    return Study(tuple(runs), name=name, time_limit_s=limit, report=report)


def runs_product(**axes: Sequence[Any]) -> list[dict[str, Any]]:
    """Every combination of ``axes`` as dicts (helper for drivers building runs in Python)."""
    return [dict(zip(axes, values, strict=True)) for values in itertools.product(*axes.values())]
