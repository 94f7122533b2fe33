"""Score a saved V_I model as train_variant.py does: val (card split of data/parallel/voi) and
held-out (data/parallel/voi_heldout) RMSE against the training mean.

    python experiments/voi_fit/score_model.py MODEL.pt [HELDOUT_DIR A:B]

``HELDOUT_DIR A:B``: another held-out folder and its trial seeds (experiments/voi_data).
"""

import json
import sys
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from train_variant import DATA, HELDOUT, in_range, scores  # noqa: E402

from lsp_aig_mj.learning.dataset import load_samples  # noqa: E402
from lsp_aig_mj.learning.models import load_model  # noqa: E402
from lsp_aig_mj.learning.training import split_by_seed, to_data, voi_mask  # noqa: E402

torch.set_num_threads(1)
model, card = load_model(sys.argv[1], kind="voi")
# The model's own maps: a package card's trial_seeds, an experiment card's seeds (0:120 before).
trained = card["data"].get("trial_seeds") or card["data"].get("seeds") or "0:120"
trained = trained if isinstance(trained, str) else f"{trained[0]}:{trained[1]}"
samples = [(s, g) for s, g in load_samples(DATA) if "vi" in g and in_range(s, trained)]
val_seeds = split_by_seed([s for s, _ in samples], 0.1, 0)
assert sorted(val_seeds) == sorted(card["data"]["val_seeds"])
train = [to_data(g) for s, g in samples if s not in val_seeds]
val = [to_data(g) for s, g in samples if s in val_seeds]
held_dir, span = (Path(sys.argv[2]), sys.argv[3]) if len(sys.argv) > 3 else (HELDOUT, None)
held = [to_data(g) for s, g in load_samples(held_dir) if "vi" in g and in_range(s, span)]
tm = float(torch.cat([d.vi[voi_mask(d)] for d in train]).mean())
print(
    json.dumps(
        {
            "model": sys.argv[1],
            "train_mean_m": round(tm, 3),
            "train": scores(model, train, tm),
            "val": scores(model, val, tm),
            "heldout": scores(model, held, tm),
        }
    )
)
