"""The one-command reproduction at its smallest: datagen -> train -> V_I -> eval."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from lsp_aig_mj import reproduce


@pytest.mark.e2e
def test_quick_reproduction_end_to_end(tmp_path) -> None:
    argv = ["jint", "--profile", "quick", "--workers", "1", "--out", str(tmp_path),
            "--train-seeds", "2", "--eval-seeds", "1", "--steps", "20"]
    assert reproduce.main(argv) == 0
    root = tmp_path / "jint" / "quick"
    summary = json.loads((root / "reproduce.json").read_text())
    assert summary["train_seeds"] == "0:2" and summary["eval_seeds"] == "10000:10001"
    assert summary["voi_seeds"] == "0:2"  # the profile's count caps the scenario's voi_maps
    for name in ("lsp_gnn", "voi"):
        card = json.loads((root / "models" / f"{name}.json").read_text())
        assert card["data"]["graphs_train"] > 0
    table = Path(summary["table"]).read_text()
    for planner in ("naive", "lsp_gnn", "lsp_aig"):
        assert planner in table
    rows = (root / "eval" / "results.csv").read_text().splitlines()
    assert len(rows) == 1 + 3  # header + one seed x three planners


@pytest.mark.e2e
def test_bad_arguments_exit_2(capsys) -> None:
    assert reproduce.main(["jint", "--workers", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--workers" in err[0]


@pytest.mark.e2e
def test_a_failed_step_ends_with_one_line_and_exit_1(tmp_path, monkeypatch, capsys) -> None:
    """A step that exits non-zero (a killed eval, say) stops the reproduction with one line
    saying which step and that a rerun resumes, not a traceback."""
    from lsp_aig_mj.datagen import __main__ as datagen_cli

    monkeypatch.setattr(datagen_cli, "main", lambda argv: 1)
    assert reproduce.main(["jint", "--out", str(tmp_path)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "datagen lsp exited with 1" in err[0] and "resume" in err[0]


@pytest.mark.e2e
def test_parallel_reproduction_follows_the_shipped_recipe(tmp_path, monkeypatch) -> None:
    """``reproduce parallel``: one LSP and one V_I datagen run of ``scenarios/parallel.yaml``
    (quick profile: maps 0:6 each, V_I under the model just trained), then the eval of all
    four planners on the scenario's first evaluation seeds. The steps are recorded, not run."""
    from lsp_aig_mj import train
    from lsp_aig_mj.datagen import __main__ as datagen_cli
    from lsp_aig_mj.eval import __main__ as eval_cli

    gens: list[list[str]] = []
    evals: list[list[str]] = []
    monkeypatch.setattr(datagen_cli, "main", lambda argv: gens.append(argv) or 0)
    monkeypatch.setattr(eval_cli, "main", lambda argv: evals.append(argv) or 0)
    monkeypatch.setattr(train, "main", lambda argv: 0)
    summary = reproduce.reproduce_env(
        "parallel", "quick", reproduce.PROFILES["quick"], tmp_path, workers=1
    )
    assert all(c[0].endswith("scenarios/parallel.yaml") for c in gens + evals)
    steps = [(c[c.index("--seeds") + 1], "--labels" in c, c[c.index("--out") + 1]) for c in gens]
    assert [(seeds, voi) for seeds, voi, _ in steps] == [("0:6", False), ("0:6", True)]
    assert steps[0][2].endswith("data/lsp") and steps[1][2].endswith("data/voi")
    assert gens[1][gens[1].index("--model") + 1].endswith("models/lsp_gnn.pt")
    (ev,) = evals
    assert ev[ev.index("--planners") + 1] == "naive,lsp_gnn,lsp_aig,map_seeker"
    assert ev[ev.index("--seeds") + 1] == "10000:10004"
    assert summary["train_seeds"] == summary["voi_seeds"] == "0:6"


@pytest.mark.e2e
def test_backend_ray_reaches_datagen_and_eval(tmp_path, monkeypatch) -> None:
    """``reproduce --backend ray --address A`` hands the engine to every datagen and eval
    step (the steps are recorded, not run)."""
    from lsp_aig_mj import train
    from lsp_aig_mj.datagen import __main__ as datagen_cli
    from lsp_aig_mj.eval import __main__ as eval_cli

    calls: list[list[str]] = []
    monkeypatch.setattr(datagen_cli, "main", lambda argv: calls.append(argv) or 0)
    monkeypatch.setattr(eval_cli, "main", lambda argv: calls.append(argv) or 0)
    monkeypatch.setattr(train, "main", lambda argv: 0)
    reproduce.reproduce_env("jint", "quick", reproduce.PROFILES["quick"], tmp_path, workers=2,
                            backend="ray", address="10.0.0.1:6379")
    assert len(calls) == 3  # datagen lsp, datagen voi, eval
    for argv in calls:
        assert argv[argv.index("--backend") + 1] == "ray"
        assert argv[argv.index("--address") + 1] == "10.0.0.1:6379"
