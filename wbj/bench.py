"""Benchmark: wbj's generated ticks vs the Pinocchio + numpy reference, and pink / PlaCo peers.

``python -m wbj bench`` calls :func:`main`. On the same seeded states (joints near nominal inside
the limits, body rotated up to 30°) it

1. checks that wbj's tick (``wbj.controllers.make_tick``) and the reference
   (:func:`wbj.reference.control_law.reference_tick`) agree to 1e-9 on every controller and stance
   set — a larger difference makes the exit status 1;
2. times one tick of each controller, wbj and reference, with three stance feet (FR swinging, as in
   the paper's cases 2–4), each call timed alone with ``time.perf_counter_ns`` after a warm-up;
   wbj twice: through ``Tick.packed`` (the measured state and commands as one (36,) array: one copy
   in, one generated call, one copy out) and through ``Tick.__call__`` (five separate arrays, shape
   checks, a named output of three copies);
3. times one IK step of pink (daqp) and PlaCo on the same three-stance COM + swing-foot task;
4. times a whole 1 ms control period in a run (state, tick, servo command, step, log) against
   PyBullet's bare step (:func:`wbj.timing.measure_period`), with the hybrid, task-priority
   and hqp ticks;
5. times the hybrid's generated tick of solo12 and a1 (``make_tick(..., robot=robot)``, each
   robot's own code) against LittleDog's committed one, interleaved
   (:func:`time_robot_ticks`; issue 28 asks for at most :data:`ROBOT_TICK_RATIO` times
   LittleDog's);
6. times the hybrid's whole control period of LittleDog, solo12 and a1 on both engines against
   the engine's bare step, with its parts (:func:`wbj.timing.period_rows`; issue 28: within
   2x the bare step).

The last line is ``tick_us=<wbj hybrid median, packed> baseline_us=<reference hybrid median>
speedup=<ratio> placo_us=<PlaCo median>`` (microseconds).
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from wbj.cli.invoke import invoke
from wbj.cli.options import Parser, add_progress, positive_int
from wbj.controllers import make_tick, pack
from wbj.controllers.gains import ControllerGains
from wbj.model import Q_NOMINAL, STANCE_SETS

if TYPE_CHECKING:  # the reference needs Pinocchio (the peers extra): imported when it runs
    from wbj.reference.sampling import State

STANCE = ("FL", "BL", "BR")  # three stance feet, FR swinging
AGREEMENT_TOL = 1e-9  # [rad/s], [m]
N_STATES = 100
PERIOD_CONTROLLERS = ("hybrid", "task-priority", "hqp")  # whole-period timing
BENCH_ROBOTS = ("littledog", "solo12", "a1")  # littledog: the committed code (robot=None)
ROBOT_TICK_RATIO = 1.5  # issue 28: a robot's hybrid tick within 1.5x LittleDog's
ROUNDS = 10  # robot ticks are timed in interleaved rounds, so a change of load hits all alike


def _blas_info() -> str:
    """numpy version and the BLAS it was built with (and OPENBLAS_CORETYPE, if set)."""
    try:
        cfg = np.show_config(mode="dicts")
        blas = cfg["Build Dependencies"]["blas"]
        name = f"{blas.get('name', '?')} {blas.get('version', '')}".strip()
    except Exception:  # older numpy: no dict mode
        name = "unknown"
    core = os.environ.get("OPENBLAS_CORETYPE")
    extra = f", OPENBLAS_CORETYPE={core}" if core else ""
    return f"numpy {np.__version__}, BLAS {name}{extra}"


COB_OFFSET = np.array([0.004, -0.002, 0.011])  # [m] a COB-minus-COM reference offset for the checks


def _reference_call(controller: str, stance: Sequence[str], gains: ControllerGains):
    from wbj.reference.control_law import reference_tick

    def call(st: State, R_ref: np.ndarray, q_0: np.ndarray):
        return reference_tick(
            controller,
            stance,
            st.x_b,
            st.R_b,
            st.q_a,
            st.com_ref,
            st.swing_ref(stance),
            R_ref,
            q_0,
            gains,
            cob_offset=COB_OFFSET,
        )

    return call


def check_agreement(states: Sequence[State], gains: ControllerGains) -> dict[str, float]:
    """Largest |wbj − reference| over ``states`` of ``qd_a``, ``com_world`` and ``swing_world``,
    per ``controller/stance`` (every controller of the reference, all five stance sets)."""
    from wbj.reference.control_law import CONTROLLERS

    worst: dict[str, float] = {}
    for controller in CONTROLLERS:
        for stance in STANCE_SETS:
            tick = make_tick(controller, stance, gains=gains, cob_offset=COB_OFFSET)
            ref_call = _reference_call(controller, stance, gains)
            err = 0.0
            for st in states:
                tick.set_reference(st.R_ref, st.q_0)
                a = tick(st.x_b, st.R_b, st.q_a, st.com_ref, st.swing_ref(stance))
                b = ref_call(st, st.R_ref, st.q_0)
                for field in ("qd_a", "com_world", "swing_world"):
                    diff = np.asarray(getattr(a, field)) - getattr(b, field)
                    err = max(err, float(np.abs(diff).max()))
            worst[f"{controller}/{'-'.join(stance)}"] = err
    return worst


def time_calls(call: Callable[[object], object], states: Sequence[object], n: int, warmup: int):
    """Per-call durations [µs] of ``n`` calls cycling through ``states`` (the prepared inputs)
    after ``warmup`` calls."""
    for k in range(warmup):
        call(states[k % len(states)])
    out = np.empty(n)
    for k in range(n):
        st = states[k % len(states)]
        t0 = time.perf_counter_ns()
        call(st)
        out[k] = time.perf_counter_ns() - t0
    return out / 1e3


def time_peer(peer, states: Sequence[State], n: int, warmup: int) -> np.ndarray:
    """Per-step durations [µs] of a peer: ``setup`` (untimed) on a state, one timed ``step``."""
    targets = [(st.com_ref[:3], st.swing_ref(STANCE)[:3]) for st in states]
    out = np.empty(n)
    for k in range(-warmup, n):
        i = k % len(states)
        st = states[i]
        peer.setup(st.q_a, st.R_b, st.x_b, STANCE)
        t0 = time.perf_counter_ns()
        peer.step(*targets[i])
        dt = time.perf_counter_ns() - t0
        if k >= 0:
            out[k] = dt
    return out / 1e3


def robot_tick_inputs(name: str, n: int, seed: int) -> list[np.ndarray]:
    """``n`` packed (36,) inputs of the hybrid's tick for robot ``name``: seeded states inside
    its joint limits, body tilted up to 30° (:func:`wbj.reference.robot_checks.robot_states`),
    the COM and the swing foot FR commanded a few centimetres off their measured points."""
    from wbj import robots
    from wbj.reference.robot_checks import robot_states

    robot = robots.load(name)
    rng = np.random.default_rng(seed)
    out = []
    for st in robot_states(robot, n, seed=seed).states:
        points = robot.kinematics.world_points(st.x_b, st.R_b, st.q_a)
        com_ref = np.r_[points.com_world + rng.uniform(-0.02, 0.02, 3), rng.uniform(-0.1, 0.1, 3)]
        swing = points.feet_world[1]  # FR
        swing_ref = np.r_[swing + rng.uniform(-0.02, 0.02, 3), rng.uniform(-0.1, 0.1, 3)]
        out.append(pack(st.x_b, st.R_b, st.q_a, com_ref, swing_ref))
    return out


def time_robot_ticks(
    names: Sequence[str], n: int, warmup: int, n_states: int, seed: int
) -> dict[str, np.ndarray]:
    """Per-call durations [µs] of the hybrid's packed tick (stance :data:`STANCE`) of each
    robot in ``names`` (``"littledog"``: its committed code, ``robot=None``; any other name:
    ``make_tick(..., robot=wbj.robots.load(name))``), ``n`` calls each, timed in
    :data:`ROUNDS` interleaved rounds."""
    from wbj import robots

    ticks, inputs = {}, {}
    for name in names:
        robot = None if name == "littledog" else robots.load(name)
        ticks[name] = make_tick("hybrid", STANCE, robot=robot, cob_offset=np.zeros(3))
        inputs[name] = robot_tick_inputs(name, n_states, seed)
    per_round = max(1, n // ROUNDS)
    samples: dict[str, list[np.ndarray]] = {name: [] for name in names}
    for _ in range(ROUNDS):
        for name in names:
            samples[name].append(time_calls(ticks[name].packed, inputs[name], per_round, warmup))
    return {name: np.concatenate(s) for name, s in samples.items()}


def _row(name: str, samples: np.ndarray) -> str:
    med, p95 = np.median(samples), np.percentile(samples, 95)
    return f"{name:<28} {len(samples):>7d} {med:>11.1f} {p95:>11.1f}"


DESCRIPTION = (
    "Time the controller tick against the Pinocchio reference and the pink and PlaCo peers "
    "(needs the peers extra: pip install 'wbj[peers]'). Prints only; exit status 1 if wbj and "
    "the reference disagree."
)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``wbj bench`` (no progress bar: it would perturb the timings, so
    ``--no-progress`` changes nothing)."""
    parser.add_argument("--quick", action="store_true", help="a few ticks only (for tests)")
    parser.add_argument("--ticks", type=positive_int, default=10_000, metavar="N",
                        help="timed ticks per controller (default: 10000)")  # fmt: skip
    parser.add_argument("--peer-ticks", type=positive_int, default=2_000, metavar="N",
                        help="timed steps per peer (default: 2000)")  # fmt: skip
    parser.add_argument("--seed", type=int, default=2007,
                        help="seed of the sampled states (default: 2007)")  # fmt: skip
    add_progress(parser)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark; returns the exit status (1 if wbj and the reference disagree)."""
    parser = Parser(prog="python -m wbj bench", description=DESCRIPTION)
    add_arguments(parser)
    return invoke(parser, run, argv)


def run(args: argparse.Namespace) -> int:
    """Run the benchmark with the parsed ``args``; its exit status."""
    from wbj.reference.control_law import CONTROLLERS
    from wbj.reference.sampling import random_states

    n_ticks, n_peer, warmup, n_states = args.ticks, args.peer_ticks, 200, N_STATES
    if args.quick:
        n_ticks, n_peer, warmup, n_states = 30, 10, 5, 5

    gains = ControllerGains()
    states = random_states(n_states, seed=args.seed)
    print(f"wbj bench: {platform.python_implementation()} {platform.python_version()}, "
          f"{_blas_info()}, {os.cpu_count()} CPUs")  # fmt: skip
    print(f"states: {n_states} seeded (seed {args.seed}); timed stance {'-'.join(STANCE)}; "
          f"warm-up {warmup} calls; each call timed alone (perf_counter_ns)")  # fmt: skip

    status = 0
    worst = check_agreement(states, gains)
    bad = {k: v for k, v in worst.items() if not v <= AGREEMENT_TOL}
    print(f"agreement wbj vs reference: max |diff| = {max(worst.values()):.2e} over "
          f"{len(worst)} controller/stance pairs (tolerance {AGREEMENT_TOL:g})")  # fmt: skip
    if bad:
        status = 1
        for k, v in sorted(bad.items()):
            print(f"  DISAGREE {k}: {v:.3e}", file=sys.stderr)
        print(f"FAIL: {len(bad)} controller/stance pairs differ by more than "
              f"{AGREEMENT_TOL:g}", file=sys.stderr)  # fmt: skip

    R_ref, q_0 = np.eye(3), Q_NOMINAL.copy()  # fixed per run, as in a simulated case
    results: dict[str, np.ndarray] = {}
    # Inputs are prepared before timing, so that a timed call is the tick alone.
    arrays = [(st.x_b, st.R_b, st.q_a, st.com_ref, st.swing_ref(STANCE)) for st in states]
    for controller in (*CONTROLLERS, "hqp"):
        tick = make_tick(controller, STANCE, gains=gains, R_ref=R_ref, q_0=q_0,
                         cob_offset=COB_OFFSET)  # fmt: skip
        packed = [pack(*a) for a in arrays]
        results[f"wbj {controller} (packed)"] = time_calls(tick.packed, packed, n_ticks, warmup)
        results[f"wbj {controller}"] = time_calls(
            lambda a, tick=tick: tick(*a), arrays, n_ticks, warmup
        )
        if controller == "hqp":  # no reference: checked against task-priority in the tests
            continue
        ref = _reference_call(controller, STANCE, gains)

        def ref_tick(st: State, ref=ref) -> object:
            return ref(st, R_ref, q_0)

        results[f"reference {controller}"] = time_calls(ref_tick, states, n_ticks, warmup)

    from wbj.peers.pink_peer import PinkPeer
    from wbj.peers.placo_peer import PlacoPeer

    for peer in (PinkPeer(), PlacoPeer()):
        results[f"{peer.name} step"] = time_peer(peer, states, n_peer, min(warmup, 50))

    print(f"{'tick / step':<28} {'n':>7} {'median µs':>11} {'p95 µs':>11}")
    for name, samples in results.items():
        print(_row(name, samples))

    robot_times = time_robot_ticks(BENCH_ROBOTS, n_ticks, warmup, n_states, args.seed)
    base = float(np.median(robot_times["littledog"]))
    parts = []
    for name, samples in robot_times.items():
        med = float(np.median(samples))
        parts.append(f"{name} {med:.2f} µs ({med / base:.2f}x)")
    print(f"hybrid tick per robot ({'-'.join(STANCE)}, packed, own code, {ROUNDS} interleaved "
          f"rounds, target <= {ROBOT_TICK_RATIO}x littledog): " + ", ".join(parts))  # fmt: skip

    from wbj.timing import measure_period

    n_periods = 50 if args.quick else 2000
    for controller in ("hybrid",) if args.quick else PERIOD_CONTROLLERS:
        timing = measure_period(controller, n_periods)
        print(f"control period ({controller}, case 3, {n_periods} periods): whole "
              f"{timing.period_us:.1f} µs median vs bare PyBullet step {timing.bare_step_us:.1f} "
              f"µs ({timing.ratio:.2f}x)")  # fmt: skip
    _print_robot_periods(n_periods, args.quick)

    tick_us = float(np.median(results["wbj hybrid (packed)"]))
    baseline_us = float(np.median(results["reference hybrid"]))
    placo_us = float(np.median(results["PlaCo step"]))
    speedup = baseline_us / tick_us
    print(f"tick_us={tick_us:.2f} baseline_us={baseline_us:.2f} speedup={speedup:.1f} "
          f"placo_us={placo_us:.2f}")  # fmt: skip
    return status


def _print_robot_periods(n_periods: int, quick: bool) -> None:
    """The hybrid's whole control period against the engine's bare step, per robot and engine
    (:func:`wbj.timing.period_rows`; issue 28 asks for at most :data:`wbj.timing.PERIOD_RATIO`
    times the bare step); ``quick``: solo12 on PyBullet only."""
    from wbj.timing import ENGINES, PERIOD_RATIO, period_rows

    robots, engines = (("solo12",), ("pybullet",)) if quick else (BENCH_ROBOTS, ENGINES)
    for r in period_rows(robots, engines, "hybrid", n_periods, rounds=1 if quick else 10):
        if r["compiled"]:  # wbj.compiled_loop: the parts are not timed apart
            parts = (f"the compiled loop; from Python: tick {r['tick_us']:.1f}, World.step "
                     f"{r['world_step_us']:.1f} µs")  # fmt: skip
        else:
            parts = (f"state {r['state_us']:.1f}, tick {r['tick_us']:.1f}, drive's Python "
                     f"{r['command_us']:.1f}, World.step {r['world_step_us']:.1f}, log and "
                     f"fall test {r['log_us']:.1f} µs")  # fmt: skip
        print(f"control period per robot (hybrid, case 3, {r['robot']}, {r['engine']}): whole "
              f"{r['period_us']:.1f} µs vs bare step {r['bare_step_us']:.1f} µs "
              f"({r['ratio']:.2f}x, target <= {PERIOD_RATIO:g}x; the engine's calls from "
              f"Python alone {r['bare_period_us']:.1f} µs): {parts}")  # fmt: skip


if __name__ == "__main__":
    raise SystemExit(main())
