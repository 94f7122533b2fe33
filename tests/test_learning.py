"""Data generation -> training -> the LSP-GNN planner, end to end on small runs."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from lsp_aig_mj import datagen, train
from lsp_aig_mj.datagen.__main__ import main as datagen_main
from lsp_aig_mj.learning.dataset import finished_seeds, load_samples, read_manifest, seed_file
from lsp_aig_mj.learning.models import Architecture, ModelFileError, SubgoalGNN, load_model
from lsp_aig_mj.trial import TrialObserver

ROOT = Path(__file__).resolve().parents[1]
JINT = ROOT / "scenarios" / "jint.yaml"


class OnPlan(TrialObserver):
    """Calls ``fn(time_s, partial_map, pose, plan)`` after each replan of a trial."""

    def __init__(self, fn) -> None:
        self.fn = fn

    def on_plan(self, state, time_s, pose, plan, replan_ms) -> None:
        self.fn(time_s, state.partial_map, pose, plan)


@pytest.fixture(scope="module")
def dataset(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("data") / "jint"
    rc = datagen_main([str(JINT), "--seeds", "0:2", "--out", str(out), "--no-progress"])
    assert rc == 0
    return out


@pytest.fixture(scope="module")
def model_file(dataset, tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("models")
    cfg = folder / "train.yaml"
    model = folder / "jint" / "lsp_gnn.pt"
    cfg.write_text(
        f"environment: jint\nkind: lsp\ndata: {dataset}\nout: {model}\nsteps: 40\n"
        "batch_size: 4\nval_fraction: 0.5\n"
    )
    assert train.main([str(cfg), "--no-progress"]) == 0
    return model


@pytest.mark.e2e
def test_datagen_writes_labelled_graphs(dataset) -> None:
    manifest = read_manifest(dataset)
    assert manifest["seeds"] == [0, 2] and manifest["finished_seeds"] == 2
    samples = load_samples(dataset)
    assert len(samples) == manifest["graphs"] > 10
    for _, s in samples:
        n = len(s["x"])
        assert s["x"].shape == (n, 7) and s["edge_attr"].shape[1] == 1
        assert int(s["edge_index"].max()) < n
        m = s["subgoal_mask"]
        assert m.any() and bool(s["x"][m, 5].eq(1).all())  # is_subgoal feature
        assert set(s["ps"][m].tolist()) <= {0.0, 1.0}
        assert bool((s["rs"] >= 0).all()) and bool((s["re"] >= 0).all())
    # Both outcomes occur: some frontiers lead to the goal, some do not.
    ps = torch.cat([s["ps"][s["subgoal_mask"]] for _, s in samples])
    assert 0 < float(ps.mean()) < 1


@pytest.mark.e2e
def test_datagen_resumes_without_redoing_seeds(dataset) -> None:
    before = {s: seed_file(dataset, s).stat().st_mtime_ns for s in finished_seeds(dataset)}
    assert datagen_main([str(JINT), "--seeds", "0:3", "--out", str(dataset), "--no-progress"]) == 0
    after = {s: seed_file(dataset, s).stat().st_mtime_ns for s in finished_seeds(dataset)}
    assert set(after) == {0, 1, 2}
    assert all(after[s] == before[s] for s in before)


@pytest.mark.e2e
def test_datagen_refuses_to_mix_graphs_built_another_way(dataset, capsys) -> None:
    args = [str(JINT), "--seeds", "0:3", "--out", str(dataset), "--no-progress"]
    assert datagen_main([*args, "--set", "datagen.graph.subgoal_class_radius_cells=0"]) == 2
    assert "other datagen.graph settings" in capsys.readouterr().err


@pytest.mark.e2e
def test_lsp_aig_refuses_a_voi_model_built_on_other_graphs(model_file, tmp_path) -> None:
    from lsp_aig_mj.learning.models import save_model
    from lsp_aig_mj.learning.planners import LspAigPlanner

    voi = tmp_path / "voi.pt"
    save_model(SubgoalGNN(Architecture(kind="voi")), voi, {"kind": "voi", "graph": {}})
    with pytest.raises(ModelFileError, match="build different graphs"):
        LspAigPlanner(str(model_file), str(voi))


def test_model_file_bytes_depend_on_the_weights_not_the_path(tmp_path) -> None:
    """The same weights saved under two names are the same bytes (one sha256 for eval)."""
    from lsp_aig_mj.learning.models import save_model

    torch.manual_seed(0)
    model = SubgoalGNN(Architecture(kind="voi"))
    a, b = tmp_path / "a.pt", tmp_path / "sub" / "voi_other_name.pt"
    save_model(model, a, {"kind": "voi"})
    save_model(model, b, {"kind": "voi"})
    assert a.read_bytes() == b.read_bytes()
    loaded, _ = load_model(b, kind="voi")
    for key, value in model.state_dict().items():
        assert torch.equal(loaded.state_dict()[key], value)


@pytest.mark.e2e
def test_offset_graphs_travel_from_datagen_to_the_planner(tmp_path) -> None:
    """``datagen.graph.goal_offset_features`` widens the node features to 9; train sizes
    the network from the data, and the planner builds 9-wide graphs from the card."""
    from lsp_aig_mj.planners import make_planner

    data = tmp_path / "data"
    args = [str(JINT), "--seeds", "0:1", "--out", str(data), "--no-progress"]
    assert datagen_main([*args, "--set", "datagen.graph.goal_offset_features=true"]) == 0
    samples = load_samples(data)
    assert samples and all(s["x"].shape[1] == 9 for _, s in samples)
    assert samples[0][1]["x"][-1, 7:].tolist() == [0.0, 0.0]  # the goal node's own offset
    cfg, model = tmp_path / "train.yaml", tmp_path / "m" / "lsp_gnn.pt"
    cfg.write_text(f"environment: jint\nkind: lsp\ndata: {data}\nout: {model}\nsteps: 5\n")
    assert train.main([str(cfg), "--no-progress"]) == 0
    _, card = load_model(model)
    assert card["architecture"]["in_features"] == 9
    assert card["graph"]["goal_offset_features"] is True
    planner = make_planner("lsp_gnn", model_path=str(model))
    assert planner.graph_params["goal_offset_features"] is True
    from lsp_aig_mj.mapping import PartialMap

    pmap = PartialMap((30, 60))
    pmap.occupancy[12:18, 5:40] = 0
    planner.reset()
    plan = planner.plan(pmap, np.array([8.0, 6.0]), np.array([20.0, 6.0]))
    assert plan.ok and planner.estimates
    # A card whose graph and network width disagree is refused by name.
    card["graph"]["goal_offset_features"] = False
    model.with_suffix(".json").write_text(json.dumps(card))
    with pytest.raises(ModelFileError, match="in_features is 9"):
        make_planner("lsp_gnn", model_path=str(model))


@pytest.mark.e2e
def test_datagen_killed_takes_its_workers_with_it(tmp_path) -> None:
    """SIGTERM to a pooled datagen ends its spawned workers too (none left computing)."""
    import os
    import signal
    import time

    proc = subprocess.Popen(
        [sys.executable, "-m", "lsp_aig_mj.datagen", str(JINT), "--seeds", "0:8",
         "--workers", "2", "--out", str(tmp_path / "d"), "--no-progress"],
        cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )

    def children() -> set[int]:
        out = subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True, text=True)
        return {int(v) for v in out.stdout.split()}

    deadline = time.monotonic() + 60
    while len(children()) < 2 and time.monotonic() < deadline:
        time.sleep(0.2)
    workers = children()
    assert len(workers) >= 2, "the pool did not start"
    time.sleep(2.0)  # let the workers get going
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=30) != 0
    deadline = time.monotonic() + 10
    while workers and time.monotonic() < deadline:
        workers = {w for w in workers if os.path.exists(f"/proc/{w}")}
        time.sleep(0.2)
    assert not workers, f"workers {workers} outlived the datagen process"


@pytest.mark.e2e
def test_datagen_is_deterministic(dataset, tmp_path) -> None:
    from lsp_aig_mj.config import load_scenario

    datagen.generate_seed(load_scenario(JINT), 1, tmp_path)  # same seed, fresh folder
    a = torch.load(seed_file(dataset, 1), weights_only=True)
    b = torch.load(seed_file(tmp_path, 1), weights_only=True)
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        assert torch.equal(x["x"], y["x"]) and torch.equal(x["ps"], y["ps"])


@pytest.mark.e2e
def test_datagen_cue_first_trials_see_the_cue_then_reach_the_goal(tmp_path) -> None:
    """With ``cue_first_prob: 1`` the datagen robot walks to the hidden cue before anything
    else: the partial map shows the cue's colour, and the trial still reaches the goal."""
    from lsp_aig_mj.config import load_scenario
    from lsp_aig_mj.grid import UNKNOWN
    from lsp_aig_mj.planning.mixed import MixedPlanner
    from lsp_aig_mj.trial import TrialSpec, run_trial
    from lsp_aig_mj.worlds import generate

    sc = datagen.datagen_scenario(load_scenario(JINT))
    world = generate("jint", 4)
    cue = world.cue_region.mask(world.shape_cells) & ~world.occupancy
    seen_at: list[float] = []

    def on_replan(t, pmap, pose, plan) -> None:
        if not seen_at and (pmap.occupancy[cue] != UNKNOWN).any():
            seen_at.append(t)

    def run(detour) -> dict:
        planner = MixedPlanner(
            world.occupancy, np.random.default_rng(0), 0.0, detour,
            inflation_m=sc.planning.inflation_m,
        )
        planner.use_known = True  # switch_prob 0: the known planner throughout
        spec = TrialSpec(sc, "datagen", 4, tmp_path / str(detour is None), mode="kinematic")
        return run_trial(spec, planner=planner, observers=[OnPlan(on_replan)])

    direct = run(None)
    assert direct["success"] and not seen_at  # the known planner never passes the cue
    with_cue = run(world.cell_centre_xy(world.cue_region.centre_rc))
    assert with_cue["success"] and seen_at
    assert with_cue["cost_m"] > direct["cost_m"] + 10.0  # the detour down the alcove and back


