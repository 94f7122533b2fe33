"""State that the planner owns: its kept fields, thinning runs and last graph are its
own objects; the replans' results never depend on them (warm or cold, one planner or
two in one process)."""

from __future__ import annotations

import numpy as np
import pytest

from lsp_aig_mj.config import load_scenario
from lsp_aig_mj.planning import planner_class
from lsp_aig_mj.trial import TrialObserver, TrialSpec
from lsp_aig_mj.trial.loop import setup, step


class Replans(TrialObserver):
    """Every replan's input: a copy of the partial map and the robot's position."""

    def __init__(self) -> None:
        self.inputs: list[tuple] = []

    def on_plan(self, state, time_s, pose, plan, replan_ms) -> None:
        self.inputs.append((state.partial_map.copy(), pose.xy.copy()))


@pytest.fixture(scope="module")
def trial_inputs(tmp_path_factory):
    """The scenario, world and replan inputs of the first simulated seconds of LSP-AIG on
    J-Intersection seed 1 (kinematic)."""
    scenario = load_scenario("scenarios/jint.yaml", ["logging.enabled=false"])
    spec = TrialSpec(scenario, "lsp_aig", 1, tmp_path_factory.mktemp("trial"), mode="kinematic")
    replans = Replans()
    state, mover = setup(spec, extra=[replans])
    for tick in range(400):
        if not step(state, mover, tick) or len(replans.inputs) >= 14:
            break
    assert len(replans.inputs) >= 8
    return scenario, state.world, replans.inputs


def _planner(scenario, world):
    planner = planner_class("lsp_aig").from_scenario(scenario, world)
    planner.reset()
    return planner


def _revealed(partial_map, world):
    """The map with a block of the known map around the goal revealed (as a V_I label's
    plan on a revealed map sees it: the same robot cell, a changed map)."""
    revealed = partial_map.copy()
    mask = np.zeros(world.shape_cells, dtype=bool)
    r, c = world.goal_rc
    mask[max(r - 12, 0) : r + 12, max(c - 12, 0) : c + 12] = True
    revealed.reveal(mask, world.occupancy, world.semantic)
    return revealed


def _replans(planner, world, inputs, cold: bool) -> list:
    """The planner's plans over ``inputs``, each followed by a plan from the same cell on a
    revealed map; ``cold``: its cache cleared before every plan."""
    plans = []
    for partial_map, robot_xy in inputs:
        for pmap in (partial_map, _revealed(partial_map, world)):
            if cold:
                planner.cache.clear()
            plans.append(planner.plan(pmap, robot_xy, world.goal_xy_m))
    return plans


def _same(a, b) -> None:
    assert np.array_equal(a.path_xy_m, b.path_xy_m)
    assert np.array_equal(a.target_xy_m, b.target_xy_m)
    assert a.cost_m == b.cost_m or (np.isnan(a.cost_m) and np.isnan(b.cost_m))
    assert (a.chosen_frontier_id, a.goal_in_known_space, a.reason) == (
        b.chosen_frontier_id, b.goal_in_known_space, b.reason,
    )  # fmt: skip
    assert a.frontier_values == b.frontier_values
    assert [f.id for f in a.frontiers] == [f.id for f in b.frontiers]


def test_replans_are_the_same_with_a_warm_cache_and_a_cold_one(trial_inputs):
    """The same replans through two planners, one keeping its cache and one clearing it
    before every plan: the same plans, costs and frontier values, bit for bit; and the
    warm one did keep (and reuse) fields, thinning runs and graphs."""
    scenario, world, inputs = trial_inputs
    warm, cold = _planner(scenario, world), _planner(scenario, world)
    warm_plans = _replans(warm, world, inputs, cold=False)
    cold_plans = _replans(cold, world, inputs, cold=True)
    assert sum(p.chosen_frontier_id is not None for p in warm_plans) >= 4
    for a, b in zip(warm_plans, cold_plans, strict=True):
        _same(a, b)
    kept = warm.cache
    assert len(kept.robot_fields) and len(kept.goal_fields)
    assert len(kept.graph.runs) and len(kept.graph.goal_fields) and kept.graph.last is not None


def test_two_planners_in_one_process_share_no_cache_state(trial_inputs):
    """Two planners own separate caches: planning with one leaves the other's empty, and
    interleaving them gives each the plans it makes alone."""
    scenario, world, inputs = trial_inputs
    a, b = _planner(scenario, world), _planner(scenario, world)
    parts = ("robot_fields", "goal_fields", "graph")
    for name in parts:
        assert getattr(a.cache, name) is not getattr(b.cache, name)
    assert a.cache.graph.runs is not b.cache.graph.runs
    assert a.cache.graph.goal_fields is not b.cache.graph.goal_fields
    alone = _replans(a, world, inputs[: len(inputs) // 2], cold=False)
    assert len(a.cache.goal_fields) and len(a.cache.graph.runs)
    assert not len(b.cache.goal_fields) and not len(b.cache.robot_fields)
    assert not len(b.cache.graph.runs) and b.cache.graph.last is None
    # The second half through b, interleaved with the first half again through a fresh c.
    c = _planner(scenario, world)
    later = inputs[len(inputs) // 2 :]
    b_alone = _replans(_planner(scenario, world), world, later, cold=False)
    for k, (pmap, xy) in enumerate(later):
        _same(b.plan(pmap, xy, world.goal_xy_m), b_alone[2 * k])
        _same(b.plan(_revealed(pmap, world), xy, world.goal_xy_m), b_alone[2 * k + 1])
        if k < len(alone) // 2:
            pm_a, xy_a = inputs[k]
            _same(c.plan(pm_a, xy_a, world.goal_xy_m), alone[2 * k])
            _same(c.plan(_revealed(pm_a, world), xy_a, world.goal_xy_m), alone[2 * k + 1])


def test_the_cache_is_dropped_on_reset(trial_inputs):
    scenario, world, inputs = trial_inputs
    planner = _planner(scenario, world)
    _replans(planner, world, inputs[:3], cold=False)
    assert len(planner.cache.goal_fields)
    planner.reset()
    assert not len(planner.cache.goal_fields) and planner.cache.graph.last is None
    assert not len(planner.cache.graph.runs) and not len(planner.cache.robot_fields)
