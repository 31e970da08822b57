"""``python -m wbj walk``: one walk, or (``--batch``) the whole table ``results/walk.*``.

One walk prints a few lines and ends with exactly
``steps=<completed> distance_m=<forward COM distance> fell=<true|false> min_margin_m=<value>
speed_m_s=<value>`` (one line).

``--speed V`` [m/s] sets the gait for a forward speed V (:func:`wbj.locomotion.gait.gait_for_speed`:
stride 8 cm up to 2 cm/s, rising linearly to 10 cm at 4 cm/s; every duration of the default
gait scaled so that the walk's steps, as it runs them, cover their planned COM travel at V).
``--max-height H`` [m]: the rough terrain's block tops uniform in 0-H (default 2.5 cm).
``--terrain stairs``: two 4 cm stairs up, a landing, two down.

The batch (:mod:`wbj.experiments.walk_batch`) runs every controller with every option on flat
and seeded rough terrain and writes ``results/walk.csv``, ``results/walk.md`` and figure 9.
``--blocks`` (:mod:`wbj.experiments.walk_blocks`): the paper's partial IK and hybrid and
task-priority on taller blocks (``--max-height``, default 5 cm), ``--seeds`` terrains (default
20), ``results/walk_blocks.*``.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

__all__ = ["main"]

from wbj.experiments import REPO_ROOT
from wbj.experiments.walk_batch import FLAT_STEPS, ROUGH_SEEDS, ROUGH_STEPS
from wbj.sim.engines import ENGINES


# ---------------------------------------------------------------------------- command line
def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m wbj walk", description=__doc__.split("\n")[0])
    p.add_argument("--terrain", choices=("flat", "rough", "stairs"), default="flat")
    p.add_argument("--speed", type=float, default=None, help="[m/s] forward speed of the gait")
    p.add_argument(
        "--max-height", type=float, default=None, help="[m] rough: highest block top (0.025)"
    )
    p.add_argument("--seed", type=int, default=0, help="rough-terrain seed")
    p.add_argument("--steps", type=int, default=FLAT_STEPS, help="crawl steps to walk")
    p.add_argument("--controller", default="hybrid")
    p.add_argument("--engine", choices=ENGINES, default=ENGINES[0], help="the physics engine")
    p.add_argument("--option", choices=("plain", "feedforward", "potential"), default="plain")
    p.add_argument("--out", default=str(REPO_ROOT), help="writes OUT/results/ and OUT/figures/")
    p.add_argument("--gif", action="store_true", help="also write an animated GIF of the walk")
    p.add_argument("--html", default=None, metavar="PATH", help="also write a 3D replay (HTML)")
    p.add_argument("--fps", type=float, default=30.0, help="--html: frames per second")
    p.add_argument("--batch", action="store_true", help="run the whole table (results/walk.*)")
    p.add_argument("--seeds", type=int, default=ROUGH_SEEDS, help="batch: rough seeds")
    p.add_argument("--rough-steps", type=int, default=ROUGH_STEPS, help="batch: steps per walk")
    p.add_argument("--workers", type=int, default=None, help="batch: processes (default: cores)")
    p.add_argument("--scheduler", default=None, help="batch: a Dask scheduler ADDRESS")
    p.add_argument("--store", default=None, help="batch: keep the walks in DIR, resume")
    p.add_argument("--no-figure", action="store_true", help="batch: skip figure 9")
    p.add_argument(
        "--speed-study",
        action="store_true",
        help="success against speed, every controller (results/walk_speed.*, fig. 12)",
    )
    p.add_argument(
        "--blocks",
        action="store_true",
        help="success on taller blocks over many seeds (results/walk_blocks.*)",
    )
    p.add_argument("--quick", action="store_true", help="speed study, blocks: the short test mode")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``python -m wbj walk``; returns the exit status."""
    args = _parser().parse_args(argv)
    out = Path(args.out)
    if args.speed_study:
        from wbj.experiments.walk_speed import main as speed_main

        store = Path(args.store) if args.store else None
        return speed_main(out, args.quick, args.workers, store, not args.no_figure, args.scheduler)
    if args.blocks:  # --seeds and --rough-steps: the batch's defaults (20 seeds, 12 steps)
        from wbj.experiments.walk_blocks import MAX_HEIGHT
        from wbj.experiments.walk_blocks import main as blocks_main

        store = Path(args.store) if args.store else None
        height = MAX_HEIGHT if args.max_height is None else args.max_height
        return blocks_main(out, args.quick, args.workers, store, args.scheduler, args.seeds,
                           args.rough_steps, height, args.speed)  # fmt: skip
    if args.batch:
        from wbj.experiments.walk_batch import batch_specs, run_batch, write_tables

        specs = batch_specs(args.seeds, args.rough_steps)
        workers = max(1, min(args.workers or os.cpu_count() or 1, len(specs)))
        rows, wall = run_batch(specs, workers, scheduler=args.scheduler, store=args.store)
        write_tables(rows, out / "results", wall, workers)
        print(f"wrote {out / 'results' / 'walk.csv'} and walk.md ({len(rows)} walks, {wall:.0f} s)")
        if not args.no_figure:
            from wbj.figures.walk import walk_figure

            paths = walk_figure(out / "figures" / "fig9_walk")
            print("wrote " + ", ".join(str(p) for p in paths))
        ok = sum(r.success for r in rows)
        print(f"walks={len(rows)} success={ok} wall_s={wall:.0f}")
        return 0
    from wbj.locomotion.walk import walk

    recorder = None
    if args.gif and args.engine != "pybullet":
        print("python -m wbj walk: --gif renders PyBullet worlds only", file=sys.stderr)
        return 2
    if args.html is not None:
        from wbj.replay.html import check_target

        try:
            check_target(args.html)  # before the walk, not after it
        except ValueError as exc:
            print(f"python -m wbj walk: {exc}", file=sys.stderr)
            return 2
    if args.gif:
        from wbj.figures.gif import WalkGifRecorder

        recorder = WalkGifRecorder()
    try:
        result = walk(
            args.terrain, args.seed, args.steps, args.controller, args.option,
            on_sample=recorder, speed=args.speed, max_height=args.max_height, engine=args.engine,
        )  # fmt: skip
    except ValueError as exc:
        print(f"python -m wbj walk: {exc}", file=sys.stderr)
        return 2  # fmt: skip
    m = result.measures
    print(f"walk: {args.terrain} terrain (seed {args.seed}), {args.controller}, {args.option}, "
          f"{args.engine}")  # fmt: skip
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
        name = f"walk_{args.terrain}_{args.controller}_{args.option}_seed{args.seed}.gif"
        path = recorder.write(out / "figures" / name, result)
        print(f"wrote {path}")
    if args.html is not None:
        from wbj.replay import walk_to_html

        print(f"wrote {walk_to_html(result, args.html, args.fps, engine=args.engine)}")
    print(result.last_line())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