@pytest.mark.e2e
def test_train_writes_model_and_card(model_file, dataset) -> None:
    model, card = load_model(model_file, kind="lsp")
    assert card["data"]["graphs_train"] > 0 and card["data"]["graphs_val"] > 0
    assert card["seed"] == 0 and card["git_commit"]
    val = card["metrics"]["val"]
    assert 0 <= val["ps_accuracy"] <= 1 and val["rs_mae_m"] is not None
    assert val["choice_graphs"] >= 0
    # The graph recipe travels scenario -> manifest -> card (the planner builds the same).
    assert card["graph"] == read_manifest(dataset)["graph"]
    assert card["graph"] == {
        "subgoal_class_radius_cells": 12,
        "goal_offset_features": False,
    }
    assert card["architecture"] == {
        "kind": "lsp",
        "hidden": 32,
        "layers": 4,
        "heads": 2,
        "context": False,
        "in_features": 7,
    }
    assert card["metrics"]["device"] == "cpu"  # the default, and what tests use


def test_device_auto_picks_cuda_only_when_torch_sees_one(monkeypatch) -> None:
    from lsp_aig_mj.learning.training import resolve_device

    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    assert resolve_device("auto") == "cpu" and resolve_device("cpu") == "cpu"
    with pytest.raises(ValueError, match="--device cuda: torch sees no CUDA device"):
        resolve_device("cuda")
    monkeypatch.setattr(torch.cuda, "is_available", lambda: True)
    assert resolve_device("auto") == "cuda"


