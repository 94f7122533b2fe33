"""How much of V_I can *any* learner predict from what the graph holds?

    python experiments/voi_bound/bound.py [--groups own,goal,graph,time ...] [--json OUT]

Gradient-boosted trees (scikit-learn's HistGradientBoostingRegressor, squared error) on the
per-frontier features of ``features.py``, trained on the shipped V_I network's training maps
(data/parallel/voi, trial seeds 0:300, the same 30 validation maps held out for early stopping),
scored on the held-out maps 300:420 (data/parallel/voi_more) as RMSE over the RMSE of
predicting the training mean: the ratio the V_I goal asks to be <= 0.8.
Each ``--groups`` argument is one run (comma-separated feature groups).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
from features import COLUMNS, GROUPS, load_table
from sklearn.ensemble import HistGradientBoostingRegressor

from lsp_aig_mj.config import load_scenario
from lsp_aig_mj.learning.training import split_by_seed


def rmse(e: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(e))))


def main() -> None:
    ap = argparse.ArgumentParser()
    base_groups = "own,goal,graph,time"
    runs = ["own", "own,goal", "own,goal,graph", base_groups, base_groups + ",layout",
            base_groups + ",layout,oracle", base_groups + ",layout,regret",
            base_groups + ",layout,oracle,regret"]
    ap.add_argument("--groups", nargs="+", default=runs)
    ap.add_argument("--json", default=None)
    a = ap.parse_args()
    t0 = time.time()
    scenario = load_scenario("scenarios/parallel.yaml")
    X, y, sid = load_table(["data/parallel/voi"], range(0, 300), scenario)
    Xh, yh, _ = load_table(["data/parallel/voi_more"], range(300, 420), scenario)
    val_seeds = split_by_seed(sorted(set(sid.tolist())), 0.1, 0)
    is_val = np.isin(sid, sorted(val_seeds))
    mean = float(y[~is_val].mean())
    base = rmse(yh - mean)
    print(f"rows: train {int((~is_val).sum())}, val {int(is_val.sum())}, held-out {len(yh)}; "
          f"training mean {mean:.2f} m, its held-out RMSE {base:.2f} m "
          f"({time.time() - t0:.0f} s)")
    out = []
    for spec in a.groups:
        cols = [COLUMNS.index(c) for g in spec.split(",") for c in GROUPS[g]]
        best = None
        for leaf in (20, 100, 400):
            m = HistGradientBoostingRegressor(max_iter=600, learning_rate=0.05,
                                              min_samples_leaf=leaf, random_state=0,
                                              early_stopping=False)
            m.fit(X[~is_val][:, cols], y[~is_val])
            v = rmse(m.predict(X[is_val][:, cols]) - y[is_val])
            if best is None or v < best[0]:
                best = (v, leaf, m)
        v, leaf, m = best
        ph = m.predict(Xh[:, cols])
        r = rmse(ph - yh)
        big = yh >= 40
        blue = Xh[:, COLUMNS.index("any_blue")] > 0
        sse = np.square(ph - yh)
        fit = rmse(m.predict(X[~is_val][:, cols]) - y[~is_val]) / rmse(y[~is_val] - mean)
        row = {"groups": spec, "min_samples_leaf": leaf, "val_rmse": round(v, 3),
               "heldout_rmse": round(r, 3), "ratio": round(r / base, 3),
               "train_ratio": round(fit, 3),
               "pred_at_label_ge40": round(float(ph[big].mean()), 1),
               "sse_share_ge40_blue_seen": round(float(sse[big & blue].sum() / sse.sum()), 3),
               "sse_share_ge40_no_blue": round(float(sse[big & ~blue].sum() / sse.sum()), 3),
               }
        print(json.dumps(row))
        out.append(row)
    if a.json:
        with open(a.json, "w") as fh:
            for row in out:
                fh.write(json.dumps(row) + "\n")


if __name__ == "__main__":
    main()
