"""``bench planner``: replan latency and whole-trial speed, from real trials.

Runs whole trials (physics, lidar, mapping, planning, control; logging off, so
the figures are the planner's and the loop's) and reports, per planner, the
replan latency p50/p95 over every replan of every trial and the trial ``rtf``
(simulated seconds per wall second), plus the exact LSP search time for 8
and 12 frontiers. Learned planners take their models from the scenario
(``--set planner.models.lsp=...``).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from lsp_aig_mj.config import Scenario
from lsp_aig_mj.trial import TrialSpec, run_trial


def bench_planner(scenario: Scenario, planners: list[str], seeds: list[int]) -> dict:
    scenario = scenario.model_copy(
        update={
            "logging": scenario.logging.model_copy(update={"enabled": False}),
            "render": scenario.render.model_copy(update={"enabled": False}),
        }
    )
    figures: dict = {"env": scenario.environment.name, "seeds": seeds}
    with tempfile.TemporaryDirectory() as tmp:
        for planner in planners:
            p50, p95, sim_s, wall_s, ok = [], [], 0.0, 0.0, 0
            for seed in seeds:
                out = Path(tmp) / f"{planner}-{seed}"
                summary = run_trial(TrialSpec(scenario, planner, seed, out))
                p50.append(summary["replan_ms_p50"])
                p95.append(summary["replan_ms_p95"])
                sim_s += summary["sim_time_s"]
                wall_s += summary["wall_time_s"]
                ok += bool(summary["success"])
            figures[planner] = {
                "replan_ms_p50": sorted(p50)[len(p50) // 2],
                "replan_ms_p95": max(p95),
                "trial_rtf": sim_s / wall_s,
                "success": ok / len(seeds),
            }
    from lsp_aig_mj.planning.lsp_search import search_timing_ms

    figures["search_ms_8"] = search_timing_ms(8)
    figures["search_ms_12"] = search_timing_ms(12)
    return figures
