"""run's progress bar and the realtime pacer, on a stand-in trial state (no MuJoCo)."""

from __future__ import annotations

import io
import time
from types import SimpleNamespace

from lsp_aig_mj.trial.pacing import ProgressBar, RealtimePacer


def state_at(sim_s: float, cost_m: float = 0.0, replans: int = 0) -> SimpleNamespace:
    return SimpleNamespace(sim=SimpleNamespace(time_s=sim_s), cost_m=cost_m, replans=replans)


def test_the_bar_is_silent_when_stderr_is_not_a_terminal(monkeypatch):
    monkeypatch.setattr("sys.stderr", io.StringIO())  # pytest's capture: not a terminal
    bar = ProgressBar("naive seed 0")
    assert bar.bar.disable
    bar.on_tick(state_at(5.0), None, (0.0, 0.0))
    bar.close({})


def test_the_bar_counts_sim_seconds_cost_and_replans(monkeypatch):
    err = io.StringIO()
    monkeypatch.setattr("sys.stderr", err)
    bar = ProgressBar("lsp_aig seed 3", enabled=True)
    for t in (0.05, 0.5, 1.0, 2.5, 7.2):
        bar.on_tick(state_at(t, cost_m=t * 0.8, replans=int(t * 2)), None, (0.0, 0.0))
    assert bar.bar.n == 7  # whole sim seconds shown
    assert bar.bar.total is None  # no percentage of the time limit
    bar.bar.refresh()
    text = err.getvalue()
    assert "lsp_aig seed 3" in text and "sim s" in text and "cost_m=5.8" in text
    assert "%" not in text and "/" not in text.split("sim s")[0]
    assert "replans=14" in text
    bar.close({})


def test_the_pacer_keeps_sim_time_behind_wall_time():
    pacer = RealtimePacer()
    pacer.on_scan(state_at(0.0), 0.0, None, None)
    t0 = time.perf_counter()
    for k in range(1, 6):
        pacer.on_tick(state_at(0.05 * k), None, (0.0, 0.0))
    assert time.perf_counter() - t0 >= 0.25 - 1e-3
