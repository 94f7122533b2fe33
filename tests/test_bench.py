"""``bench planner`` times trials in steady state: its warm-up loads every kernel a replan runs."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

_PROBE = r"""
import sys, tempfile
from numba.core.registry import CPUDispatcher
from lsp_aig_mj.bench.planner_bench import warm_up
warm_up()
def loaded():
    return {(name, key): len(obj.signatures) for name, mod in list(sys.modules.items())
            if name.startswith("lsp_aig_mj") for key, obj in vars(mod).items()
            if isinstance(obj, CPUDispatcher)}
before = loaded()
from lsp_aig_mj.config import load_scenario
from lsp_aig_mj.trial import TrialSpec
from lsp_aig_mj.trial.loop import setup, step
scenario = load_scenario("scenarios/jint.yaml", ["logging.enabled=false"])
state, mover = setup(TrialSpec(scenario, "lsp_aig", 0, tempfile.mkdtemp(), mode="kinematic"))
for tick in range(60):
    step(state, mover, tick)
assert state.replans > 3, state.replans
grew = sorted(f"{k[0]}.{k[1]}" for k, n in loaded().items() if n > before.get(k, 0))
print("compiled during the trial:", grew)
sys.exit(1 if grew else 0)
"""


def test_warm_up_leaves_no_kernel_to_compile_during_a_learned_trial() -> None:
    """After ``warm_up`` an LSP-AIG trial's replans (fields, graph, networks, search,
    path) compile nothing: no trial's clock pays for a kernel (or for importing torch)."""
    done = subprocess.run([sys.executable, "-c", _PROBE], cwd=ROOT, capture_output=True,
                          text=True, timeout=600, check=False)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
