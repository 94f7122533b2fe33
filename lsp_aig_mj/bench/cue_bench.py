"""``bench cue``: does the base network read the colour cue once it has seen it?

For each evaluation map a kinematic trial drives the known-map planner first
to the cue, then on towards the goal; at the first replan after the cue was
observed where frontiers into both coloured branches exist, the LSP-GNN model
gives P_S for each. The same is done without the cue detour (control). A
network that reads the cue gives the goal-coloured branch the higher P_S
after the detour, and no preference in the control.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from lsp_aig_mj.config import Scenario
from lsp_aig_mj.grid import BLUE, RED, UNKNOWN


def _branch_probs(scenario: Scenario, gnn, seed: int, with_cue: bool, out: Path):
    from lsp_aig_mj.datagen import datagen_scenario
    from lsp_aig_mj.planning.mixed import MixedPlanner
    from lsp_aig_mj.trial import TrialSpec, run_trial
    from lsp_aig_mj.worlds import generate

    sc = datagen_scenario(scenario)
    world = generate(sc.environment.name, seed, **sc.environment.params)
    cue = world.cue_region.mask(world.shape_cells) & ~world.occupancy
    goal_class = world.info["goal_class"]
    other = BLUE if goal_class == RED else RED
    found: list[tuple[float, float]] = []

    def on_replan(_t, pmap, pose, plan, planner) -> None:
        if found or planner.detour_pending:
            return
        if with_cue and not (pmap.occupancy[cue] != UNKNOWN).any():
            return
        cls = {f.id: int(world.semantic[tuple(f.subgoal_rc)]) for f in plan.frontiers}
        if goal_class in cls.values() and other in cls.values():
            est = gnn.estimate(pmap, plan.frontiers, world.goal_xy_m, pose.xy)
            best = {c: max((est[i]["P_S"] for i, k in cls.items() if k == c and i in est),
                           default=np.nan) for c in (goal_class, other)}  # fmt: skip
            found.append((best[goal_class], best[other]))

    detour = world.cell_centre_xy(world.cue_region.centre_rc) if with_cue else None
    planner = MixedPlanner(world.occupancy, np.random.default_rng(seed), 0.0, detour,
                           inflation_m=sc.planning.inflation_m)  # fmt: skip
    planner.use_known = True
    run_trial(TrialSpec(sc, "datagen", seed, out, mode="kinematic", on_replan=on_replan,
                        planner_obj=planner))  # fmt: skip
    return found[0] if found else None


def bench_cue(scenario: Scenario, model_path: str, seeds: list[int]) -> dict:
    """P_S of the goal-coloured and the other branch, with and without the cue seen."""
    from lsp_aig_mj.planning.lsp_gnn import LspGnnPlanner

    gnn = LspGnnPlanner(model_path, inflation_m=scenario.planning.inflation_m)
    figures: dict = {"env": scenario.environment.name, "model": model_path, "seeds": seeds}
    with tempfile.TemporaryDirectory() as tmp:
        for with_cue in (True, False):
            pairs = []
            for seed in seeds:
                pair = _branch_probs(scenario, gnn, seed, with_cue, Path(tmp) / str(seed))
                if pair is not None:
                    pairs.append(pair)
            ps = np.array(pairs, dtype=float).reshape(-1, 2)
            key = "cue_seen" if with_cue else "no_cue"
            means = np.nanmean(ps, axis=0) if len(ps) else [np.nan, np.nan]
            figures[f"{key}_maps"] = len(ps)
            figures[f"{key}_ps_goal_branch"] = round(float(means[0]), 3)
            figures[f"{key}_ps_other_branch"] = round(float(means[1]), 3)
            figures[f"{key}_goal_branch_higher"] = int((ps[:, 0] > ps[:, 1]).sum())
    return figures
