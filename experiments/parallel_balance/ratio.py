"""Each planner's cost over Naive's from eval results (an eval ``--out`` folder or its results.csv).

    python experiments/parallel_balance/ratio.py RESULTS [RESULTS ...] [--over naive]

Per file: each planner's mean cost, its mean over the shortest path, and its ratio of
means to the baseline with a paired percentile-bootstrap 95% CI (2000 resamples of seeds).
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np


def ratio_ci(base: np.ndarray, other: np.ndarray, n: int = 2000, seed: int = 0):
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, len(base), size=(n, len(base)))
    boots = other[idx].mean(axis=1) / base[idx].mean(axis=1)
    return other.mean() / base.mean(), tuple(np.percentile(boots, [2.5, 97.5]))


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("folders", nargs="+", type=Path)
    p.add_argument("--over", default="naive")
    a = p.parse_args()
    for folder in a.folders:
        path = folder / "results.csv" if folder.is_dir() else folder
        rows = list(csv.DictReader(open(path)))
        by = {}
        for r in rows:
            by.setdefault(r["planner"], {})[int(r["seed"])] = (
                float(r["cost_m"]),
                float(r["shortest_path_m"]),
            )
        base = by[a.over]
        print(f"{path}: {len(base)} seeds")
        for planner, costs in by.items():
            seeds = sorted(set(costs) & set(base))
            c = np.array([costs[s][0] for s in seeds])
            b = np.array([base[s][0] for s in seeds])
            sp = np.array([costs[s][1] for s in seeds])
            r, (lo, hi) = ratio_ci(b, c)
            print(
                f"  {planner:11s} {c.mean():7.1f} m  {c.mean() / sp.mean():.2f}x shortest  "
                f"/ {a.over} {r:.3f} [{lo:.3f}, {hi:.3f}]"
            )


if __name__ == "__main__":
    main()
