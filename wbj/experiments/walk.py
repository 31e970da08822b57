"""``python -m wbj walk``: one walk, or (``--batch``) the whole table ``results/walk.*``.

One walk prints a few lines and ends with exactly
``steps=<completed> distance_m=<forward COM distance> fell=<true|false> min_margin_m=<value>
speed_m_s=<value>`` (one line).

``--speed V`` [m/s] sets the gait for a forward speed V (:func:`wbj.locomotion.gait.gait_for_speed`:
stride 8 cm up to 2 cm/s, rising linearly to 10 cm at 4 cm/s; every duration of the default
gait scaled so that the walk's steps, as it runs them, cover their planned COM travel at V).
``--max-height H`` [m]: the rough terrain's block tops uniform in 0-H (default 2.5 cm).
``--terrain stairs``: two 4 cm stairs up, a landing, two down (another robot's scaled to its leg,
:mod:`wbj.locomotion.scale`, as its ``--speed``: the stride LittleDog walks at ``V / (l/t)``,
times ``l``).
``--html PATH`` (one walk): also a 3D replay of the walk (:func:`wbj.replay.walk_to_html`, at
``--fps``), its path checked writable before the walk.

The batch (:mod:`wbj.experiments.walk_batch`) runs every controller with every option on flat
and seeded rough terrain and writes ``results/walk.csv``, ``results/walk.md`` and figure 9.
``--robot NAME_OR_PATH`` (one walk, ``--batch``): another robot (a known name such as ``solo12``
or ``a1``, or a URDF path), every number of the crawl scaled to it (:mod:`wbj.locomotion.scale`);
its batch (:mod:`wbj.experiments.walk_robots`: option plain, 12 steps flat and over 20 rough
terrains per controller, on ``--engine``) writes ``results/robots/<name>/walk.*`` (MuJoCo's in
``results/robots/<name>/mujoco/``).
``--blocks`` (:mod:`wbj.experiments.walk_blocks`): the paper's partial IK and hybrid and
task-priority on taller blocks (``--max-height``, default 5 cm), ``--seeds`` terrains (default
20), ``results/walk_blocks.*``. ``--blocks`` and ``--speed-study`` are LittleDog's studies (their
tables and figures are its own): with ``--robot`` they are refused; a robot's blocks and speeds
are one walk each (``--terrain rough --max-height H``, ``--speed V``) or its ``--batch``.
"""

from __future__ import annotations

import argparse
import math
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

__all__ = ["DESCRIPTION", "add_arguments", "check", "main", "mode_of", "run"]

from wbj.cli.invoke import invoke
from wbj.cli.options import (
    Parser,
    UsageError,
    add_out,
    add_progress,
    add_workers,
    html_file,
    out_of,
    positive_int,
    progress_of,
)
from wbj.experiments.walk_batch import FLAT_STEPS, ROUGH_SEEDS, ROUGH_STEPS
from wbj.sim.engines import ENGINES

DESCRIPTION = (
    "One crawl on flat, rough or stair terrain (its last line: steps, distance, fell, margin, "
    "speed); or, with --batch, --blocks or --speed-study, one of the walk studies."
)

STUDIES = ("batch", "blocks", "speed_study")
"""The modes other than one walk, by their flag's dest."""

APPLIES: dict[str, tuple[str, ...]] = {
    "terrain": ("walk",), "seed": ("walk",), "steps": ("walk",), "controller": ("walk",),
    "engine": ("walk", "batch"), "robot": ("walk", "batch"), "option": ("walk",),
    "gif": ("walk",), "html": ("walk",), "fps": ("walk",),
    "speed": ("walk", "blocks"), "max_height": ("walk", "blocks"),
    "seeds": ("batch", "blocks"), "rough_steps": ("batch", "blocks"),
    "workers": STUDIES, "scheduler": STUDIES, "store": STUDIES,
    "no_figure": ("batch", "speed_study"), "quick": ("blocks", "speed_study"),
    "out": ("walk", *STUDIES),
}  # fmt: skip
"""The modes each flag applies to; given in another one, it is refused."""

_MODE_NAMES = {"walk": "one walk", "batch": "--batch", "blocks": "--blocks",
               "speed_study": "--speed-study"}  # fmt: skip


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number > 0, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a number > 0, got {text!r}")
    return value


