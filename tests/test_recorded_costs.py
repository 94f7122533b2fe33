"""Behaviour is pinned: the shipped scenarios' trials cost what they cost when recorded.

``tests/data/recorded_costs.json`` holds ``run``'s cost (to 1e-6 m) of every shipped
scenario x planner on seeds 0-4, with physics and kinematically, and the commit that
recorded it (``tests/data/record_costs.py``). CI checks seed 0 of every kinematic pair;
``LSP_AIG_MJ_ALL_RECORDED=1`` checks every record (physics too: ~30 min on 2 cores).
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RECORDS = json.loads((ROOT / "tests" / "data" / "recorded_costs.json").read_text())["trials"]
ALL = os.environ.get("LSP_AIG_MJ_ALL_RECORDED") == "1"
CHECKED = [r for r in RECORDS if ALL or (r["mode"] == "kinematic" and r["seed"] == 0)]

sys.path.insert(0, str(ROOT / "tests" / "data"))
from record_costs import SCENARIOS, one_trial, planners_of  # noqa: E402

pytestmark = pytest.mark.e2e


@pytest.mark.parametrize("name", SCENARIOS)
def test_the_records_cover_every_shipped_scenario_and_planner(name):
    from lsp_aig_mj.config import load_scenario

    shipped = sorted(p.stem for p in (ROOT / "scenarios").glob("*.yaml"))
    assert sorted(SCENARIOS) == shipped
    if not any(r["scenario"] == name for r in RECORDS):
        pytest.skip(f"{name}: no recorded costs; record them with "
                    f"python tests/data/record_costs.py {name}")
    planners = planners_of(load_scenario(ROOT / "scenarios" / f"{name}.yaml"))
    recorded = {r["planner"] for r in RECORDS if r["scenario"] == name}
    for mode in ("kinematic", "physics"):  # a planner's records are whole, or absent
        seeds = {(r["planner"], r["seed"]) for r in RECORDS
                 if r["scenario"] == name and r["mode"] == mode}
        assert seeds == {(p, s) for p in planners if p in recorded for s in range(5)}, name
    missing = sorted(set(planners) - recorded)
    if missing:
        pytest.skip(f"{name}: no recorded costs for {', '.join(missing)}; record them with "
                    f"python tests/data/record_costs.py {name} --planners {','.join(missing)}")


IDS = [f"{r['scenario']}-{r['planner']}-{r['seed']}-{r['mode']}" for r in CHECKED]


@pytest.mark.parametrize("record", CHECKED, ids=IDS)
def test_trial_costs_what_it_cost_when_recorded(record):
    job = (record["scenario"], record["planner"], record["seed"], record["mode"])
    got = one_trial(job)
    assert got["termination"] == record["termination"]
    assert got["cost_m"] == pytest.approx(record["cost_m"], abs=1e-6)
