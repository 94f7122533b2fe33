"""Copy V_I datasets with hidden-information node features appended, for the GNN check.

    python experiments/voi_bound/augment.py OUT [--features end regret]

Reads data/parallel/voi (trial seeds 0:300) and data/parallel/voi_more (300:420) and writes
``OUT/graphs/seed_*.pt`` with each node's ``x`` extended by, per name in ``--features``:
``end``: +1 near the map room's end of its hallway, -1 near the other end, 0 elsewhere
(``hallway_end`` on the node's position); ``end_abs``: its absolute value, 1 near either end (a
layout fact, symmetric, so not hidden); ``regret``: the datagen trial's cost over its
shortest path, in 10 m, the same on every node of a map. ``end`` and ``regret`` are hidden:
the check is whether the shipped network reaches the V_I goal when given them.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch
from features import hallway_end, policy_regret_m

from lsp_aig_mj.config import load_scenario
from lsp_aig_mj.learning.dataset import load_samples, write_seed
from lsp_aig_mj.learning.node_features import GOAL_OFFSET_SCALE_M
from lsp_aig_mj.worlds import generate

SOURCES = (("data/parallel/voi", range(0, 300)), ("data/parallel/voi_more", range(300, 420)))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    names = ("end", "end_abs", "regret")
    ap.add_argument("--features", nargs="+", choices=names, default=["end", "regret"])
    a = ap.parse_args()
    scenario = load_scenario("scenarios/parallel.yaml")
    for folder, seeds in SOURCES:
        by_seed: dict[int, list[dict]] = {}
        for s, g in load_samples(Path(folder), set(seeds)):
            by_seed.setdefault(s, []).append(g)
        for s, graphs in sorted(by_seed.items()):
            world = generate(scenario.environment.name, s, **scenario.environment.params)
            regret = policy_regret_m(s) / GOAL_OFFSET_SCALE_M
            out = []
            for g in graphs:
                x = g["x"].numpy()
                cols = []
                xy = x[:, 7:9] * GOAL_OFFSET_SCALE_M + np.asarray(world.goal_xy_m)
                end = hallway_end(world, xy).astype(np.float32)
                end[-1] = 0.0  # the goal node
                if "end" in a.features:
                    cols.append(end)
                if "end_abs" in a.features:
                    cols.append(np.abs(end))
                if "regret" in a.features:
                    cols.append(np.full(len(x), regret, np.float32))
                extra = torch.from_numpy(np.column_stack(cols))
                out.append({**g, "x": torch.cat([g["x"], extra], dim=1)})
            write_seed(Path(a.out), s, out)


if __name__ == "__main__":
    main()
