"""``bench datagen``: labelled graphs per second per worker, per kind of labels and mode.

Runs the same datagen seeds, one worker with one torch thread, for each of
``labels``: ``lsp`` (P_S, R_S, R_E along a known/naive trial) in each of ``modes``
(kinematic, the default datagen mode, and physics) and ``voi`` (V_I along the
LSP-GNN policy of ``model``, always kinematic), and reports the graphs/s of each.
Every measurement runs in a fresh process on the package of a source tree;
``against`` names a second tree (a ``git worktree`` of another commit) timed back to
back with this one, seeds and settings alike, with the speed-up of this tree over it.
Imports and compiled kernels are loaded before the clock starts (once per worker in
a real run; ``kernel_load_s`` says how long the kernels took).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parents[2]
"""The source tree this package runs from."""

_RUNNER = r"""
import json, sys, tempfile, time
from pathlib import Path
import torch
torch.set_num_threads(1)
import lsp_aig_mj.learning.models  # torch_geometric: imported once per worker in a real run
t0 = time.perf_counter()
try:
    from lsp_aig_mj.warmup import load_kernels
    load_kernels()
except ImportError:  # an older checkout (--against): its own warm-ups, where it has them
    try:
        from lsp_aig_mj.planning.fields import load_kernels
        load_kernels()
    except ImportError:
        pass
    try:
        from lsp_aig_mj.learning.inference import load_kernel
        load_kernel()
    except ImportError:
        pass
load_s = time.perf_counter() - t0
from lsp_aig_mj.config import load_scenario
from lsp_aig_mj.datagen import generate_seed
a = json.loads(sys.argv[1])
sc = load_scenario(a["scenario"], a["overrides"])
sc = sc.model_copy(update={"datagen": sc.datagen.model_copy(update={"mode": a["mode"]})})
graphs, wall = 0, 0.0
with tempfile.TemporaryDirectory() as tmp:
    for seed in a["seeds"]:
        t0 = time.perf_counter()
        graphs += generate_seed(sc, seed, Path(tmp), a["labels"], a["model"], a["voi_every"])
        wall += time.perf_counter() - t0
print(json.dumps({"graphs": graphs, "wall_s": wall, "kernel_load_s": load_s}))
"""


def timed_datagen(tree: Path, job: dict) -> dict:
    """Graphs, wall seconds and graphs/s of ``job`` on the package of ``tree`` (a subprocess)."""
    env = {**os.environ, "PYTHONPATH": str(tree), "OMP_NUM_THREADS": "1"}
    done = subprocess.run([sys.executable, "-c", _RUNNER, json.dumps(job)], cwd=tree, env=env,
                          capture_output=True, text=True, check=False)
    if done.returncode != 0:
        tail = done.stderr.strip().splitlines()[-1:] or ["no output"]
        raise RuntimeError(f"bench datagen on {tree}: {tail[0]}")
    out = json.loads(done.stdout.strip().splitlines()[-1])
    out["graphs_per_s_per_worker"] = out["graphs"] / out["wall_s"]
    out["s_per_trial"] = out["wall_s"] / len(job["seeds"])
    return out


def bench_datagen(
    scenario_path: str,
    overrides: list[str],
    seeds: list[int],
    labels: list[str],
    modes: list[str],
    model: str | None = None,
    voi_every: int | None = None,
    against: Path | None = None,
) -> dict:
    """Figures per ``labels`` kind and mode (see the module docstring)."""
    from lsp_aig_mj.config import load_scenario

    sc = load_scenario(scenario_path, overrides)
    model = str(Path(model or sc.planner.models.get("lsp", "")).resolve())
    every = int(voi_every or sc.datagen.voi_every)
    figures: dict = {"env": sc.environment.name, "seeds": seeds, "load_avg_1m_before":
                     os.getloadavg()[0], "against": str(against) if against else None}
    for kind in labels:
        for mode in modes if kind == "lsp" else ["kinematic"]:
            job = {"scenario": str(Path(scenario_path).resolve()), "overrides": overrides,
                   "seeds": seeds, "labels": kind, "mode": mode,
                   "model": model if kind == "voi" else None, "voi_every": every}
            entry = {"this": timed_datagen(HERE, job)}
            if against is not None:
                entry["against"] = timed_datagen(Path(against).resolve(), job)
                entry["speedup"] = (entry["this"]["graphs_per_s_per_worker"]
                                    / entry["against"]["graphs_per_s_per_worker"])
            figures[f"{kind}_{mode}"] = entry
    figures["load_avg_1m_after"] = os.getloadavg()[0]
    return figures
