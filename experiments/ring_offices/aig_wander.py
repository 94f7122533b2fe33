"""Why LSP-AIG takes the wrong half of the Ring-Office after reading the cue.

``python experiments/ring_offices/aig_wander.py SEED [SEED ...] [--until S] [--keep-frontiers]``

Runs LSP-AIG on ``scenarios/ring.yaml`` for ``--until`` seconds (physics, logging off;
the cost of whole trials is in the eval's ``results.csv``) and, at every replan, a
shadow LSP-GNN (the same LSP network, no V_I) on the same partial map. Prints, for each
change of choice, where the robot is, the half (``l``/``r`` of
the start) each planner's chosen subgoal lies in, and the five best frontiers of LSP-AIG's
search by Q: half, P_S, R_E, V_I, Q. A frontier the stuck supervisor set aside after a
recovery is missing from LSP-AIG's list but not from the shadow's; ``--keep-frontiers``
ignores the supervisor's set-aside (the recovery manoeuvre still runs), one cause at a time.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np

from lsp_aig_mj.config import load_scenario
from lsp_aig_mj.planners import planner_class
from lsp_aig_mj.trial import TrialSpec, run_trial
from lsp_aig_mj.trial.observers import TrialObserver
from lsp_aig_mj.worlds import generate

SCENARIO = Path(__file__).resolve().parents[2] / "scenarios" / "ring.yaml"


class ShadowGnn(TrialObserver):
    """Records each replan of the trial's planner beside a shadow LSP-GNN's choice."""

    def __init__(self, gnn, until_s: float):
        self.gnn = gnn
        self.until_s = until_s
        self.rows: list[dict] = []

    def on_plan(self, state, time_s, pose, plan, replan_ms) -> None:
        if 0 < self.until_s < time_s:
            state.stop.set()  # the trial ends as interrupted at its next tick
            return
        shadow = self.gnn.plan(state.partial_map, np.array([pose.x_m, pose.y_m]),
                               state.goal_xy_m)
        where = {f.id: f.subgoal_xy_m for f in plan.frontiers}
        where_shadow = {f.id: f.subgoal_xy_m for f in shadow.frontiers}
        self.rows.append({
            "t": time_s, "xy": (pose.x_m, pose.y_m),
            "aig": where.get(plan.chosen_frontier_id),
            "gnn": where_shadow.get(shadow.chosen_frontier_id),
            "values": [(where[k], v) for k, v in plan.frontier_values.items() if k in where],
        })


def report(seed: int, until_s: float, keep_frontiers: bool) -> None:
    sc = load_scenario(SCENARIO, ["logging.enabled=false"])
    world = generate("ring", seed)
    planner = planner_class("lsp_aig").from_scenario(sc, world)
    if keep_frontiers:
        planner.set_aside = lambda frontier_ids: None
    gnn = planner_class("lsp_gnn").from_scenario(sc, world)
    gnn.reset()
    shadow = ShadowGnn(gnn, until_s)
    with tempfile.TemporaryDirectory() as tmp:
        summary = run_trial(TrialSpec(sc, "lsp_aig", seed, Path(tmp)), planner=planner,
                            observers=[shadow])
    start_x = world.start_xy_m[0]
    half = lambda xy: "-" if xy is None else ("l" if xy[0] < start_x else "r")  # noqa: E731
    print(f"seed {seed}: cue seen at {summary['cue_seen_s']} s; {summary['termination']} at "
          f"{summary['sim_time_s']:.0f} s, {summary['cost_m']:.1f} m, {summary['recoveries']} "
          f"recoveries, {summary['dead_ends_entered']} dead ends")
    last = None
    for row in shadow.rows:
        key = (None if row["aig"] is None else tuple(row["aig"]), half(row["gnn"]))
        if key == last:
            continue
        last = key
        best = sorted(row["values"], key=lambda kv: kv[1].get("Q", np.inf))[:5]
        cols = " | ".join(f"{half(xy)} P_S {v['P_S']:.2f} R_E {v['R_E']:.0f} "
                          f"V_I {v.get('V_I', 0):.0f} Q {v.get('Q', np.nan):.0f}" for xy, v in best)
        print(f"t={row['t']:6.1f} s at ({row['xy'][0]:.1f}, {row['xy'][1]:.1f}) "
              f"LSP-AIG -> {half(row['aig'])}, LSP-GNN -> {half(row['gnn'])} :: {cols}")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("seeds", type=int, nargs="+")
    p.add_argument("--until", type=float, default=60.0,
                   help="seconds of the trial to run and print (0: the whole trial)")
    p.add_argument("--keep-frontiers", action="store_true",
                   help="ignore the stuck supervisor's set-aside")
    args = p.parse_args()
    for seed in args.seeds:
        report(seed, args.until, args.keep_frontiers)


if __name__ == "__main__":
    main()
