"""Where a V_I network's squared error lies on held-out maps: by label size and by whether
the graph has a blue (map room) node yet.

    python experiments/voi_data/sse_blue.py MODEL.pt [DATA A:B]

Defaults: ``data/parallel/voi_more`` maps 300:420. Baseline: the model card's training
mean (``metrics.train.vi_mean_label_m``). Prints, per group of labelled frontiers, its
share of the network's and of the baseline's squared error, both RMSEs and the mean
label and prediction, then the RMSE the network would have were the large labels
without any blue node predicted exactly.
"""

import sys

import numpy as np
import torch

from lsp_aig_mj.grid import BLUE
from lsp_aig_mj.learning.dataset import load_samples
from lsp_aig_mj.learning.models import load_model
from lsp_aig_mj.learning.training import to_data, voi_mask

LARGE_M = 40.0


def main() -> None:
    torch.set_num_threads(1)
    model, card = load_model(sys.argv[1], kind="voi")
    model.eval()
    folder, span = (sys.argv[2], sys.argv[3]) if len(sys.argv) > 3 else ("data/parallel/voi_more",
                                                                        "300:420")
    lo, hi = (int(v) for v in span.split(":"))
    train_mean = float(card["metrics"]["train"]["vi_mean_label_m"])
    labels, preds, blue = [], [], []
    with torch.no_grad():
        for seed, sample in load_samples(folder):
            if not lo <= seed < hi or "vi" not in sample:
                continue
            d = to_data(sample)
            m = voi_mask(d)
            preds.append(model(d.x, d.edge_index, d.edge_attr)[m, 0].numpy())
            labels.append(d.vi[m].numpy())
            blue.append(np.full(int(m.sum()), bool((d.x[:, BLUE] > 0.5).any())))
    y, p, b = (np.concatenate(a) for a in (labels, preds, blue))
    err, base = (p - y) ** 2, (y - train_mean) ** 2
    print(f"{len(y)} frontiers: RMSE {np.sqrt(err.mean()):.2f} m, training mean "
          f"({train_mean:.2f} m) {np.sqrt(base.mean()):.2f} m")
    large = y >= LARGE_M
    groups = {"blue node in the graph": b, "no blue node": ~b, f"label >= {LARGE_M:.0f} m": large,
              f"label >= {LARGE_M:.0f} m, no blue": large & ~b,
              f"label >= {LARGE_M:.0f} m, blue": large & b}
    for name, g in groups.items():
        print(f"{name:26s} n {g.sum():6d}  share of SSE {err[g].sum() / err.sum():.2f} "
              f"(baseline {base[g].sum() / base.sum():.2f})  RMSE {np.sqrt(err[g].mean()):5.1f} "
              f"(baseline {np.sqrt(base[g].mean()):5.1f})  label {y[g].mean():5.1f}  "
              f"prediction {p[g].mean():5.1f}")
    exact = err.copy()
    exact[large & ~b] = 0.0
    print(f"RMSE were the large labels without blue exact: {np.sqrt(exact.mean()):.2f} m")


if __name__ == "__main__":
    main()
