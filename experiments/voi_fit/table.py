"""Markdown table of results.jsonl (last run of each name): final and best-val checkpoints.

python experiments/voi_fit/table.py
"""

import json
from pathlib import Path

runs = {}
for line in (Path(__file__).resolve().parent / "results.jsonl").read_text().splitlines():
    r = json.loads(line)
    runs[r["name"]] = r
print(
    "| variant | checkpoint | val RMSE | val train-mean RMSE | val ratio | held-out RMSE "
    "| held-out train-mean RMSE | held-out ratio | held-out preds >= 40 m: n, mean pred / label |"
)
print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | --- |")
for name, r in runs.items():
    for ck in ("final", "best"):
        v, h = r[ck]["val"], r[ck]["heldout"]
        print(
            f"| {name} | {ck} (step {r[ck]['step']}) | {v['rmse']:.2f} | "
            f"{v['train_mean_rmse']:.2f} | "
            f"{v['ratio']:.3f} | {h['rmse']:.2f} | {h['train_mean_rmse']:.2f} | {h['ratio']:.3f} | "
            f"{h['n_pred_ge40']}, {h['pred_ge40_mean']} / {h['label_at_pred_ge40']} |"
        )