def _height(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value >= 0.0):  # the terrain checks the robot's highest
        raise argparse.ArgumentTypeError(f"must be a height >= 0 m, got {text!r}")
    return value


# ---------------------------------------------------------------------------- command line
def add_arguments(p: argparse.ArgumentParser) -> None:
    """The options of ``wbj walk``. Each one's default is None (or False) so that :func:`check`
    can tell a given flag from an absent one."""
    one = p.add_argument_group("one walk")
    one.add_argument("--terrain", choices=("flat", "rough", "stairs"), default=None,
                     help="the ground (default: flat)")  # fmt: skip
    one.add_argument("--seed", type=int, default=None, metavar="N",
                     help="rough terrain only: the terrain's seed (default: 0)")  # fmt: skip
    one.add_argument("--steps", type=positive_int, default=None, metavar="K",
                     help=f"crawl steps to walk (default: {FLAT_STEPS})")  # fmt: skip
    one.add_argument("--controller", default=None, metavar="NAME",
                     help="the controller (default: hybrid)")  # fmt: skip
    one.add_argument("--option", choices=("plain", "feedforward", "potential"), default=None,
                     help="the walk option (default: plain)")  # fmt: skip
    one.add_argument("--engine", choices=ENGINES, default=None,
                     help=f"the physics engine (default: {ENGINES[0]}; --batch: with --robot "
                          "only)")  # fmt: skip
    one.add_argument("--robot", default=None, metavar="NAME_OR_PATH",
                     help="one walk and --batch: another robot, a known name (solo12, a1) or a "
                          "URDF path (default: LittleDog)")  # fmt: skip
    one.add_argument("--gif", action="store_true",
                     help="also write an animated GIF of the walk (OUT/figures/)")  # fmt: skip
    one.add_argument("--html", type=html_file, default=None, metavar="PATH",
                     help="also write a 3D replay of the walk to PATH (an HTML page; "
                          "'wbj view PATH' opens it)")  # fmt: skip
    one.add_argument("--fps", type=_positive_float, default=None, metavar="F",
                     help="--html: the replay's frames per second (default: 30)")  # fmt: skip
    both = p.add_argument_group("one walk and --blocks")
    both.add_argument("--speed", type=_positive_float, default=None, metavar="V",
                      help="forward speed of the gait, m/s (default: the gait's own)")  # fmt: skip
    both.add_argument("--max-height", type=_height, default=None, metavar="H",
                      help="rough terrain and --blocks: the highest block top, m (default: "
                           "0.025; --blocks: 0.05; --robot: 25 %% of its leg; at most two "
                           "blocks' side)")  # fmt: skip
    studies = p.add_argument_group("the walk studies")
    mode = studies.add_mutually_exclusive_group()
    mode.add_argument("--batch", action="store_true",
                      help="the whole walk table: results/walk.csv, walk.md, figure 9")  # fmt: skip
    mode.add_argument("--blocks", action="store_true",
                      help="success on taller blocks (results/walk_blocks.*)")  # fmt: skip
    mode.add_argument("--speed-study", action="store_true",
                      help="success against speed, every controller (results/walk_speed.*, "
                           "figure 12)")  # fmt: skip
    studies.add_argument("--seeds", type=positive_int, default=None, metavar="N",
                         help=f"--batch, --blocks: rough terrains (default: {ROUGH_SEEDS}; "
                              "--blocks: 20)")  # fmt: skip
    studies.add_argument("--rough-steps", type=positive_int, default=None, metavar="K",
                         help=f"--batch, --blocks: steps per rough walk (default: "
                              f"{ROUGH_STEPS})")  # fmt: skip
    studies.add_argument("--quick", action="store_true",
                         help="--blocks, --speed-study: the short test mode")  # fmt: skip
    studies.add_argument("--no-figure", action="store_true",
                         help="--batch, --speed-study: skip the figure")  # fmt: skip
    add_workers(studies, what="the studies: worker processes")
    studies.add_argument("--scheduler", default=None, metavar="ADDRESS",
                         help="the studies: an existing Dask scheduler")  # fmt: skip
    studies.add_argument("--store", default=None, metavar="DIR",
                         help="the studies: keep the walks in DIR and resume")  # fmt: skip
    add_out(p, "results/ and figures/ (one walk: only with --gif)")
    add_progress(p)


