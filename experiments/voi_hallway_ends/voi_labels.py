"""How do a V_I network's predictions compare with the labels they learn?

``python experiments/voi_hallway_ends/voi_labels.py --data DIR [--scenario S] [--model M]
[--seeds A:B] [--json]``

On labelled graphs of held-out maps (default: the model's validation maps, from its
card), over the frontiers V_I applies to (those that do not lead to the goal): RMSE
against predicting the mean, and a calibration table (the mean label of the frontiers
whose prediction falls in each bin). ``DIR`` is a V_I datagen folder.

In worlds with a map room at a hallway end (Parallel-Hallway, on goal-offset graphs,
which place each node), the frontiers that decide whether LSP-AIG goes for the map room
are compared on the first views of a trial (the first ``FIRST_VIEWS`` labelled graphs,
before the blue room is seen): those within ``END_RADIUS_M`` of the map room's end of
the top hallway and those as near the other end. Before the blue room is seen the two
ends look alike. See README.md beside this file for the measured answer.
"""

from __future__ import annotations

import json
import sys

import numpy as np

from lsp_aig_mj.cli import OneLineParser, bad_input, parse_seed_range
from lsp_aig_mj.config import ConfigError, Scenario, load_scenario
from lsp_aig_mj.grid import BLUE
from lsp_aig_mj.learning.graph import GOAL_OFFSET_SCALE_M, NUM_NODE_FEATURES, graph_params
from lsp_aig_mj.worlds import generate

FIRST_VIEWS = 3
END_RADIUS_M = 10.0
CALIBRATION_BINS_M = (-np.inf, 5.0, 20.0, 40.0, np.inf)


def frontier_rows(scenario: Scenario, model, card: dict, data_root: str, seeds: list[int]):
    """Per non-goal frontier of ``seeds``' graphs: prediction, label, whether the graph is
    one of the first views (blue unseen), and its hallway end (see :func:`hallway_end`);
    and the number of maps read."""
    import torch

    from lsp_aig_mj.learning.dataset import load_samples

    placed = graph_params(card.get("graph", {}))["goal_offset_features"]
    rows, views, world = [], {}, None
    for seed, s in load_samples(data_root, set(seeds)):
        view = views[seed] = views.get(seed, -1) + 1
        if view == 0 and placed:  # the world is only needed to place frontiers at a hallway end
            world = generate(scenario.environment.name, seed, **scenario.environment.params)
        keep = (s["subgoal_mask"] & (s["ps"] < 0.5)).numpy()
        if not keep.any():
            continue
        with torch.inference_mode():
            out = model(s["x"], s["edge_index"], s["edge_attr"])[:, 0].numpy()
        x = s["x"].numpy()
        first = view < FIRST_VIEWS and not (x[:, BLUE] > 0.5).any()
        end = np.zeros(int(keep.sum()), dtype=int)
        if placed and world.map_room is not None and "hallway_rows" in world.info:
            offset_m = x[keep, NUM_NODE_FEATURES : NUM_NODE_FEATURES + 2] * GOAL_OFFSET_SCALE_M
            end = hallway_end(world, offset_m + np.asarray(world.goal_xy_m))
        rows.append(np.column_stack([out[keep], s["vi"].numpy()[keep], np.full(len(end), first),
                                     end]))
    return rows, len(views)


def voi_figures(
    scenario: Scenario, model_path: str, data_root: str, seeds: list[int] | None = None
) -> dict:
    """The figures above for the V_I network ``model_path`` on ``data_root``'s graphs."""
    import torch

    from lsp_aig_mj.learning.models import load_model

    torch.set_num_threads(1)
    model, card = load_model(model_path, kind="voi")
    seeds = sorted(card["data"]["val_seeds"]) if seeds is None else seeds
    rows, maps = frontier_rows(scenario, model, card, data_root, seeds)
    if not rows:
        raise ValueError(f"{data_root}: no V_I-labelled graphs of seeds {seeds}")
    pred, label, first, end = np.concatenate(rows).T
    figures: dict = {"model": model_path, "data": data_root, "maps": maps,
                     "frontiers": len(pred)}
    figures["vi_rmse_m"] = round(float(np.sqrt(np.mean((pred - label) ** 2))), 2)
    figures["mean_baseline_rmse_m"] = round(float(label.std()), 2)
    for lo, hi in zip(CALIBRATION_BINS_M[:-1], CALIBRATION_BINS_M[1:], strict=True):
        k = (pred >= lo) & (pred < hi)
        name = f"pred_below_{hi:g}_m" if lo == -np.inf else f"pred_{lo:g}_{hi:g}_m"
        figures[name] = _means(k, pred, label)
    if (end != 0).any():
        for name, side in (("map_room_end", 1), ("other_end", -1)):
            figures[f"first_views_{name}"] = _means((first > 0) & (end == side), pred, label)
    return figures


def _means(k: np.ndarray, pred: np.ndarray, label: np.ndarray) -> dict:
    if not k.any():
        return {"n": 0}
    return {"n": int(k.sum()), "mean_pred_m": round(float(pred[k].mean()), 1),
            "mean_label_m": round(float(label[k].mean()), 1)}


def hallway_end(world, xy_m: np.ndarray) -> np.ndarray:
    """Per point: 1 near the map room's end of the top hallway (within ``END_RADIUS_M``
    along it, or inside the map room, which is wider than the hallway), -1 near the
    other end (the same for the end room there), 0 elsewhere."""
    res = world.resolution_m
    row0, row1 = world.info["hallway_rows"][-1]
    in_top = (xy_m[:, 1] >= (row0 - 2) * res) & (xy_m[:, 1] < (row1 + 2) * res)
    room = world.map_room
    map_x = room.centre_rc[1] * res
    other_x = world.size_m[0] - map_x  # the layout is symmetric about the middle column
    r, c = xy_m[:, 1] / res, xy_m[:, 0] / res
    rows_in = (r >= room.row0 - 0.5) & (r < room.row1 - 0.5)
    width = world.shape_cells[1]
    in_map_room = rows_in & (c >= room.col0 - 0.5) & (c < room.col1 - 0.5)
    in_other_room = rows_in & (c >= width - room.col1 - 0.5) & (c < width - room.col0 - 0.5)
    out = np.zeros(len(xy_m), dtype=int)
    out[(in_top & (np.abs(xy_m[:, 0] - map_x) < END_RADIUS_M)) | in_map_room] = 1
    out[(in_top & (np.abs(xy_m[:, 0] - other_x) < END_RADIUS_M)) | in_other_room] = -1
    return out


def main(argv: list[str] | None = None) -> int:
    p = OneLineParser(prog="experiments/voi_hallway_ends/voi_labels.py", description=__doc__)
    p.add_argument("--scenario", default="scenarios/parallel_blocked.yaml")
    p.add_argument("--model", default=None, help="V_I model (default: the scenario's)")
    p.add_argument("--data", required=True, help="a V_I datagen folder")
    p.add_argument("--seeds", default=None, help="A:B (default: the model's val maps)")
    p.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = p.parse_args(argv)
    try:
        scenario = load_scenario(args.scenario)
        seeds = list(parse_seed_range(args.seeds)) if args.seeds else None
        model = args.model or scenario.planner.models["voi"]
        figures = voi_figures(scenario, model, args.data, seeds)
    except KeyError:
        return bad_input(f"{args.scenario}: planner.models.voi: missing (or give --model)")
    except (ConfigError, OSError, ValueError) as err:
        return bad_input(err)
    if args.json:
        print(json.dumps(figures))
    else:
        for key, value in figures.items():
            print(f"{key:>28}: {value}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
