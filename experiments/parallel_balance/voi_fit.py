"""How a V_I network's predictions follow its held-out labels, by label size.

    python experiments/parallel_balance/voi_fit.py MODEL.pt DATA_DIR

Reads the model card's validation seeds, runs the network on those seeds' graphs and
prints, for the frontiers that carry a V_I label (subgoals with P_S label 0), per label
bucket: count, mean label, mean prediction; then the RMSE of the network, of the
training mean and of predicting 0.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import torch

from lsp_aig_mj.learning.dataset import load_samples
from lsp_aig_mj.learning.models import load_model
from lsp_aig_mj.learning.training import to_data, voi_mask

BUCKETS_M = (-np.inf, -1e-6, 1e-6, 5.0, 20.0, 60.0, np.inf)


def labels_and_predictions(model, samples) -> tuple[np.ndarray, np.ndarray]:
    ys, ps = [], []
    with torch.inference_mode():
        for _, sample in samples:
            d = to_data(sample)
            m = voi_mask(d)
            ys.append(d.vi[m].numpy())
            ps.append(model(d.x, d.edge_index, d.edge_attr)[m, 0].numpy())
    return np.concatenate(ys), np.concatenate(ps)


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("model", type=Path)
    p.add_argument("data", type=Path)
    a = p.parse_args()
    model, card = load_model(a.model, kind="voi")
    model.eval()
    val = set(card["data"]["val_seeds"])
    everything = load_samples(a.data)
    y_val, pred = labels_and_predictions(model, [s for s in everything if s[0] in val])
    y_train, _ = labels_and_predictions(model, [s for s in everything if s[0] not in val])
    print(f"{a.model}: {len(y_val)} held-out V_I labels from {len(val)} seeds")
    print("| label (m) | count | mean label | mean prediction |")
    print("| --- | ---: | ---: | ---: |")
    for lo, hi in zip(BUCKETS_M[:-1], BUCKETS_M[1:], strict=True):
        m = (y_val >= lo) & (y_val < hi)
        if m.any():
            name = "< 0" if lo == -np.inf else "0" if hi == 1e-6 else f"[{lo:.0f}, {hi:.0f})"
            print(f"| {name} | {m.sum()} | {y_val[m].mean():.1f} | {pred[m].mean():.1f} |")

    def rmse(e: np.ndarray) -> float:
        return float(np.sqrt(np.mean(np.square(e))))

    fit = {
        "rmse_network_m": rmse(pred - y_val),
        "rmse_training_mean_m": rmse(y_train.mean() - y_val),
        "rmse_zero_m": rmse(y_val),
        "training_mean_m": float(y_train.mean()),
        "rank_correlation": float(np.corrcoef(np.argsort(np.argsort(pred)),
                                              np.argsort(np.argsort(y_val)))[0, 1]),
    }
    print(json.dumps({k: round(v, 3) for k, v in fit.items()}))


if __name__ == "__main__":
    main()
