"""V_I labels: one-step values on a hand-made corridor, accumulation, map room, datagen."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from lsp_aig_mj.datagen.__main__ import main as datagen_main
from lsp_aig_mj.grid import FREE, HALLWAY, OCCUPIED, RED, WALL, cell_to_xy
from lsp_aig_mj.learning.dataset import load_samples, read_manifest
from lsp_aig_mj.learning.labels import label_frontiers_and_regions
from lsp_aig_mj.learning.models import Architecture, SubgoalGNN, save_model
from lsp_aig_mj.learning.voi import (
    STEP_M,
    KnownGoalCost,
    ReplanRecord,
    VoiLabeller,
    integrate_voi,
    reveal_mask,
    step_end,
    vi_node_array,
)
from lsp_aig_mj.mapping import PartialMap
from lsp_aig_mj.planning.base import Plan, Planner
from lsp_aig_mj.worlds import Room, World

ROOT = Path(__file__).resolve().parents[1]
RES = 0.4
ROW = 15  # the robot and the goal stay on this row
GOAL_COL = 90


def corridor_world(map_room: bool = False) -> World:
    """A 10-cell-wide corridor (rows 10-19, cols 1-98) in solid wall; goal at col 90."""
    occ = np.ones((30, 100), bool)
    occ[10:20, 1:99] = False
    sem = np.where(occ, WALL, HALLWAY).astype(np.uint8)
    room = Room("map_room", 11, 5, 19, 16, RED) if map_room else None
    if room is not None:
        sem[room.row0 : room.row1, room.col0 : room.col1] = RED
    goal = tuple(cell_to_xy((ROW, GOAL_COL), RES))
    return World("corridor", 0, occ, sem, [room] if room else [], (20.2, 6.2), 0.0, goal,
                 RES, map_room=room)


def seen_middle(world: World, col0: int = 30, col1: int = 71) -> PartialMap:
    """The partial map after seeing columns ``col0 .. col1 - 1`` (all rows)."""
    pm = PartialMap(world.shape_cells, RES)
    pm.occupancy[:, col0:col1] = np.where(world.occupancy[:, col0:col1], OCCUPIED, FREE)
    pm.semantic[:, col0:col1] = world.semantic[:, col0:col1]
    return pm


class LeftFirst(Planner):
    """Stub policy: head along the robot's row toward the leftmost frontier's subgoal
    (straight to the goal when there is no frontier)."""

    def plan(self, partial_map, robot_xy_m, goal_xy_m) -> Plan:
        frontiers = self.tracked_frontiers(partial_map)
        robot = np.asarray(robot_xy_m, float)
        if not frontiers:
            return Plan(np.stack([robot, goal_xy_m]), np.asarray(goal_xy_m), None, True, 0.0)
        f = min(frontiers, key=lambda f: f.subgoal_xy_m[0])
        target = np.array([f.subgoal_xy_m[0], robot[1]])
        return Plan(np.stack([robot, target]), target, f.id, False, 0.0, frontiers)


def at(col: int) -> np.ndarray:
    return cell_to_xy((ROW, col), RES)


def test_step_end_walks_the_polyline() -> None:
    path = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 3.0]])
    end, length = step_end(path, 2.0)
    assert np.allclose(end, [1.0, 1.0]) and length == 2.0
    end, length = step_end(path[:2], 2.0)
    assert np.allclose(end, [1.0, 0.0]) and length == 1.0


def test_known_goal_cost_is_the_corridor_distance() -> None:
    world = corridor_world()
    cost = KnownGoalCost(world.occupancy, world.goal_xy_m, RES)
    assert cost.goal_distance_m(at(50)) == pytest.approx(40 * RES)
    assert np.isfinite(cost.goal_distance_m(cell_to_xy((0, 0), RES)))  # inside a wall
    # A 2 m step toward the goal from col 50: 2 + 35 cells.
    assert cost.step_cost_m(np.stack([at(50), at(60)])) == pytest.approx(2.0 + 35 * RES)


def test_revealing_the_dead_end_turns_the_first_step() -> None:
    """Left-first base step: 2 m away from the goal; with the dead end revealed the policy
    turns right: v_I = (2 + 45 cells) - (2 + 35 cells) = 4 m."""
    world = corridor_world()
    planner = LeftFirst(resolution_m=RES)
    labeller = VoiLabeller(world, planner)
    pm = seen_middle(world)
    plan = planner.plan(pm, at(50), world.goal_xy_m)
    left, right = sorted(plan.frontiers, key=lambda f: f.subgoal_xy_m[0])
    tracker_before = (planner.tracker._next_id, planner.tracker._prev_cells.copy())
    values = labeller.label_step(pm, at(50), plan)
    assert values == {left.id: pytest.approx(4.0)}  # the right frontier leads to the goal
    assert labeller.counterfactual_plans == 1
    ps = {lab.frontier_id: lab.prob_success for lab in labeller.steps[0].labels}
    assert ps == {left.id: 0.0, right.id: 1.0}
    # The counterfactual plan left the tracker as it was.
    assert planner.tracker._next_id == tracker_before[0]
    assert np.array_equal(planner.tracker._prev_cells, tracker_before[1])


def test_a_frontier_left_out_of_the_search_is_still_labelled() -> None:
    """The planner searched only the right frontier (``Q`` only there): the dead end on
    the left still gets its v_I, since knowing it still turns the step."""
    world = corridor_world()
    planner = LeftFirst(resolution_m=RES)
    pm = seen_middle(world)
    plan = planner.plan(pm, at(50), world.goal_xy_m)
    left, right = sorted(plan.frontiers, key=lambda f: f.subgoal_xy_m[0])
    plan.frontier_values = {right.id: {"P_S": 1.0, "Q": 30.0}}
    values = VoiLabeller(world, planner).label_step(pm, at(50), plan)
    assert values == {left.id: pytest.approx(4.0)}


def test_v_i_accumulates_along_the_trajectory() -> None:
    """Three labelled replans 2 m apart, each v_I = 4 m: V_I = 12, 8, 4 m."""
    world = corridor_world()
    planner = LeftFirst(resolution_m=RES)
    labeller = VoiLabeller(world, planner)
    pm = seen_middle(world)
    for col in (50, 45, 40):
        plan = planner.plan(pm, at(col), world.goal_xy_m)
        labeller.on_replan(0.0, pm, at(col), plan, planner)
    left = min(plan.frontiers, key=lambda f: f.subgoal_xy_m[0]).id
    steps = labeller.finish(end_travel_m=3 * STEP_M)
    assert [s.v_i_m[left] for s in steps] == pytest.approx([4.0, 4.0, 4.0])
    assert [s.vi_m[left] for s in steps] == pytest.approx([12.0, 8.0, 4.0])
    vi = vi_node_array(steps[0].graph, steps[0].vi_m)
    assert vi[steps[0].graph.subgoal_node[left]] == pytest.approx(12.0)
    assert np.count_nonzero(vi) == 1


def test_integrate_voi_by_hand() -> None:
    """Weights ds / STEP_M, held values, goal-known zeros, and ids that disappear."""
    records = [
        ReplanRecord(0.0, frozenset({1, 2}), {1: 4.0, 2: 1.0}),
        ReplanRecord(1.0, frozenset({1, 2}), None),  # not labelled: holds 4 and 1
        ReplanRecord(3.0, frozenset({1}), {1: 2.0}),  # id 2 is gone: it stops here
        ReplanRecord(4.0, frozenset({1, 3}), {}),  # goal in known space: 0
    ]
    out = integrate_voi(records, end_travel_m=6.0, step_m=2.0)
    assert out[3] == {1: 0.0, 3: 0.0}
    assert out[2] == pytest.approx({1: 1.0})
    assert out[1] == pytest.approx({1: 4.0 + 1.0, 2: 1.0})
    assert out[0] == pytest.approx({1: 2.0 + 5.0, 2: 0.5 + 1.0})


def test_a_region_holding_the_map_room_reveals_the_whole_map() -> None:
    world = corridor_world(map_room=True)
    pm = seen_middle(world)
    planner = LeftFirst(resolution_m=RES)
    plan = planner.plan(pm, at(50), world.goal_xy_m)
    labels, regions = label_frontiers_and_regions(
        world.occupancy, pm, plan.frontiers, at(50), world.goal_xy_m
    )
    room = world.map_room.mask(world.shape_cells)
    i_left = int(np.argmin([f.subgoal_xy_m[0] for f in plan.frontiers]))
    assert reveal_mask(regions, i_left, pm.occupancy, room).all()
    assert not reveal_mask(regions, 1 - i_left, pm.occupancy, room).all()
    assert not reveal_mask(regions, i_left, pm.occupancy, None).all()
    # The whole map known, the stub goes straight for the goal: the same 4 m.
    labeller = VoiLabeller(world, planner)
    ids = sorted(f.id for f in plan.frontiers)
    values = labeller.label_step(pm, at(50), plan)
    assert values == {plan.frontiers[i_left].id: pytest.approx(4.0)}
    # Ids survive the counterfactual (whose map had no frontier at all).
    assert sorted(f.id for f in planner.plan(pm, at(50), world.goal_xy_m).frontiers) == ids


@pytest.fixture(scope="module")
def tiny_model(tmp_path_factory) -> Path:
    """An untrained (seeded) LSP-GNN: any policy serves to exercise the pipeline."""
    torch.manual_seed(0)
    path = tmp_path_factory.mktemp("models") / "lsp_gnn.pt"
    save_model(SubgoalGNN(Architecture(kind="lsp")), path, {"environment": "jint"})
    return path


@pytest.mark.e2e
def test_datagen_voi_end_to_end(tiny_model, tmp_path) -> None:
    out = tmp_path / "voi"
    argv = [str(ROOT / "scenarios" / "jint.yaml"), "--labels", "voi", "--model", str(tiny_model),
            "--seeds", "0:1", "--out", str(out), "--no-progress",
            "--set", "datagen.max_sim_time_s=150"]
    assert datagen_main(argv) == 0
    manifest = read_manifest(out)
    assert manifest["labels"] == "voi" and manifest["model"]["sha256"]
    samples = [s for _, s in load_samples(out)]
    assert samples and all("vi" in s and s["vi"].shape == s["ps"].shape for s in samples)
    vi = torch.cat([s["vi"][s["subgoal_mask"] & (s["ps"] == 0)] for s in samples])
    assert bool((vi != 0).any())
    assert all(not s["vi"][~s["subgoal_mask"] | (s["ps"] == 1)].any() for s in samples)
    # LSP data and V_I data do not mix in one folder; voi needs a model.
    assert datagen_main([*argv[:1], "--seeds", "0:1", "--out", str(out)]) == 2
    assert datagen_main([*argv[:1], "--labels", "voi", "--seeds", "0:1"]) == 2
    # train fits a V_I network on them; its card keeps the base policy's graph recipe.
    from lsp_aig_mj import train
    from lsp_aig_mj.learning.models import load_model

    cfg, voi = tmp_path / "voi.yaml", tmp_path / "m" / "voi.pt"
    cfg.write_text(f"environment: jint\nkind: voi\ndata: {out}\nout: {voi}\nsteps: 3\n")
    assert train.main([str(cfg), "--no-progress"]) == 0
    _, card = load_model(voi, kind="voi")
    assert card["graph"] == manifest["graph"]
