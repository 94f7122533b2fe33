"""datagen over Ray makes the same graph files as the process pool, and a seed whose
trial crashes is recorded, not fatal, and retried by the next run."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
import torch

from lsp_aig_mj import datagen
from lsp_aig_mj.datagen import batch
from lsp_aig_mj.datagen.__main__ import main as datagen_main
from lsp_aig_mj.learning.dataset import seed_file
from lsp_aig_mj.workers import THREAD_VARS

ROOT = Path(__file__).resolve().parents[1]
JINT = ROOT / "scenarios" / "jint.yaml"
SHORT = ["--set", "datagen.max_sim_time_s=15", "--no-progress"]

pytestmark = pytest.mark.e2e


def samples_equal(a: Path, b: Path) -> bool:
    x, y = torch.load(a, weights_only=True), torch.load(b, weights_only=True)
    if len(x) != len(y):
        return False
    pairs = zip(x, y, strict=True)
    return all(s.keys() == t.keys() and all(torch.equal(s[k], t[k]) for k in s) for s, t in pairs)


def test_ray_and_the_process_pool_make_identical_graph_files(tmp_path):
    pytest.importorskip("ray")
    pool, ray_out = tmp_path / "pool", tmp_path / "ray"
    assert datagen_main([str(JINT), "--seeds", "3:5", "--workers", "2", "--out", str(pool),
                         *SHORT]) == 0
    assert datagen_main([str(JINT), "--seeds", "3:5", "--workers", "2", "--backend", "ray",
                         "--out", str(ray_out), *SHORT]) == 0
    for seed in (3, 4):
        assert samples_equal(seed_file(pool, seed), seed_file(ray_out, seed)), seed
    manifest = json.loads((ray_out / "manifest.json").read_text())
    assert manifest["backend"] == "ray" and manifest["crashed_seeds"] == []
    assert manifest["graphs"] == json.loads((pool / "manifest.json").read_text())["graphs"]


def test_a_crashing_seed_is_recorded_and_retried(tmp_path, monkeypatch):
    real = datagen.generate_seed

    def flaky(scenario, seed, *args):
        if seed == 6:
            raise RuntimeError("boom")
        return real(scenario, seed, *args)

    monkeypatch.setattr(batch, "generate_seed", flaky)  # what the workers call
    out = tmp_path / "data"
    assert datagen_main([str(JINT), "--seeds", "5:7", "--out", str(out), *SHORT]) == 1
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["crashed_seeds"] == [6] and manifest["finished_seeds"] == 1
    assert "RuntimeError: boom" in datagen.crash_file(out, 6).read_text()
    assert not seed_file(out, 6).exists()

    monkeypatch.setattr(batch, "generate_seed", real)  # the next run retries only seed 6
    assert datagen_main([str(JINT), "--seeds", "5:7", "--out", str(out), *SHORT]) == 0
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["crashed_seeds"] == [] and manifest["finished_seeds"] == 2
    assert not datagen.crash_file(out, 6).exists()


def test_ray_only_options_need_the_ray_backend(tmp_path, capsys):
    rc = datagen_main([str(JINT), "--seeds", "0:1", "--address", "auto", "--out", str(tmp_path)])
    assert rc == 2 and "--address: only with --backend ray" in capsys.readouterr().err


def test_pool_workers_inherit_one_thread_per_library(monkeypatch):
    """A spawned worker loads numpy's OpenBLAS before its initializer runs, so the pool
    must start with the one-thread variables already set (two BLAS threads in each of
    two workers on two cores made V_I labelling 2-3x slower), and restore them after."""
    for var in THREAD_VARS:
        monkeypatch.setenv(var, "4")
    seen = []
    spawn = batch.mp.get_context("spawn")

    class Recording:
        def Pool(self, *args, **kwargs):  # noqa: N802 (multiprocessing's name)
            seen.append({var: os.environ.get(var) for var in THREAD_VARS})
            return spawn.Pool(*args, **kwargs)

    monkeypatch.setattr(batch.mp, "get_context", lambda method: Recording())
    assert list(batch._results([], 2, "process", None)) == []
    assert seen == [dict.fromkeys(THREAD_VARS, "1")]
    assert all(os.environ[var] == "4" for var in THREAD_VARS)
