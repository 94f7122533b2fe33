"""Train one V_I network variant on data/parallel/voi with the card's split, tracking val RMSE.

    python experiments/voi_fit/train_variant.py NAME [--steps 8000] [--loss l2|huber]
        [--delta M] [--wd W] [--hidden H] [--dropout P] [--clip-q Q] [--eval-every N]

Same data, split (``split_by_seed``, val_fraction 0.1, seed 0: the shipped card's 12 val
seeds), optimiser (Adam, StepLR) and loader order as ``lsp_aig_mj.learning.training.fit``; with
the defaults it reproduces the 8000-step recipe shipped before this study (``--steps 1750``:
today's ``models/parallel/voi.pt``). Options the package lacks are added here: weight decay
(AdamW-style decoupled), dropout on each layer's update, Huber loss (``--delta`` in metres),
clipping the *training* labels at their ``--clip-q`` quantile (val / held-out labels are never
clipped), and keeping the checkpoint of lowest val RMSE (early stopping); ``--ema D``: all of
that on an exponential moving average of the weights (decay D) instead of the raw weights.
Every ``--eval-every`` steps: val RMSE. At the end: val and held-out
(data/parallel/voi_heldout, seeds 120:180) RMSE of the final and of the best-val checkpoint,
against predicting the *training* mean and against each set's own mean (the package's
``vi_mean_baseline_rmse_m`` is the latter). One JSON line per run goes to ``results.jsonl``;
models to ``models/NAME_{final,best}.pt`` (loadable by ``load_model``: dropout has no weights).
"""

from __future__ import annotations

import argparse
import copy
import json
import time
from pathlib import Path

import numpy as np
import torch
from torch_geometric.loader import DataLoader

from lsp_aig_mj.cli import parse_seed_range
from lsp_aig_mj.learning.dataset import load_samples
from lsp_aig_mj.learning.models import COST_SCALE_M, Architecture, SubgoalGNN, save_model
from lsp_aig_mj.learning.training import split_by_seed, to_data, voi_mask

HERE = Path(__file__).resolve().parent
DATA = Path("data/parallel/voi")
HELDOUT = Path("data/parallel/voi_heldout")


class DropoutGNN(SubgoalGNN):
    """SubgoalGNN with dropout on each layer's update and in the head (same weights)."""

    def __init__(self, arch: Architecture, p: float):
        super().__init__(arch)
        self.p = p

    def forward(self, x, edge_index, edge_attr, batch=None):
        from torch_geometric.nn import global_mean_pool
        from torch_geometric.utils import add_self_loops, remove_self_loops

        drop = torch.nn.functional.dropout
        h = self.encoder(x)
        edge_index, e = remove_self_loops(edge_index, edge_attr / COST_SCALE_M)
        edge_index, e = add_self_loops(edge_index, e, fill_value="mean", num_nodes=len(x))
        if batch is None:
            batch = torch.zeros(len(x), dtype=torch.long)
        for i, (conv, norm) in enumerate(zip(self.convs, self.norms, strict=True)):
            update = torch.nn.functional.leaky_relu(conv(h, edge_index, e), 0.1)
            if self.arch.context:
                update = update + self.contexts[i](global_mean_pool(h, batch))[batch]
            h = norm(h + drop(update, self.p, self.training))
        if self.arch.context:
            lin1, act, lin2 = self.head
            out = lin2(drop(act(lin1(h)), self.p, self.training))
        else:
            out = self.head(h)
        return out * COST_SCALE_M


def labels_preds(model, data) -> tuple[np.ndarray, np.ndarray]:
    model.eval()
    ys, ps = [], []
    with torch.no_grad():
        for b in DataLoader(data, batch_size=32):
            m = voi_mask(b)
            ps.append(model(b.x, b.edge_index, b.edge_attr, b.batch)[m, 0].numpy())
            ys.append(b.vi[m].numpy())
    model.train()
    return np.concatenate(ys), np.concatenate(ps)


