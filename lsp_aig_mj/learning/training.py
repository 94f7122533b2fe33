"""Fitting the subgoal networks: losses, metrics, the training loop.

LSP (``kind="lsp"``): weighted BCE on P_S, L1 on R_S for successes and on R_E
for failures, subgoal nodes only, as the lab's LSP-GNN loss
(RAIL-group/RAIL-group-software,
``modules/lsp_gnn/lsp_gnn/learning/models/lsp.py``, ``AbstractLSP.loss``).
V_I (``kind="voi"``): L1 (or, with ``vi_loss="l2"``, squared error) on V_I for
frontiers that do not lead to the goal.
Validation is split by trial seed so no map is in both sets.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import torch
from torch_geometric.data import Data
from torch_geometric.loader import DataLoader
from tqdm import tqdm

from lsp_aig_mj.learning.models import COST_SCALE_M, Architecture, SubgoalGNN


@dataclass(frozen=True)
class TrainSettings:
    steps: int = 3000
    batch_size: int = 8
    lr: float = 1e-3
    lr_decay_every: int = 1000
    lr_decay: float = 0.5
    val_fraction: float = 0.15
    seed: int = 0
    vi_loss: str = "l1"
    """``"l1"`` fits the median V_I, ``"l2"`` the mean: Eq. 3 wants the expected value, and
    where V_I is 0 in most trials and large in the rest the median is 0."""


def to_data(sample: dict) -> Data:
    keys = ("ps", "rs", "re", "vi")
    extra = {k: sample[k].float() for k in keys if k in sample}
    return Data(
        x=sample["x"].float(), edge_index=sample["edge_index"].long(),
        edge_attr=sample["edge_attr"].float(), subgoal_mask=sample["subgoal_mask"].bool(),
        **extra,
    )


def split_by_seed(seeds: list[int], val_fraction: float, rng_seed: int) -> set[int]:
    """The validation seeds: a fixed random subset of whole trials."""
    unique = np.array(sorted(set(seeds)))
    rng = np.random.default_rng(rng_seed)
    n_val = max(1, int(round(val_fraction * len(unique)))) if len(unique) > 1 else 0
    return set(rng.choice(unique, size=n_val, replace=False).tolist()) if n_val else set()


def lsp_loss(out: torch.Tensor, batch: Data, pos_weight: float) -> torch.Tensor:
    m = batch.subgoal_mask
    logit, rs, re = out[m, 0], out[m, 1], out[m, 2]
    ps = batch.ps[m]
    bce = torch.nn.functional.binary_cross_entropy_with_logits(
        logit, ps, pos_weight=torch.tensor(pos_weight)
    )
    succ = ps > 0.5
    l_rs = (rs[succ] - batch.rs[m][succ]).abs().mean() if succ.any() else out.sum() * 0
    l_re = (re[~succ] - batch.re[m][~succ]).abs().mean() if (~succ).any() else out.sum() * 0
    return bce + (l_rs + l_re) / COST_SCALE_M


def voi_mask(batch: Data) -> torch.Tensor:
    return batch.subgoal_mask & (batch.ps < 0.5)


def voi_loss(out: torch.Tensor, batch: Data, kind: str = "l1") -> torch.Tensor:
    m = voi_mask(batch)
    if not m.any():
        return out.sum() * 0
    err = (out[m, 0] - batch.vi[m]) / COST_SCALE_M
    return err.abs().mean() if kind == "l1" else err.square().mean()


def auc(scores: np.ndarray, labels: np.ndarray) -> float | None:
    """Area under the ROC curve by the rank-sum (Mann-Whitney) formula."""
    pos, neg = labels > 0.5, labels <= 0.5
    if not pos.any() or not neg.any():
        return None
    order = np.argsort(scores, kind="mergesort")
    ranks = np.empty(len(scores))
    ranks[order] = np.arange(1, len(scores) + 1)
    # average ranks of ties
    for value in np.unique(scores):
        tie = scores == value
        if tie.sum() > 1:
            ranks[tie] = ranks[tie].mean()
    return float((ranks[pos].sum() - pos.sum() * (pos.sum() + 1) / 2) / (pos.sum() * neg.sum()))


def choice_accuracy(
    prob: np.ndarray, labels: np.ndarray, graph: np.ndarray
) -> tuple[int, float | None]:
    """Over graphs with both a success and a failure subgoal (a choice to get right):
    their number and the share whose highest-P_S subgoal is a success."""
    choices = right = 0
    for g in np.unique(graph):
        sel = graph == g
        y = labels[sel] > 0.5
        if y.all() or not y.any():
            continue
        choices += 1
        right += bool(y[np.argmax(prob[sel])])
    return choices, (right / choices if choices else None)


@torch.no_grad()
def resolve_device(name: str) -> str:
    """``auto``: CUDA when torch sees a GPU, else the CPU; ``cpu`` / ``cuda`` as given
    (``ValueError`` for ``cuda`` without a GPU)."""
    if name == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    if name == "cuda" and not torch.cuda.is_available():
        raise ValueError("--device cuda: torch sees no CUDA device here (use auto or cpu)")
    if name not in ("cpu", "cuda"):
        raise ValueError(f"--device {name!r}: expected auto, cpu or cuda")
    return name


def evaluate(model: SubgoalGNN, data: list[Data], vi_train_mean_m: float | None = None) -> dict:
    """Metrics of ``model`` on ``data`` (computed on the CPU, wherever the model ran).

    For V_I: ``vi_mean_baseline_rmse_m`` is the RMSE of predicting ``data``'s own mean
    label (its spread); with ``vi_train_mean_m`` (the training labels' mean) also
    ``vi_train_mean_rmse_m``, the RMSE of predicting that constant: the baseline a
    network must beat on labels it has not seen.
    """
    if not data:
        return {}
    model.eval()
    device = next(model.parameters()).device
    outs, batches = [], []
    with torch.no_grad():
        for batch in DataLoader(data, batch_size=32):
            on = batch.to(device)
            outs.append(model(on.x, on.edge_index, on.edge_attr, on.batch).cpu())
            batches.append(batch)
    if model.arch.kind == "lsp":
        logit = torch.cat([o[b.subgoal_mask, 0] for o, b in zip(outs, batches, strict=True)])
        rs = torch.cat([o[b.subgoal_mask, 1] for o, b in zip(outs, batches, strict=True)])
        re = torch.cat([o[b.subgoal_mask, 2] for o, b in zip(outs, batches, strict=True)])
        ps = torch.cat([b.ps[b.subgoal_mask] for b in batches])
        y_rs = torch.cat([b.rs[b.subgoal_mask] for b in batches])
        y_re = torch.cat([b.re[b.subgoal_mask] for b in batches])
        offsets = np.cumsum([0] + [b.num_graphs for b in batches[:-1]])
        graph = torch.cat(
            [b.batch[b.subgoal_mask] + int(o) for o, b in zip(offsets, batches, strict=True)]
        )
        succ = ps > 0.5
        prob = torch.sigmoid(logit).numpy()
        choices, right = choice_accuracy(prob, ps.numpy(), graph.numpy())
        return {
            "subgoals": int(len(ps)),
            "ps_accuracy": float(((prob > 0.5) == succ.numpy()).mean()),
            "ps_auc": auc(prob, ps.numpy()),
            "choice_graphs": choices,
            "choice_accuracy": right,
            "rs_mae_m": float((rs[succ] - y_rs[succ]).abs().mean()) if succ.any() else None,
            "re_mae_m": float((re[~succ] - y_re[~succ]).abs().mean()) if (~succ).any() else None,
        }
    pred = torch.cat([o[voi_mask(b), 0] for o, b in zip(outs, batches, strict=True)])
    y = torch.cat([b.vi[voi_mask(b)] for b in batches])
    metrics = {
        "subgoals": int(len(y)),
        "vi_mae_m": float((pred - y).abs().mean()) if len(y) else None,
        "vi_mean_label_m": float(y.mean()) if len(y) else None,
        "vi_zero_baseline_mae_m": float(y.abs().mean()) if len(y) else None,
        "vi_rmse_m": float((pred - y).square().mean().sqrt()) if len(y) else None,
        "vi_mean_baseline_rmse_m": float(y.std(correction=0)) if len(y) else None,
    }
    if vi_train_mean_m is not None and len(y):
        metrics["vi_train_mean_rmse_m"] = float((y - vi_train_mean_m).square().mean().sqrt())
    return metrics


def vi_label_mean(data: list[Data]) -> float | None:
    """Mean V_I label over the labelled subgoals of ``data`` (``None`` without any)."""
    labels = [d.vi[voi_mask(d)] for d in data if "vi" in d]
    labels = torch.cat(labels) if labels else torch.zeros(0)
    return float(labels.mean()) if len(labels) else None


def fit(
    train: list[Data],
    val: list[Data],
    arch: Architecture,
    settings: TrainSettings,
    progress: bool = True,
    device: str = "cpu",
) -> tuple[SubgoalGNN, dict]:
    """Train a fresh network on ``device``; returns it (on the CPU) and the metrics."""
    torch.manual_seed(settings.seed)
    model = SubgoalGNN(arch).to(device)
    opt = torch.optim.Adam(model.parameters(), lr=settings.lr)
    sched = torch.optim.lr_scheduler.StepLR(opt, settings.lr_decay_every, settings.lr_decay)
    n_pos = sum(float(d.ps[d.subgoal_mask].sum()) for d in train)
    n_all = sum(int(d.subgoal_mask.sum()) for d in train)
    pos_weight = (n_all - n_pos) / max(n_pos, 1.0)
    gen = torch.Generator().manual_seed(settings.seed)
    loader = DataLoader(train, batch_size=settings.batch_size, shuffle=True, generator=gen)
    t0 = time.perf_counter()
    step, losses = 0, []
    bar = tqdm(total=settings.steps, desc=f"train {arch.kind}", disable=not progress, unit="step")
    model.train()
    while step < settings.steps:
        for batch in loader:
            batch = batch.to(device)
            out = model(batch.x, batch.edge_index, batch.edge_attr, batch.batch)
            if arch.kind == "lsp":
                loss = lsp_loss(out, batch, pos_weight)
            else:
                loss = voi_loss(out, batch, settings.vi_loss)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            losses.append(float(loss.detach()))
            step += 1
            bar.update(1)
            if step % 50 == 0:
                bar.set_postfix(loss=f"{np.mean(losses[-50:]):.3f}")
            if step >= settings.steps:
                break
    bar.close()
    metrics = {
        "train_time_s": round(time.perf_counter() - t0, 1),
        "final_train_loss": float(np.mean(losses[-100:])) if losses else None,
        "pos_weight": pos_weight,
        "train": evaluate(model, train),
        "val": evaluate(model, val, vi_label_mean(train) if arch.kind == "voi" else None),
        "device": device,
    }
    model.eval()
    return model.cpu(), metrics
