"""Global sensitivity of every measure and every claim: Morris elementary effects (SALib).

The study's robots are a Morris design (:mod:`~.design`), so each trajectory of ``d + 1`` robots
changes one coordinate at a time; SALib's ``morris.analyze`` gives per coordinate ``mu_star``
(the mean absolute elementary effect: the change of the measure per full range of the
coordinate), its bootstrap confidence and ``sigma`` (interactions, non-linearity). Only
trajectories whose every robot has a finite value of the measure enter (a failed run drops its
trajectory for the measures it feeds).

Measures (:func:`robot_measures`, one value per robot): per case ``n`` and controller ``k``,
``log10_rms:c{n}:{k}`` (RMS before any fall), ``fell:c{n}:{k}`` (0/1), ``log10_slip:c{n}:{k}``,
``rotation:c{n}:{k}`` [rad], ``zmp_com_mm:c{n}:{k}``; per case the ratios
``log10_ratio:c{n}:hybrid/partial-ik`` and ``log10_ratio:c{n}:centering/hybrid``; per claim
``holds:{claim_id}`` (1 where the claim is reproduced on the robot, else 0).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from wbj.cases import PAPER_CONTROLLERS
from wbj.experiments.claim_map.claims import HOLDS
from wbj.experiments.claim_map.space import PARAMETER_NAMES

__all__ = ["deciding", "morris_table", "robot_measures"]

_FLOOR = 1e-6  # [m] RMS and slip below a micrometre are read as a micrometre (log of zero)


def robot_measures(frame: pd.DataFrame, verdicts: pd.DataFrame) -> pd.DataFrame:
    """One row per robot (index ``robot``), one column per measure (see the module docstring)."""
    ok = frame[frame["error"].isna()] if "error" in frame else frame
    out: dict[str, pd.Series] = {}
    for (case, k), rows in ok.groupby(["case", "controller"]):
        n = str(case).removeprefix("case")
        r = rows.set_index("robot")
        out[f"log10_rms:c{n}:{k}"] = np.log10(r["rms_m"].clip(lower=_FLOOR))
        out[f"fell:c{n}:{k}"] = r["fell"].astype(float)
        out[f"log10_slip:c{n}:{k}"] = np.log10(r["max_stance_slip_m"].clip(lower=_FLOOR))
        out[f"rotation:c{n}:{k}"] = r["body_rotation_rms_rad"]
        out[f"zmp_com_mm:c{n}:{k}"] = 1000.0 * r["max_zmp_com_distance_m"]
    table = pd.DataFrame(out)
    p, c, h = PAPER_CONTROLLERS
    for n in sorted({str(x).removeprefix("case") for x in ok["case"]}):
        if {f"log10_rms:c{n}:{k}" for k in PAPER_CONTROLLERS} <= set(table):
            table[f"log10_ratio:c{n}:{h}/{p}"] = table[f"log10_rms:c{n}:{h}"] - table[
                f"log10_rms:c{n}:{p}"]  # fmt: skip
            table[f"log10_ratio:c{n}:{c}/{h}"] = table[f"log10_rms:c{n}:{c}"] - table[
                f"log10_rms:c{n}:{h}"]  # fmt: skip
    for claim_id in verdicts.columns:
        v = verdicts[claim_id]
        table[f"holds:{claim_id}"] = np.where(v.isna(), np.nan, (v == HOLDS).astype(float))
    return table.sort_index()


def morris_table(units: pd.DataFrame, trajectories: pd.Series, measures: pd.DataFrame,
                 levels: int, seed: int = 0) -> pd.DataFrame:  # fmt: skip
    """Morris indices of every measure: rows ``measure, parameter, mu_star, mu_star_conf, sigma,
    n_trajectories``. ``units``: each robot's unit coordinates (columns :data:`PARAMETER_NAMES`),
    ``trajectories``: each robot's trajectory, both indexed by robot like ``measures``."""
    from SALib.analyze import morris

    d = len(PARAMETER_NAMES)
    problem = {"num_vars": d, "names": list(PARAMETER_NAMES), "bounds": [[0.0, 1.0]] * d}
    rows = []
    groups = {t: idx for t, idx in units.groupby(trajectories).groups.items()}
    for measure in measures.columns:
        y = measures[measure]
        keep = [t for t, idx in groups.items()
                if len(idx) == d + 1 and y.reindex(idx).notna().all()]  # fmt: skip
        if len(keep) < 2:
            continue
        index = [i for t in sorted(keep) for i in sorted(groups[t])]
        x = units.loc[index, list(PARAMETER_NAMES)].to_numpy(float)
        values = y.loc[index].to_numpy(float)
        if np.ptp(values) == 0.0:  # the same on every robot: no effect of anything
            res = {"mu_star": np.zeros(d), "mu_star_conf": np.zeros(d), "sigma": np.zeros(d)}
        else:
            res = morris.analyze(problem, x, values, num_levels=levels, num_resamples=200,
                                 seed=seed, print_to_console=False)  # fmt: skip
        for j, name in enumerate(PARAMETER_NAMES):
            rows.append({"measure": measure, "parameter": name,
                         **{key: float(np.ma.filled(np.ma.asarray(res[key], float), np.nan)[j])
                            for key in ("mu_star", "mu_star_conf", "sigma")},
                         "n_trajectories": len(keep)})  # fmt: skip
    return pd.DataFrame(rows)


def deciding(table: pd.DataFrame, measure: str, share: float = 0.5, most: int = 3,
             floor: float = 0.0) -> list[tuple[str, float]]:  # fmt: skip
    """The parameters that decide ``measure``: those whose ``mu_star`` is at least ``share`` of
    the largest and above ``floor`` (twice round-off's own ``mu_star``, where the replicas
    measure it: :func:`~.uncertainty.noise_floor`; at most ``most``, largest first), with their
    ``mu_star``; none if nothing moves it."""
    rows = table[table["measure"] == measure].sort_values("mu_star", ascending=False)
    if floor > 0.0:
        rows = rows[rows["mu_star"] > floor]
    if rows.empty or rows["mu_star"].iloc[0] <= 0.0:
        return []
    top = rows["mu_star"].iloc[0]
    picked = rows[rows["mu_star"] >= share * top].head(most)
    return [(r.parameter, float(r.mu_star)) for r in picked.itertuples()]


def conditional_holds(verdicts: pd.Series, units: Mapping[str, pd.Series] | pd.DataFrame,
                      parameter: str) -> tuple[float, float]:  # fmt: skip
    """The fraction of robots on which a claim holds in the lower and the upper half of
    ``parameter``'s range (unit coordinate < 0.5 and >= 0.5)."""
    v = verdicts.dropna()
    u = units[parameter].reindex(v.index)
    low, high = v[u < 0.5], v[u >= 0.5]
    frac = lambda s: float((s == HOLDS).mean()) if len(s) else float("nan")  # noqa: E731
    return frac(low), frac(high)
