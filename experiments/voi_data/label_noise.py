"""How much do a frontier's V_I labels move between consecutive labelled views of one trial?

    python experiments/voi_data/label_noise.py [DATA A:B]

Defaults: ``data/parallel/voi_more`` maps 300:420. Subgoal nodes of consecutive labelled
graphs of a trial (``--voi-every 5``: about 2 m of the robot's travel apart) are matched
by their goal-offset position (the graph's last two features, in 10 m units) within
0.5 m. Prints the RMS difference of matched labels, for all and for those with a label
of 40 m or more, and their correlation: label noise bounds how well any network can fit.
"""

import sys

import numpy as np

from lsp_aig_mj.learning.dataset import load_samples
from lsp_aig_mj.learning.node_features import GOAL_OFFSET_SCALE_M
from lsp_aig_mj.learning.training import to_data, voi_mask

MATCH_M = 0.5


def main() -> None:
    folder, span = (sys.argv[1], sys.argv[2]) if len(sys.argv) > 2 else ("data/parallel/voi_more",
                                                                        "300:420")
    lo, hi = (int(v) for v in span.split(":"))
    last_seed, last, pairs = None, None, []
    for seed, sample in load_samples(folder):
        if not lo <= seed < hi or "vi" not in sample:
            continue
        d = to_data(sample)
        m = voi_mask(d).numpy()
        pos = d.x[:, -2:].numpy()[m] * GOAL_OFFSET_SCALE_M
        label = d.vi.numpy()[m]
        if last is not None and last_seed == seed and len(last[0]) and len(pos):
            dist = np.linalg.norm(pos[:, None, :] - last[0][None, :, :], axis=2)
            j = dist.argmin(axis=1)
            ok = dist[np.arange(len(pos)), j] < MATCH_M
            pairs += list(zip(label[ok], last[1][j[ok]], strict=True))
        last_seed, last = seed, (pos, label)
    a = np.array(pairs)
    diff = a[:, 0] - a[:, 1]
    large = a.max(axis=1) >= 40.0
    rms, rms_large = np.sqrt(np.mean(diff**2)), np.sqrt(np.mean(diff[large] ** 2))
    corr = np.corrcoef(a.T)[0, 1]
    print(f"{len(a)} matched pairs: RMS difference {rms:.2f} m (labels' std "
          f"{a[:, 0].std():.2f} m), correlation {corr:.3f}")
    print(f"{large.sum()} pairs with a label >= 40 m: RMS difference {rms_large:.1f} m, "
          f"mean labels {a[large].mean():.1f} m")


if __name__ == "__main__":
    main()
