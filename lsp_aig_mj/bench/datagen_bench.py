"""``bench datagen``: labelled graphs per second per worker, kinematic vs physics mode.

Runs the same datagen seeds in one process (one worker, one torch thread) in
the kinematic mode (the default) and in the physics mode, and reports graphs/s
of each and their ratio (how much faster the kinematic mode makes data).
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from lsp_aig_mj.config import Scenario


def bench_datagen(scenario: Scenario, seeds: list[int]) -> dict:
    import torch

    from lsp_aig_mj.datagen import generate_seed

    torch.set_num_threads(1)
    figures: dict = {"env": scenario.environment.name, "seeds": seeds}
    for mode in ("kinematic", "physics"):
        sc = scenario.model_copy(
            update={"datagen": scenario.datagen.model_copy(update={"mode": mode})}
        )
        graphs, wall = 0, 0.0
        with tempfile.TemporaryDirectory() as tmp:
            for seed in seeds:
                t0 = time.perf_counter()
                graphs += generate_seed(sc, seed, Path(tmp))
                wall += time.perf_counter() - t0
        figures[mode] = {
            "graphs": graphs,
            "wall_s": round(wall, 2),
            "graphs_per_s_per_worker": graphs / wall,
            "s_per_trial": wall / len(seeds),
        }
    figures["kinematic_over_physics_trial_speed"] = (
        figures["physics"]["s_per_trial"] / figures["kinematic"]["s_per_trial"]
    )
    return figures
