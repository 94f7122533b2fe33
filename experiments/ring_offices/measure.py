"""Ring-Office design figures from an eval folder: path length, Naive / known cost, and
the dead-end rooms Naive walks into.

``python experiments/ring_offices/measure.py EVAL_OUT [--json]``

``EVAL_OUT`` is the ``--out`` folder of ``python -m lsp_aig_mj.eval
scenarios/ring.yaml --planners known,naive ...`` run with logging
on: the first branch is read from each trial's ``run.mcap`` trajectory, the rooms entered
from its ``summary.json`` (the package's ``dead_ends_entered``). See README.md beside
this file for the question, the commands and the measured answers.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from lsp_aig_mj.logging.reader import read_run
from lsp_aig_mj.worlds import World, generate

BRANCH_M = 8.0
"""The branch a trial takes first: the side of the start it first gets this far along x."""


@dataclass
class TrialFigures:
    planner: str
    seed: int
    success: bool
    cost_m: float
    shortest_path_m: float
    dead_ends_entered: int | None
    first_branch_is_goal_side: bool | None
    rtf: float
    replan_ms_p50: float


def first_branch_is_goal_side(world: World, trajectory_xy_m: np.ndarray) -> bool | None:
    """Whether the first branch the robot takes (left or right of the start) is the goal's."""
    dx = trajectory_xy_m[:, 0] - world.start_xy_m[0] if len(trajectory_xy_m) else np.zeros(0)
    far = np.flatnonzero(np.abs(dx) > BRANCH_M)
    if len(far) == 0:
        return None
    return ("right" if dx[far[0]] > 0 else "left") == world.info["goal_side"]


def trial_figures(trial_dir: Path, worlds: dict[int, World]) -> TrialFigures:
    s = json.loads((trial_dir / "summary.json").read_text())
    seed = int(s["seed"])
    if seed not in worlds:
        worlds[seed] = generate("ring", seed)
    branch = None
    mcap = trial_dir / "run.mcap"
    if mcap.exists():
        branch = first_branch_is_goal_side(worlds[seed], read_run(mcap).trajectory_xy_m)
    return TrialFigures(
        s["planner"],
        seed,
        bool(s["success"]),
        float(s["cost_m"]),
        float(s["shortest_path_m"]),
        s["dead_ends_entered"],
        branch,
        float(s["rtf"]),
        float(s["replan_ms_p50"]),
    )


def summarise(trials: list[TrialFigures]) -> dict:
    """Per-planner means, and Naive's cost over known's on the same seeds."""
    out: dict = {}
    for planner in sorted({t.planner for t in trials}):
        ts = [t for t in trials if t.planner == planner]
        entered = [t.dead_ends_entered for t in ts if t.dead_ends_entered is not None]
        out[planner] = {
            "trials": len(ts),
            "success": sum(t.success for t in ts),
            "cost_m": round(float(np.mean([t.cost_m for t in ts])), 1),
            "dead_ends_entered": round(float(np.mean(entered)), 2) if entered else None,
            "rtf_median": round(float(np.median([t.rtf for t in ts])), 1),
            "replan_ms_p50_median": round(float(np.median([t.replan_ms_p50 for t in ts])), 1),
        }
    by = {(t.planner, t.seed): t for t in trials}
    seeds = sorted({t.seed for t in trials})
    paths = {t.seed: t.shortest_path_m for t in trials}
    out["shortest_path_m"] = round(float(np.mean(list(paths.values()))), 1)
    pairs = [
        (by["naive", s].cost_m, by["known", s].cost_m)
        for s in seeds
        if ("naive", s) in by and ("known", s) in by
    ]
    if pairs:
        naive, known = np.array(pairs).T
        out["naive_over_known"] = round(float(naive.mean() / known.mean()), 2)
    out.update(_by_first_branch([t for t in trials if t.planner == "naive"], by))
    return out


def _by_first_branch(naive: list[TrialFigures], by: dict) -> dict:
    """Naive's figures split by whether it took the goal's branch first, and the ratio
    and rooms with the two halves weighted 50/50 (the goal side is 50/50 over maps, so
    this is what a large seed set gives; a small one may hold more of one kind)."""
    out: dict = {}
    halves = {True: "goal_branch_first", False: "wrong_branch_first"}
    means = {}
    for right, name in halves.items():
        ts = [t for t in naive if t.first_branch_is_goal_side is right]
        if not ts:
            continue
        known = [by["known", t.seed].cost_m for t in ts if ("known", t.seed) in by]
        means[right] = (
            np.mean([t.cost_m for t in ts]),
            np.mean(known) if known else np.nan,
            np.mean([t.dead_ends_entered or 0 for t in ts]),
        )
        out[name] = {
            "trials": len(ts),
            "naive_cost_m": round(float(means[right][0]), 1),
            "dead_ends_entered": round(float(means[right][2]), 2),
        }
    if len(means) == 2:
        naive_m, known_m, rooms = (np.mean([means[k][i] for k in means]) for i in range(3))
        out["balanced_naive_over_known"] = round(float(naive_m / known_m), 2)
        out["balanced_dead_ends_entered"] = round(float(rooms), 2)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("eval_out", type=Path)
    parser.add_argument("--json", action="store_true", help="also print the per-trial rows")
    args = parser.parse_args()
    worlds: dict[int, World] = {}
    trials = [
        trial_figures(d, worlds)
        for d in sorted((args.eval_out / "trials").iterdir())
        if (d / "summary.json").exists()
    ]
    if args.json:
        for t in trials:
            print(json.dumps(asdict(t)))
    print(json.dumps(summarise(trials)))


if __name__ == "__main__":
    main()