def mode_of(args: argparse.Namespace) -> str:
    """``"walk"``, ``"batch"``, ``"blocks"`` or ``"speed_study"``."""
    return next((m for m in STUDIES if getattr(args, m)), "walk")


def _flag(dest: str) -> str:
    return "--" + dest.replace("_", "-")


def check(args: argparse.Namespace) -> None:
    """:class:`UsageError` for a flag that does not apply to the chosen mode or terrain."""
    mode = mode_of(args)
    if args.robot is not None and mode in ("blocks", "speed_study"):
        raise UsageError(f"--robot does not apply to {_MODE_NAMES[mode]} (LittleDog's study; "
                         "a robot walks one walk, with --terrain, --max-height or --speed, or "
                         "its --batch)")  # fmt: skip
    for dest, modes in APPLIES.items():
        if getattr(args, dest) not in (None, False) and mode not in modes:
            where = " or ".join(_MODE_NAMES[m] for m in modes)
            raise UsageError(f"{_flag(dest)} does not apply to {_MODE_NAMES[mode]} "
                             f"(only to {where})")  # fmt: skip
    if mode == "batch" and args.engine is not None and args.robot is None:
        raise UsageError("--engine applies to --batch only with --robot (LittleDog's table is "
                         "PyBullet's)")  # fmt: skip
    if args.robot is not None:
        from wbj.robots import resolve

        try:
            resolve(args.robot)
        except ValueError as exc:
            raise UsageError(f"--robot: {exc}") from None
    if mode != "walk":
        return
    terrain = args.terrain or "flat"
    for dest in ("seed", "max_height"):
        if getattr(args, dest) is not None and terrain != "rough":
            raise UsageError(f"{_flag(dest)} applies to --terrain rough only, not {terrain}")
    if args.out is not None and not args.gif:
        raise UsageError("--out applies to one walk only with --gif (one walk writes nothing "
                         "else)")  # fmt: skip
    if args.fps is not None and args.html is None:
        raise UsageError("--fps applies to one walk only with --html")
    if args.gif and (args.engine or ENGINES[0]) != "pybullet":
        raise UsageError("--gif renders PyBullet worlds only (--engine pybullet)")
    if args.controller is not None:
        from wbj.controllers.tick import controller_name

        try:
            controller_name(args.controller)
        except ValueError as exc:
            raise UsageError(f"--controller: {exc}") from None