def in_range(seed: int, span: str | None) -> bool:
    """Whether ``seed`` lies in ``span`` ("A:B", B excluded; ``None``: any)."""
    return span is None or seed in parse_seed_range(span)


def rmse(e) -> float:
    return float(np.sqrt(np.mean(np.square(e))))


def scores(model, data, train_mean: float) -> dict:
    y, p = labels_preds(model, data)
    r, base = rmse(p - y), rmse(y - train_mean)
    return {"rmse": round(r, 3), "train_mean_rmse": round(base, 3),
            "own_mean_rmse": round(float(y.std()), 3), "ratio": round(r / base, 3),
            "mae": round(float(np.abs(p - y).mean()), 3),
            "pred_ge40_mean": round(float(p[p >= 40].mean()), 1) if (p >= 40).any() else None,
            "label_at_pred_ge40": round(float(y[p >= 40].mean()), 1) if (p >= 40).any() else None,
            "n_pred_ge40": int((p >= 40).sum())}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("name")
    ap.add_argument("--steps", type=int, default=8000)
    ap.add_argument("--lr", type=float, default=1e-3)
    ap.add_argument("--lr-decay-every", type=int, default=3000)
    ap.add_argument("--lr-decay", type=float, default=0.5)
    ap.add_argument("--batch-size", type=int, default=8)
    ap.add_argument("--hidden", type=int, default=64)
    ap.add_argument("--no-context", action="store_true")
    ap.add_argument("--loss", choices=("l2", "huber", "l1"), default="l2")
    ap.add_argument("--delta", type=float, default=10.0, help="Huber delta, metres")
    ap.add_argument("--wd", type=float, default=0.0, help="decoupled weight decay (AdamW)")
    ap.add_argument("--dropout", type=float, default=0.0)
    ap.add_argument(
        "--clip-q", type=float, default=None, help="clip train labels at quantiles q, 1-q"
    )
    ap.add_argument("--eval-every", type=int, default=250)
    ap.add_argument(
        "--data",
        nargs="+",
        default=[str(DATA)],
        help="dataset folders, pooled in seed order (experiments/voi_data)",
    )
    ap.add_argument("--seeds", default="0:120", help="A:B, pool only these trial seeds "
                    "(the maps of this study; data/parallel/voi holds 0:300 now)")
    ap.add_argument("--heldout", nargs="+", default=[str(HELDOUT)], help="held-out folders")
    ap.add_argument("--heldout-seeds", default=None, help="A:B, held-out trial seeds")
    ap.add_argument("--out-dir", default=str(HERE), help="where models/ and results.jsonl go")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--ema", type=float, default=0.0, help="evaluate/save an EMA of the weights (decay)"
    )
    a = ap.parse_args()
    torch.set_num_threads(1)

    pooled = sorted((s, i, g) for d in a.data for i, (s, g) in enumerate(load_samples(Path(d))))
    samples = [(s, g) for s, _, g in pooled if "vi" in g and in_range(s, a.seeds)]
    out_dir = Path(a.out_dir)
    (out_dir / "models").mkdir(parents=True, exist_ok=True)
    val_seeds = split_by_seed([s for s, _ in samples], 0.1, 0)
    train = [to_data(g) for s, g in samples if s not in val_seeds]
    val = [to_data(g) for s, g in samples if s in val_seeds]
    y_train = torch.cat([d.vi[voi_mask(d)] for d in train]).numpy()
    train_mean = float(y_train.mean())
    clip = None
    if a.clip_q is not None:
        lo, hi = np.quantile(y_train, [a.clip_q, 1 - a.clip_q])
        clip = (float(lo), float(hi))
        for d in train:
            d.vi = d.vi.clamp(clip[0], clip[1])

    arch = Architecture(kind="voi", hidden=a.hidden, layers=4, heads=2,
                        context=not a.no_context, in_features=int(train[0].x.shape[1]))
    torch.manual_seed(a.seed)
    model = DropoutGNN(arch, a.dropout) if a.dropout > 0 else SubgoalGNN(arch)
    if a.wd > 0:
        opt = torch.optim.AdamW(model.parameters(), lr=a.lr, weight_decay=a.wd)
    else:
        opt = torch.optim.Adam(model.parameters(), lr=a.lr)
    sched = torch.optim.lr_scheduler.StepLR(opt, a.lr_decay_every, a.lr_decay)
    gen = torch.Generator().manual_seed(a.seed)
    loader = DataLoader(train, batch_size=a.batch_size, shuffle=True, generator=gen)
    ema = (
        torch.optim.swa_utils.AveragedModel(
            model, multi_avg_fn=torch.optim.swa_utils.get_ema_multi_avg_fn(a.ema)
        )
        if a.ema
        else None
    )
    judged = ema.module if ema else model  # the network evaluated, kept and saved

    def loss_fn(out, b):
        m = voi_mask(b)
        if not m.any():
            return out.sum() * 0
        err = (out[m, 0] - b.vi[m]) / COST_SCALE_M
        if a.loss == "l2":
            return err.square().mean()
        if a.loss == "l1":
            return err.abs().mean()
        return torch.nn.functional.huber_loss(
            err, torch.zeros_like(err), delta=a.delta / COST_SCALE_M
        )

    t0 = time.perf_counter()
    step, curve, best = 0, [], (np.inf, -1, None)
    model.train()
    while step < a.steps:
        for b in loader:
            loss = loss_fn(model(b.x, b.edge_index, b.edge_attr, b.batch), b)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            if ema:
                ema.update_parameters(model)
            step += 1
            if step % a.eval_every == 0 or step == a.steps:
                y, p = labels_preds(judged, val)
                r = rmse(p - y)
                curve.append((step, round(r, 3)))
                if r < best[0]:
                    best = (r, step, copy.deepcopy(judged.state_dict()))
            if step >= a.steps:
                break
    train_s = time.perf_counter() - t0
    # read after training: a held-out folder may still be filling while this trains
    held = [to_data(g) for d in a.heldout for s, g in load_samples(Path(d))
            if "vi" in g and in_range(s, a.heldout_seeds)]
    model = judged

    out = {"name": a.name, "args": vars(a), "train_clip_m": clip,
           "train_mean_m": round(train_mean, 3), "train_s": round(train_s, 1),
           "val_curve": curve}
    out["final"] = {
        "step": step,
        "train": scores(model, train, train_mean),
        "val": scores(model, val, train_mean),
        "heldout": scores(model, held, train_mean),
    }
    card = {"kind": "voi", "environment": "parallel", "experiment": "experiments/voi_fit",
            "args": vars(a), "train_clip_m": clip,
            "data": {"path": a.data, "seeds": a.seeds, "val_seeds": sorted(val_seeds),
                     "graphs_train": len(train), "graphs_val": len(val)},
            "graph": {"subgoal_class_radius_cells": 0, "goal_offset_features": True}}
    save_model(model, out_dir / "models" / f"{a.name}_final.pt", {**card, "checkpoint": "final"})
    model.load_state_dict(best[2])
    out["best"] = {
        "step": best[1],
        "val": scores(model, val, train_mean),
        "heldout": scores(model, held, train_mean),
    }
    save_model(
        model,
        out_dir / "models" / f"{a.name}_best.pt",
        {**card, "checkpoint": f"best val RMSE, step {best[1]}"},
    )
    with open(out_dir / "results.jsonl", "a") as fh:
        fh.write(json.dumps(out) + "\n")
    f, bb = out["final"], out["best"]
    print(
        f"{a.name}: {train_s:.0f} s | final val {f['val']['rmse']} ({f['val']['ratio']}) "
        f"held {f['heldout']['rmse']} ({f['heldout']['ratio']}) train {f['train']['rmse']} | "
        f"best@{bb['step']} val {bb['val']['rmse']} ({bb['val']['ratio']}) "
        f"held {bb['heldout']['rmse']} ({bb['heldout']['ratio']})"
    )
    print("curve", curve)


if __name__ == "__main__":
    main()
