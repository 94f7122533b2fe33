"""Per-frontier tabular features from the stored V_I graphs (no MuJoCo, no re-simulation).

Every labelled frontier (subgoal node with P_S label 0) of every stored graph becomes one row.
Groups (each a list of column names, so `bound.py` can ablate them):

* ``own``: the GNN's own node features (class one-hot, degree, goal offset dx, dy in 10 m).
* ``goal``: the frontier's goal-edge length (optimistic goal distance through it, m), its gap
  to the best frontier's, its rank among the graph's frontiers.
* ``graph``: graph size and colour counts (nodes, frontiers, red, blue, any blue), the known
  nodes' extent in goal-offset coordinates, the frontier's place inside that extent.
* ``time``: the graph's index in its trial (graphs are stored in trial order, every 5th replan).
* ``layout`` (read off the regenerated world, but symmetric, so a map reader could know it): the
  frontier lies in the map room's hallway; near either of its ends
  (``experiments/voi_hallway_ends/voi_labels.py``'s ``hallway_end``); a red node is seen at that
  hallway's *opposite* end (the cue: the generator makes one end room blue and the other red).
* ``oracle`` (hidden from the robot): which end, +1 the map room's, -1 the other.
* ``regret`` (hidden: the future): the base policy's whole-trial cost over the shortest path on
  this map (m), from the datagen trial's ``summary.json``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from lsp_aig_mj.learning.dataset import load_samples
from lsp_aig_mj.learning.node_features import GOAL_OFFSET_SCALE_M
from lsp_aig_mj.worlds import generate

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "voi_hallway_ends"))
from voi_labels import hallway_end  # noqa: E402

GROUPS = {
    "own": ["wall", "hallway", "red", "blue", "degree", "dx", "dy"],
    "goal": ["goal_edge_m", "gap_to_best_m", "rank"],
    "graph": ["n_nodes", "n_frontiers", "n_red", "n_blue", "any_blue", "min_dx", "max_dx",
              "min_dy", "max_dy", "from_min_dx", "to_max_dx", "graph_to_blue_m",
              "graph_to_red_m", "n_frontiers_within_10m"],
    "time": ["index"],
    "layout": ["in_map_hallway", "near_an_end", "opposite_end_red_seen"],
    "oracle": ["end_signed"],
    "regret": ["policy_regret_m"],
}
COLUMNS = [c for cols in GROUPS.values() for c in cols]
TRIAL_FOLDERS = ("data/parallel/voi", "data/parallel/voi_heldout", "data/parallel/voi_more")


def policy_regret_m(seed: int) -> float:
    """The datagen trial's cost minus the shortest path (m) for ``seed``."""
    for folder in TRIAL_FOLDERS:
        path = Path(folder) / "trials" / f"seed_{seed:06d}" / "summary.json"
        if path.exists():
            summary = json.loads(path.read_text())
            return float(summary["cost_m"] - summary["shortest_path_m"])
    raise FileNotFoundError(f"no datagen trial summary for seed {seed}")


def layout_columns(world, x: np.ndarray, fronts: np.ndarray) -> np.ndarray:
    """The ``layout`` and ``oracle`` columns of ``fronts`` (node indices into ``x``)."""
    xy = x[:, 7:9] * GOAL_OFFSET_SCALE_M + np.asarray(world.goal_xy_m)
    end = hallway_end(world, xy)
    row0, row1 = world.info["hallway_rows"][-1]
    res = world.resolution_m
    in_top = (xy[:, 1] >= (row0 - 2) * res) & (xy[:, 1] < (row1 + 2) * res)
    red = x[:, 2] > 0
    red_at = {side: bool((red & (end == side)).any()) for side in (1, -1)}
    opposite = np.array([red_at.get(-e, False) if e else False for e in end[fronts]])
    return np.column_stack([in_top[fronts], end[fronts] != 0, opposite, end[fronts]])


def graph_rows(g: dict, index: int, world=None) -> tuple[np.ndarray, np.ndarray]:
    """(rows, labels) of one stored graph's labelled frontiers."""
    x = g["x"].numpy()
    n = len(x)
    goal = n - 1
    sub = g["subgoal_mask"].numpy()
    mask = sub & (g["ps"].numpy() < 0.5)
    if not mask.any():
        return np.zeros((0, len(COLUMNS) - 1)), np.zeros(0)  # load_table adds the regret
    ei = g["edge_index"].numpy()
    w = g["edge_attr"].numpy()[:, 0]
    goal_len = np.full(n, np.inf)
    at_goal = ei[1] == goal
    goal_len[ei[0, at_goal]] = w[at_goal]
    inner = (ei[0] != goal) & (ei[1] != goal)
    adj = coo_matrix((w[inner] + 1e-6, (ei[0, inner], ei[1, inner])), shape=(n, n)).tocsr()
    fronts = np.flatnonzero(mask)
    dist = dijkstra(adj, indices=fronts)
    subs = np.flatnonzero(sub)
    best = goal_len[subs].min()
    ranks = np.argsort(np.argsort(goal_len[subs]))
    rank_of = dict(zip(subs.tolist(), ranks.tolist(), strict=True))
    red, blue = x[:goal, 2] > 0, x[:goal, 3] > 0
    dx, dy = x[:goal, 7], x[:goal, 8]

    def nearest(sel: np.ndarray) -> np.ndarray:
        if not sel.any():
            return np.full(len(fronts), 200.0)
        d = dist[:, :goal][:, sel].min(axis=1)
        return np.where(np.isfinite(d), d, 200.0)

    to_blue, to_red = nearest(blue), nearest(red)
    within = (dist[:, subs] < 10.0).sum(axis=1) - 1
    rows = []
    for k, f in enumerate(fronts):
        own = list(x[f, :7])
        gl = min(goal_len[f], 500.0)
        rows.append(own + [gl, gl - min(best, 500.0), rank_of[f]] + [
            n, len(subs), red.sum(), blue.sum(), float(blue.any()), dx.min(), dx.max(),
            dy.min(), dy.max(), x[f, 7] - dx.min(), dx.max() - x[f, 7], to_blue[k],
            to_red[k], within[k]] + [index])
    rows = np.array(rows, dtype=np.float64)
    extra = layout_columns(world, x, fronts) if world is not None else np.zeros((len(fronts), 4))
    return np.hstack([rows, extra]), g["vi"].numpy()[fronts].astype(np.float64)


def load_table(
    folders: list[str], seeds: range, scenario=None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(features, labels, trial seed per row) over ``folders``, trial seeds in ``seeds``;
    the ``layout``/``oracle`` columns are zeros unless ``scenario`` (a loaded Scenario) is given."""
    keep = set(seeds)
    by_seed: dict[int, list[dict]] = {}
    for d in folders:
        for s, g in load_samples(Path(d), keep):
            if "vi" in g:
                by_seed.setdefault(s, []).append(g)
    X, y, sid = [], [], []
    for s in sorted(by_seed):
        world = None
        if scenario is not None:
            world = generate(scenario.environment.name, s, **scenario.environment.params)
        for i, g in enumerate(by_seed[s]):
            r, lab = graph_rows(g, i, world)
            r = np.hstack([r, np.full((len(r), 1), policy_regret_m(s))])
            X.append(r)
            y.append(lab)
            sid.append(np.full(len(lab), s))
    return np.concatenate(X), np.concatenate(y), np.concatenate(sid)