def _speed_checked(speed: float | None, robot: str | None = None) -> None:
    """:class:`UsageError` unless the gait of ``robot`` (``None``: LittleDog) has a stride for
    ``speed`` (a robot's stride table scaled, :attr:`wbj.locomotion.scale.CrawlScale.speeds`)."""
    if speed is None:
        return
    from wbj.locomotion.gait import stride_for_speed
    from wbj.locomotion.scale import crawl_scale
    from wbj.robots import resolve

    try:
        stride_for_speed(speed, crawl_scale(resolve(robot)).speeds)
    except ValueError as exc:
        raise UsageError(f"--speed: {exc}") from None


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``python -m wbj walk``; returns the exit status."""
    parser = Parser(prog="python -m wbj walk", description=DESCRIPTION)
    add_arguments(parser)
    return invoke(parser, run, argv)


def run(args: argparse.Namespace) -> int:
    """Run the mode ``args`` choose (checked first: :func:`check`)."""
    check(args)
    _speed_checked(args.speed, args.robot)
    out, progress = out_of(args), progress_of(args)
    if args.speed_study:
        from wbj.experiments.walk_speed import main as speed_main

        store = Path(args.store) if args.store else None
        return speed_main(out, args.quick, args.workers, store, not args.no_figure, args.scheduler,
                          progress=progress)  # fmt: skip
    if args.blocks:  # --seeds and --rough-steps: the blocks study's defaults (20 seeds, 12 steps)
        from wbj.experiments.walk_blocks import MAX_HEIGHT, SEEDS, STEPS
        from wbj.experiments.walk_blocks import main as blocks_main

        store = Path(args.store) if args.store else None
        height = MAX_HEIGHT if args.max_height is None else args.max_height
        return blocks_main(out, args.quick, args.workers, store, args.scheduler,
                           args.seeds or SEEDS, args.rough_steps or STEPS, height, args.speed,
                           progress=progress)  # fmt: skip
    if args.batch and args.robot is not None:
        return _robot_batch(args, out, progress)
    if args.batch:
        from wbj.experiments.walk_batch import batch_specs, run_batch, write_tables

        specs = batch_specs(args.seeds or ROUGH_SEEDS, args.rough_steps or ROUGH_STEPS)
        workers = max(1, min(args.workers or os.cpu_count() or 1, len(specs)))
        rows, wall = run_batch(specs, workers, progress, scheduler=args.scheduler, store=args.store)
        write_tables(rows, out / "results", wall, workers)
        print(f"wrote {out / 'results' / 'walk.csv'} and walk.md ({len(rows)} walks, {wall:.0f} s)")
        if not args.no_figure:
            from wbj.figures.walk import walk_figure

            paths = walk_figure(out / "figures" / "fig9_walk")
            print("wrote " + ", ".join(str(p) for p in paths))
        ok = sum(r.success for r in rows)
        print(f"walks={len(rows)} success={ok} wall_s={wall:.0f}")
        return 0
    return _one_walk(args, out, progress)


def _robot_batch(args: argparse.Namespace, out: Path, progress: bool) -> int:
    """``--batch --robot``: the robot's crawl table (:mod:`wbj.experiments.walk_robots`)."""
    from wbj.experiments import walk_robots as wr

    engine = args.engine or ENGINES[0]
    specs = wr.robot_specs(args.seeds or wr.ROUGH_SEEDS, args.rough_steps or wr.ROUGH_STEPS)
    workers = max(1, min(args.workers or os.cpu_count() or 1, len(specs)))
    frame, wall = wr.run_robot_walks(args.robot, specs, engine, workers, progress,
                                     scheduler=args.scheduler, store=args.store)  # fmt: skip
    folder = wr.robot_folder(out / "results", str(frame.robot.iloc[0]), engine)
    wr.write_robot_tables(frame, folder, wall, workers)
    print(f"wrote {folder / 'walk.csv'} and walk.md ({len(frame)} walks, {wall:.0f} s)")
    print(f"walks={len(frame)} success={int(frame.success.sum())} wall_s={wall:.0f}")
    return 0


def _one_walk(args: argparse.Namespace, out: Path, progress: bool) -> int:
    """One walk, its lines printed (the last one :meth:`WalkResult.last_line`)."""
    from wbj.cli.progress import WalkProgress
    from wbj.locomotion.walk import walk

    terrain, seed = args.terrain or "flat", args.seed or 0
    steps, controller = args.steps or FLAT_STEPS, args.controller or "hybrid"
    option, engine = args.option or "plain", args.engine or ENGINES[0]
    recorder = None
    if args.gif:
        from wbj.figures.gif import WalkGifRecorder

        recorder = WalkGifRecorder()
    bar = WalkProgress(steps, enabled=progress, then=recorder)
    try:
        with bar:
            result = walk(
                terrain, seed, steps, controller, option, on_sample=bar, speed=args.speed,
                max_height=args.max_height, engine=engine, robot=args.robot,
            )  # fmt: skip
    except ValueError as exc:  # a controller name walk() does not know, a bad speed
        raise UsageError(str(exc)) from None
    m = result.measures
    where = f"rough terrain (seed {seed})" if terrain == "rough" else f"{terrain} terrain"
    print(f"walk: {result.robot}, {where}, {controller}, {option}, {engine}")
    print(f"time_s={m.duration_s:.2f} speed_m_s={m.speed_m_s:.4f} "
          f"max_stance_slip_m={m.max_stance_slip_m:.4f}")  # fmt: skip
    landed = result.landed_loads()
    if len(landed):
        share = result.static_share_n
        print(f"load of the foot last down at each COM shift's start [N]: min {landed.min():.2f}"
              f" median {np.median(landed):.2f} (static share {share:.2f})")  # fmt: skip
    if result.cause:
        print(f"stopped: {result.cause}")
    if recorder is not None:
        name = f"walk_{terrain}_{controller}_{option}_seed{seed}.gif"
        path = recorder.write(out / "figures" / name, result)
        print(f"wrote {path}")
    if args.html is not None:
        from wbj.replay import walk_to_html

        fps = {} if args.fps is None else {"fps": args.fps}  # default: the replay's own (30)
        print(f"wrote {walk_to_html(result, args.html, engine=engine, **fps)}")
    print(result.last_line())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
