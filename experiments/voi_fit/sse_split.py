"""Where a V_I model's squared error comes from, against predicting the training mean.

    python experiments/voi_fit/sse_split.py MODEL.pt [val|heldout]

Per bucket of the *prediction* and of the *label*: count, mean label, mean prediction,
the model's share of the total squared error, and the training-mean baseline's squared
error in the same frontiers (both as mean squared error over all frontiers of the set,
so each column sums to the RMSE^2 of the whole set).
"""

import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from train_variant import DATA, HELDOUT, labels_preds  # noqa: E402

from lsp_aig_mj.learning.dataset import load_samples  # noqa: E402
from lsp_aig_mj.learning.models import load_model  # noqa: E402
from lsp_aig_mj.learning.training import split_by_seed, to_data, voi_mask  # noqa: E402

torch.set_num_threads(1)
model, card = load_model(sys.argv[1], kind="voi")
which = sys.argv[2] if len(sys.argv) > 2 else "heldout"
samples = [(s, g) for s, g in load_samples(DATA) if "vi" in g]
val_seeds = split_by_seed([s for s, _ in samples], 0.1, 0)
train = [to_data(g) for s, g in samples if s not in val_seeds]
tm = float(torch.cat([d.vi[voi_mask(d)] for d in train]).mean())
data = (
    [to_data(g) for s, g in samples if s in val_seeds]
    if which == "val"
    else [to_data(g) for _, g in load_samples(HELDOUT) if "vi" in g]
)
y, p = labels_preds(model, data)
n = len(y)
print(
    f"{sys.argv[1]} on {which}: {n} frontiers, RMSE {np.sqrt(np.mean((p - y) ** 2)):.2f}, "
    f"training mean ({tm:.2f} m) {np.sqrt(np.mean((tm - y) ** 2)):.2f}"
)
edges = (-np.inf, -1e-6, 1e-6, 5, 20, 40, 60, np.inf)
for name, v in (("prediction", p), ("label", y)):
    print(
        f"| {name} (m) | count | mean label | mean pred | model MSE part | mean-baseline MSE part |"
    )
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        k = (v >= lo) & (v < hi)
        if k.any():
            nm = "< 0" if lo == -np.inf else "0" if hi == 1e-6 else f"[{lo:g}, {hi:g})"
            print(
                f"| {nm} | {k.sum()} | {y[k].mean():.1f} | {p[k].mean():.1f} | "
                f"{((p[k] - y[k]) ** 2).sum() / n:.1f} | {((tm - y[k]) ** 2).sum() / n:.1f} |"
            )
