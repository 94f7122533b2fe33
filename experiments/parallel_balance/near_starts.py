"""What does the V_I network give the map room's end when the start is near it?

``python experiments/parallel_balance/near_starts.py DATA A:B [--max-dist-m 15]``

For each map of seeds ``A:B`` of ``scenarios/parallel.yaml`` that starts in the top
hallway within ``--max-dist-m`` of the map room's end (column distance from the start
to the hallway's end), on the first labelled graph of its trial in the V_I datagen
folder ``DATA``: whether a blue cell is in view, and over the non-goal frontiers
inside the map room or within 10 m of its end of the top hallway (``hallway_end``)
the largest V_I prediction of
``models/parallel/voi.pt`` and the largest label; and the base policy's whole-trial
excess, its trial's cost over the shortest path (``DATA/trials/seed_N/summary.json``),
what knowing the map from the start could have saved it. README.md beside this file
has the measured answer.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "voi_hallway_ends"))
from voi_labels import hallway_end  # noqa: E402

from lsp_aig_mj.config import load_scenario  # noqa: E402
from lsp_aig_mj.grid import BLUE, RESOLUTION_M  # noqa: E402
from lsp_aig_mj.learning.graph import GOAL_OFFSET_SCALE_M, NUM_NODE_FEATURES  # noqa: E402
from lsp_aig_mj.worlds import generate  # noqa: E402
from lsp_aig_mj.worlds.parallel import HALLWAY_COLS, hallway_index  # noqa: E402


def near_starts(data: str, seeds: range, max_dist_m: float) -> list[tuple]:
    """(seed, start distance m, blue in view, largest prediction, largest label, frontiers,
    the trial's cost over its shortest path in m)."""
    import torch

    from lsp_aig_mj.learning.dataset import load_samples
    from lsp_aig_mj.learning.models import load_model

    torch.set_num_threads(1)
    scenario = load_scenario("scenarios/parallel.yaml")
    model, _ = load_model(scenario.planner.models["voi"], kind="voi")
    worlds = {}
    for seed in seeds:
        w = generate("parallel", seed, **scenario.environment.params)
        if hallway_index(w, w.start_rc[0]) != len(w.info["hallway_rows"]) - 1:
            continue
        col = w.start_rc[1]
        end_col = HALLWAY_COLS[0] if w.info["map_room_end"] == "left" else HALLWAY_COLS[1] - 1
        dist_m = abs(col - end_col) * RESOLUTION_M
        if dist_m < max_dist_m:
            worlds[seed] = (w, dist_m)
    rows, seen = [], set()
    for seed, s in load_samples(data, set(worlds)):
        if seed in seen:  # the first labelled graph of each trial only
            continue
        seen.add(seed)
        world, dist_m = worlds[seed]
        x = s["x"].numpy()
        keep = (s["subgoal_mask"] & (s["ps"] < 0.5)).numpy()
        with torch.inference_mode():
            pred = model(s["x"], s["edge_index"], s["edge_attr"])[:, 0].numpy()[keep]
        offset_m = x[keep, NUM_NODE_FEATURES : NUM_NODE_FEATURES + 2] * GOAL_OFFSET_SCALE_M
        at_end = hallway_end(world, offset_m + np.asarray(world.goal_xy_m)) == 1
        label = s["vi"].numpy()[keep]
        trial = json.loads(
            (Path(data) / "trials" / f"seed_{seed:06d}" / "summary.json").read_text()
        )
        rows.append((seed, dist_m, bool((x[:, BLUE] > 0.5).any()),
                     float(pred[at_end].max()) if at_end.any() else None,
                     float(label[at_end].max()) if at_end.any() else None,
                     int(at_end.sum()), trial["cost_m"] - trial["shortest_path_m"]))
    return sorted(rows, key=lambda r: r[1])


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("data")
    p.add_argument("seeds", help="A:B")
    p.add_argument("--max-dist-m", type=float, default=15.0)
    args = p.parse_args()
    a, b = (int(v) for v in args.seeds.split(":"))
    print(
        "| seed | start to the map room's end | blue in view | V_I predicted | V_I label "
        "| frontiers | base trial's cost over the shortest path |"
    )
    print("| ---: | ---: | --- | ---: | ---: | ---: | ---: |")
    rows = near_starts(args.data, range(a, b), args.max_dist_m)
    for seed, dist_m, blue, pred, label, n, excess_m in rows:
        fmt = lambda v: "-" if v is None else f"{v:.1f}"  # noqa: E731
        print(
            f"| {seed} | {dist_m:.1f} m | {blue} | {fmt(pred)} | {fmt(label)} | {n} "
            f"| {excess_m:.1f} |"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