@pytest.mark.e2e
def test_train_on_cuda_without_a_gpu_is_one_line(dataset, tmp_path, capsys) -> None:
    if torch.cuda.is_available():
        pytest.skip("this machine has a GPU")
    cfg = tmp_path / "train.yaml"
    cfg.write_text(f"environment: jint\nkind: lsp\ndata: {dataset}\nout: {tmp_path / 'm.pt'}\n")
    assert train.main([str(cfg), "--device", "cuda", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--device cuda" in err[0]
    assert not (tmp_path / "m.pt").exists()


@pytest.mark.e2e
def test_a_model_saved_from_any_device_loads_on_the_cpu(model_file, monkeypatch) -> None:
    """The file holds CPU tensors whatever device trained it (save_model moves them), and
    load_model maps storages to the CPU: the round trip a GPU-trained model makes."""
    raw = torch.load(model_file, weights_only=True)  # no map_location: as stored
    assert {t.device.type for t in raw.values()} == {"cpu"}
    seen = []
    real = torch.load
    monkeypatch.setattr(torch, "load", lambda *a, **kw: seen.append(kw) or real(*a, **kw))
    model, _ = load_model(model_file, kind="lsp")
    assert seen and seen[0].get("map_location") == "cpu"
    assert {p.device.type for p in model.parameters()} == {"cpu"}


def test_choice_accuracy_counts_graphs_with_a_choice_by_hand() -> None:
    from lsp_aig_mj.learning.training import choice_accuracy

    # graph 0: the success has the top P_S (right); graph 1: a failure has it (wrong);
    # graph 2: all successes, no choice; graph 3: all failures, no choice.
    prob = np.array([0.9, 0.2, 0.4, 0.7, 0.5, 0.6, 0.1, 0.3])
    labels = np.array([1, 0, 1, 0, 1, 1, 0, 0])
    graph = np.array([0, 0, 1, 1, 2, 2, 3, 3])
    assert choice_accuracy(prob, labels, graph) == (2, 0.5)
    assert choice_accuracy(prob[4:], labels[4:], graph[4:]) == (0, None)


def test_voi_loss_l1_and_l2_by_hand() -> None:
    from torch_geometric.data import Data

    from lsp_aig_mj.learning.training import voi_loss

    # Only the two non-goal subgoals count; errors 10 m and 20 m in units of 10 m: 1, 2.
    batch = Data(
        subgoal_mask=torch.tensor([True, True, True, False]),
        ps=torch.tensor([0.0, 0.0, 1.0, 0.0]),
        vi=torch.tensor([0.0, 10.0, 0.0, 0.0]),
    )
    out = torch.tensor([[10.0], [30.0], [99.0], [99.0]])
    assert float(voi_loss(out, batch, "l1")) == pytest.approx(1.5)
    assert float(voi_loss(out, batch, "l2")) == pytest.approx(2.5)


def test_voi_metrics_baselines_by_hand() -> None:
    """V_I labels 0 and 10 m on the two non-goal subgoals: their own mean (5 m) misses by
    5 m (RMSE 5); a training mean of 2 m misses by 2 and 8 (RMSE sqrt(34))."""
    from torch_geometric.data import Data

    from lsp_aig_mj.learning.training import evaluate, vi_label_mean

    torch.manual_seed(0)
    model = SubgoalGNN(Architecture(kind="voi", layers=1))
    graph = Data(
        x=torch.rand(4, 7), edge_index=torch.tensor([[0, 1, 2, 3], [1, 0, 3, 2]]),
        edge_attr=torch.ones(4, 1), subgoal_mask=torch.tensor([True, True, True, False]),
        ps=torch.tensor([0.0, 0.0, 1.0, 0.0]), vi=torch.tensor([0.0, 10.0, 7.0, 0.0]),
    )
    assert vi_label_mean([graph]) == pytest.approx(5.0)
    metrics = evaluate(model, [graph], vi_train_mean_m=2.0)
    assert metrics["vi_mean_baseline_rmse_m"] == pytest.approx(5.0)
    assert metrics["vi_train_mean_rmse_m"] == pytest.approx(34**0.5)
    assert "vi_train_mean_rmse_m" not in evaluate(model, [graph])


def test_network_shapes_and_cost_heads() -> None:
    torch.manual_seed(0)
    net = SubgoalGNN(Architecture())
    x = torch.rand(5, 7)
    ei = torch.tensor([[0, 1, 1, 2, 3, 4], [1, 0, 2, 1, 4, 3]])
    out = net(x, ei, torch.rand(6, 1) * 5)
    assert out.shape == (5, 3)
    assert bool((out[:, 1:] >= 0).all())  # R_S, R_E are costs


def test_context_network_sees_the_whole_graph_and_batches_like_single_graphs() -> None:
    """With ``context`` a node's output depends on a node it has no path to (through the
    graph mean), and a batch of two graphs gives each graph's own outputs."""
    torch.manual_seed(0)
    net = SubgoalGNN(Architecture(context=True, layers=2)).eval()
    x = torch.rand(4, 7)
    ei = torch.tensor([[0, 1, 2, 3], [1, 0, 3, 2]])  # two components: {0, 1}, {2, 3}
    ea = torch.ones(4, 1)
    out = net(x, ei, ea)
    x2 = x.clone()
    x2[3] += 1.0
    assert not torch.allclose(net(x2, ei, ea)[0], out[0])  # node 0 sees node 3
    plain = SubgoalGNN(Architecture(layers=2)).eval()
    assert torch.allclose(plain(x2, ei, ea)[0], plain(x, ei, ea)[0])  # without context: no
    both = net(torch.cat([x, x2]), torch.cat([ei, ei + 4], 1), torch.cat([ea, ea]),
               torch.tensor([0] * 4 + [1] * 4))
    assert torch.allclose(both[:4], out, atol=1e-6)
    assert torch.allclose(both[4:], net(x2, ei, ea), atol=1e-6)


@pytest.mark.e2e
def test_corrupt_or_mismatched_model_is_refused(model_file, tmp_path) -> None:
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"not a model")
    (tmp_path / "bad.json").write_text(model_file.with_suffix(".json").read_text())
    with pytest.raises(ModelFileError, match="not a loadable"):
        load_model(bad)
    wrong = tmp_path / "wrong.pt"
    wrong.write_bytes(model_file.read_bytes())
    card = json.loads(model_file.with_suffix(".json").read_text())
    card["architecture"]["hidden"] = 16
    (tmp_path / "wrong.json").write_text(json.dumps(card))
    with pytest.raises(ModelFileError, match="do not match"):
        load_model(wrong)
    with pytest.raises(ModelFileError, match="expected 'voi'"):
        load_model(model_file, kind="voi")
    # The run command refuses it before any simulation, in one line.
    res = subprocess.run(
        [sys.executable, "-m", "lsp_aig_mj.run", str(JINT), "--planner", "lsp_gnn",
         "--set", f"planner.models.lsp={bad}", "--out", str(tmp_path / "out")],
        capture_output=True, text=True, timeout=120,
    )
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "planner.models.lsp" in lines[0] and "Traceback" not in res.stderr
    assert not (tmp_path / "out" / "jint").exists()


@pytest.mark.e2e
def test_lsp_gnn_reaches_the_goal_in_mujoco(model_file, tmp_path) -> None:
    from lsp_aig_mj import run

    args = ["--planner", "lsp_gnn", "--seed", "10001", "--set", f"planner.models.lsp={model_file}"]
    rc = run.main([str(JINT), *args, "--out", str(tmp_path), "--json"])
    summary = json.loads((tmp_path / "jint" / "lsp_gnn-seed10001" / "summary.json").read_text())
    assert rc == 0 and summary["success"]
    assert summary["models"]["lsp"]["sha256"] and summary["collisions"] == 0
    from lsp_aig_mj.logging import read_run

    log = read_run(tmp_path / "jint" / "lsp_gnn-seed10001" / "run.mcap")
    assert log.decisions and "P_S" in log.decisions[0].values and "Q" in log.decisions[0].values
    assert np.isfinite(log.decisions[0].values["Q"])


@pytest.mark.e2e
def test_lsp_gnn_falls_back_on_a_set_aside_frontier_when_no_other_is_reachable(
    model_file,
) -> None:
    """A frontier set aside after a recovery is avoided, but when every other frontier is
    cut off from the goal the planner takes it again instead of failing (a jint trial
    ended ``stuck`` that way: every replan failed once the only way on was set aside)."""
    from lsp_aig_mj.mapping import PartialMap
    from lsp_aig_mj.planners import make_planner

    pmap = PartialMap((30, 60))
    pmap.occupancy[12:18, 20:40] = 0  # observed corridor
    pmap.occupancy[11, 20:42] = pmap.occupancy[18, 20:42] = 1
    pmap.occupancy[11:19, 42] = 1  # the east end opens onto a closed pocket (cols 40-41)
    robot, goal = np.array([12.0, 6.0]), np.array([2.0, 6.0])  # goal far west, unknown
    planner = make_planner("lsp_gnn", model_path=str(model_file))
    planner.reset()
    first = planner.plan(pmap, robot, goal)
    west = first.chosen_frontier_id
    assert first.ok and first.target_xy_m[0] < robot[0]
    assert len(first.frontiers) == 2  # west (towards the goal) and the east pocket
    planner.set_aside([west])
    second = planner.plan(pmap, robot, goal)
    assert second.ok and second.chosen_frontier_id == west


@pytest.mark.e2e
def test_switch_margin_keeps_the_last_choice_until_another_is_clearly_better(model_file) -> None:
    from lsp_aig_mj.learning.planners import LspParams
    from lsp_aig_mj.mapping import PartialMap
    from lsp_aig_mj.planners import make_planner

    pmap = PartialMap((30, 60))
    pmap.occupancy[12:18, 20:40] = 0  # an observed corridor open at both ends
    pmap.occupancy[11, 20:40] = pmap.occupancy[18, 20:40] = 1
    robot, goal = np.array([12.0, 6.0]), np.array([12.0, 11.0])  # goal straight "up", unknown

    def run(margin: float, gaps: list[float]) -> list[int]:
        params = LspParams(switch_margin_m=margin)
        planner = make_planner("lsp_gnn", model_path=str(model_file), params=params)
        planner.reset()
        chosen = []
        for gap in gaps:  # gap > 0 favours the left frontier by `gap` metres of R_S

            def fake(partial_map, frontiers, goal_xy_m, robot_xy_m, planning_grid=None, gap=gap):
                left = min(frontiers, key=lambda f: f.subgoal_xy_m[0]).id
                return {f.id: {"P_S": 0.9, "R_S": 0.0 if f.id == left else gap, "R_E": 5.0}
                        for f in frontiers}

            planner.estimate = fake
            plan = planner.plan(pmap, robot, goal)
            chosen.append(plan.target_xy_m[0] < robot[0])  # True: went left
        return chosen

    gaps = [3.0, -1.0, -1.0, -12.0]  # left better, then right slightly, then right clearly
    assert run(0.0, gaps) == [True, False, False, False]  # no hysteresis: flips at once
    assert run(5.0, gaps) == [True, True, True, False]  # keeps left until right wins by > 5 m


@pytest.mark.e2e
def test_manifest_covers_a_dataset_grown_in_two_runs(dataset, tmp_path) -> None:
    grown = tmp_path / "jint"
    shutil.copytree(dataset, grown)
    for seed in finished_seeds(grown) - {0}:  # as if the first run had been 0:1
        seed_file(grown, seed).unlink()
    before = read_manifest(grown)["commands"]
    assert datagen_main([str(JINT), "--seeds", "1:2", "--out", str(grown), "--no-progress"]) == 0
    manifest = read_manifest(grown)
    assert manifest["seeds"] == [0, 2] and manifest["seeds_this_run"] == [1, 2]
    assert manifest["finished_seeds"] == 2 and manifest["graphs"] == len(load_samples(grown))
    assert manifest["commands"][: len(before)] == before and "--seeds 1:2" in manifest["command"]
    assert manifest["commands"][-1] == manifest["command"]


@pytest.mark.e2e
def test_datagen_naive_trials_walk_the_cut_half_to_its_end(tmp_path) -> None:
    """``naive_trial_prob: 1``: the naive planner alone drives, so on a Ring-Office map whose
    naive robot takes the cut half it stands at the cut, metres from the goal and 60 m
    or more from it by the known map; the switching robot of the default (the known
    planner turns it back within seconds) never gets there."""
    from lsp_aig_mj.config import load_scenario
    from lsp_aig_mj.learning.voi import KnownGoalCost
    from lsp_aig_mj.trial import StopRequest, TrialSpec, run_trial
    from lsp_aig_mj.worlds import generate

    world = generate("ring", 1)
    goal = np.asarray(world.goal_xy_m)
    cost = KnownGoalCost(world.occupancy, goal, world.resolution_m)

    def at_the_cut(naive_trial_prob: float) -> tuple[bool, dict]:
        sc = datagen.datagen_scenario(load_scenario(
            ROOT / "scenarios" / "ring.yaml", [f"datagen.naive_trial_prob={naive_trial_prob}"]
        ))
        planner = datagen.mixed_planner(sc, world, 1)
        near: list[float] = []
        stop = StopRequest()

        def on_replan(t, pmap, pose, plan) -> None:
            if np.hypot(*(pose.xy - goal)) < 12.0 and cost.goal_distance_m(pose.xy) > 60.0:
                near.append(t)
                stop.set()  # at the cut: what the test asks, and the trial need not go on

        spec = TrialSpec(sc, "datagen", 1, tmp_path / str(naive_trial_prob), mode="kinematic")
        summary = run_trial(spec, planner=planner, observers=[OnPlan(on_replan)], stop=stop)
        return bool(near), summary

    switching, summary = at_the_cut(0.0)
    assert summary["success"] and not switching
    naive, _ = at_the_cut(1.0)
    assert naive
