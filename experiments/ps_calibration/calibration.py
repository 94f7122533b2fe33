"""How well is an LSP network's P_S calibrated on held-out maps?

``python experiments/ps_calibration/calibration.py --data DIR [--scenario S] [--model M]
[--seeds A:B] [--json]``

The LSP loss weights success labels by ``pos_weight`` (failures / successes in the
training set, the card's ``metrics.pos_weight``); the lab's loss weights its success
term too (RAIL-group/RAIL-group-software, modules/lsp_gnn/lsp_gnn/learning/models/lsp.py,
``AbstractLSP.loss``). The weighted optimum of the loss is ``logit(P_S) +
log(pos_weight)``, so predictions run high. Figures: per bin of predicted P_S the
mean prediction and the success rate; the negative log-likelihood as predicted and at
the logit offset (grid, 0.01 steps) that minimises it, beside ``-log(pos_weight)``.
``DIR`` is a datagen folder (LSP or V_I labels); the seeds default to the model's
validation maps (its card's ``data.val_seeds``). See README.md beside this file for
the measured answer.
"""

from __future__ import annotations

import json
import sys

import numpy as np

from lsp_aig_mj.cli import OneLineParser, bad_input, parse_seed_range
from lsp_aig_mj.config import ConfigError, load_scenario

BINS = (0.0, 0.1, 0.3, 0.5, 0.7, 0.9, 1.0)
OFFSETS = np.round(np.arange(-5.0, 2.0 + 1e-9, 0.01), 2)


def nll(logits: np.ndarray, labels: np.ndarray, offset: float = 0.0) -> float:
    """Mean binary negative log-likelihood of ``labels`` under ``sigmoid(logits + offset)``."""
    z = np.asarray(logits, float) + offset
    y = np.asarray(labels, float)
    return float(np.mean(np.logaddexp(0.0, z) - y * z))


def calibration(logits: np.ndarray, labels: np.ndarray) -> dict:
    """Reliability bins, NLL as predicted and the NLL-best logit offset (see module doc)."""
    logits, labels = np.asarray(logits, float), np.asarray(labels, float)
    p = 1.0 / (1.0 + np.exp(-logits))
    out: dict = {"subgoals": len(p), "success_rate": round(float(labels.mean()), 3),
                 "mean_pred": round(float(p.mean()), 3)}
    for lo, hi in zip(BINS[:-1], BINS[1:], strict=True):
        k = (p >= lo) & ((p < hi) if hi < 1.0 else (p <= hi))
        out[f"pred_{lo:g}_{hi:g}"] = (
            {"n": int(k.sum()), "mean_pred": round(float(p[k].mean()), 3),
             "success_rate": round(float(labels[k].mean()), 3)} if k.any() else {"n": 0}
        )
    losses = [nll(logits, labels, o) for o in OFFSETS]
    best = int(np.argmin(losses))
    out["nll"] = round(nll(logits, labels), 4)
    out["best_logit_offset"] = float(OFFSETS[best])
    out["nll_at_best_offset"] = round(losses[best], 4)
    return out


def ps_figures(model_path: str, data_root: str, seeds: list[int] | None = None) -> dict:
    """:func:`calibration` of ``model_path``'s P_S on ``data_root``'s graphs of ``seeds``
    (default: the model's validation maps), with the card's ``-log(pos_weight)``."""
    import torch

    from lsp_aig_mj.learning.dataset import load_samples
    from lsp_aig_mj.learning.models import load_model

    torch.set_num_threads(1)
    model, card = load_model(model_path, kind="lsp")
    seeds = sorted(card["data"]["val_seeds"]) if seeds is None else seeds
    logits, labels = [], []
    for _, s in load_samples(data_root, set(seeds)):
        k = s["subgoal_mask"]
        with torch.inference_mode():
            logits.append(model(s["x"], s["edge_index"], s["edge_attr"])[k, 0].numpy())
        labels.append(s["ps"][k].numpy())
    if not logits or not sum(len(v) for v in logits):
        raise ValueError(f"{data_root}: no labelled subgoals on seeds {seeds}")
    figures = {"model": model_path, "data": data_root, "maps": len(set(seeds))}
    figures.update(calibration(np.concatenate(logits), np.concatenate(labels)))
    weight = card.get("metrics", {}).get("pos_weight")
    if weight:
        figures["minus_log_pos_weight"] = round(-float(np.log(weight)), 3)
    return figures


def main(argv: list[str] | None = None) -> int:
    p = OneLineParser(prog="experiments/ps_calibration/calibration.py", description=__doc__)
    p.add_argument("--scenario", default="scenarios/parallel_blocked.yaml")
    p.add_argument("--model", default=None, help="LSP model (default: the scenario's)")
    p.add_argument("--data", required=True, help="a datagen folder (LSP or V_I labels)")
    p.add_argument("--seeds", default=None, help="A:B (default: the model's val maps)")
    p.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = p.parse_args(argv)
    try:
        seeds = list(parse_seed_range(args.seeds)) if args.seeds else None
        model = args.model or load_scenario(args.scenario).planner.models["lsp"]
        figures = ps_figures(model, args.data, seeds)
    except KeyError:
        return bad_input(f"{args.scenario}: planner.models.lsp: missing (or give --model)")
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
