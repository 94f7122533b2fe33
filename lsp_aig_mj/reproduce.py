"""``python -m lsp_aig_mj.reproduce {jint,ring,parallel,all} --profile {quick,paper}``.

The paper's pipeline, one environment at a time, with the scenario files' seed
ranges: LSP datagen -> train LSP-GNN -> V_I datagen under that policy -> train
V_I -> eval of every planner on the evaluation seeds. Each step is the
project's own command (printed before it runs), so any step can be rerun by
hand; every step resumes, so a killed reproduction picks up where it stopped.

Profiles: ``paper`` uses the scenario files' full seed ranges: the paper's counts
where REFERENCE gives them (200 training maps for Ring-Office, 500 for
Parallel-Hallway; 100 / 100 / 250 evaluation maps; J-Intersection trains on
600), the scenario's V_I recipe (the first ``datagen.voi_maps``
training maps, every ``datagen.voi_every``-th replan) and the shipped training
configs. A scenario with ``datagen.extra_maps`` (Parallel-Hallway: near-goal starts)
gets that many more maps per training map, with its world parameters, in the same
data folders (:func:`extra_seed_ranges`). ``quick`` uses a handful of seeds and a
few hundred training steps, so it finishes in minutes (CI runs it at its smallest:
``--train-seeds 2 --eval-seeds 1 --steps 20``). Everything goes under ``OUT/<env>/<profile>/``
(default OUT ``logs/reproduce``); the shipped ``models/`` are never overwritten.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import yaml

from lsp_aig_mj.cli import OneLineParser
from lsp_aig_mj.config import ConfigError, load_scenario

ENVIRONMENTS = ("jint", "ring", "parallel")
REPO = Path(__file__).resolve().parents[1]
"""Scenario and training files are read from the checkout (``scenarios/``)."""
PLANNERS = {
    "jint": "naive,lsp_gnn,lsp_aig",
    "ring": "naive,lsp_gnn,lsp_aig",
    "parallel": "naive,lsp_gnn,lsp_aig,map_seeker",
}


@dataclass(frozen=True)
class Profile:
    train_seeds: int | None  # None: the scenario's whole training range
    eval_seeds: int | None
    lsp_steps: int | None  # None: the training config's own
    voi_steps: int | None


PROFILES = {
    "quick": Profile(train_seeds=6, eval_seeds=4, lsp_steps=300, voi_steps=200),
    "paper": Profile(train_seeds=None, eval_seeds=None, lsp_steps=None, voi_steps=None),
}


def _seed_range(full: tuple[int, int], count: int | None) -> str:
    a, b = full
    return f"{a}:{b if count is None else min(b, a + count)}"


def _span(seeds: str) -> range:
    a, b = (int(x) for x in seeds.split(":"))
    return range(a, b)


def extra_seed_ranges(main: range, voi: range, per_map: float) -> tuple[range, range]:
    """``datagen.extra_maps`` seeds: ``round(per_map * len(main))`` right after the main
    maps, and the first ``round(per_map * len(voi))`` of those for the V_I data."""
    n = round(per_map * len(main))
    extra = range(main.stop, main.stop + n)
    return extra, extra[: min(n, round(per_map * len(voi)))]


def _extra_argv(scenario, seeds: range) -> list[str]:
    """Datagen arguments for the extra maps (none if the scenario has none or ``seeds`` is
    empty): their seed range and one ``--set`` per world parameter."""
    extra = scenario.datagen.extra_maps
    if extra is None or len(seeds) == 0:
        return []
    sets = [a for k, v in extra.params.items() for a in ("--set", f"environment.params.{k}={v}")]
    return ["--seeds", f"{seeds.start}:{seeds.stop}", *sets]


class StepFailedError(RuntimeError):
    """A datagen/train/eval step exited non-zero (its own output says why)."""


def _step(name: str, argv: list[str], main) -> None:
    print(
        f"[reproduce] {name}: python -m lsp_aig_mj.{name.split()[0]} {' '.join(argv)}", flush=True
    )
    rc = main(argv)
    if rc not in (0, None):
        raise StepFailedError(f"{name} exited with {rc}")


def _train_config(env: str, kind: str, data: Path, out: Path, steps: int | None, dest: Path) -> str:
    cfg = yaml.safe_load((REPO / f"scenarios/train/{env}_{kind}.yaml").read_text())
    cfg.update({"data": str(data), "out": str(out)})
    if steps is not None:
        cfg["steps"] = steps
    dest.write_text(yaml.safe_dump(cfg, sort_keys=False))
    return str(dest)


def reproduce_env(
    env: str, profile_name: str, profile: Profile, out_root: Path, workers: int
) -> dict:
    from lsp_aig_mj import datagen, train
    from lsp_aig_mj.eval.__main__ import main as eval_main

    scenario_file = str(REPO / f"scenarios/{env}.yaml")
    scenario = load_scenario(scenario_file)
    root = out_root / env / profile_name
    root.mkdir(parents=True, exist_ok=True)
    train_seeds = _seed_range(scenario.seeds.train, profile.train_seeds)
    voi_maps = [n for n in (profile.train_seeds, scenario.datagen.voi_maps) if n is not None]
    voi_seeds = _seed_range(scenario.seeds.train, min(voi_maps) if voi_maps else None)
    eval_seeds = _seed_range(scenario.seeds.eval, profile.eval_seeds)
    lsp_model, voi_model = root / "models" / "lsp_gnn.pt", root / "models" / "voi.pt"
    t0 = time.perf_counter()
    times = {}
    w = ["--workers", str(workers), "--no-progress"]

    extra = scenario.datagen.extra_maps
    extra_lsp, extra_voi = extra_seed_ranges(
        _span(train_seeds), _span(voi_seeds), extra.per_map if extra else 0.0
    )
    _step("datagen lsp", [scenario_file, "--seeds", train_seeds, "--out", str(root / "data/lsp"),
                          *w], datagen.main)  # fmt: skip
    if more := _extra_argv(scenario, extra_lsp):
        _step("datagen lsp", [scenario_file, *more, "--out", str(root / "data/lsp"), *w],
              datagen.main)  # fmt: skip
    times["datagen_lsp_s"] = time.perf_counter() - t0
    cfg = _train_config(env, "lsp", root / "data/lsp", lsp_model, profile.lsp_steps,
                        root / "train_lsp.yaml")  # fmt: skip
    if not lsp_model.exists():
        _step("train lsp", [cfg, "--no-progress"], train.main)
    times["train_lsp_s"] = time.perf_counter() - t0 - sum(times.values())
    _step("datagen voi", [scenario_file, "--labels", "voi", "--model", str(lsp_model),
                          "--seeds", voi_seeds,
                          "--out", str(root / "data/voi"), *w], datagen.main)  # fmt: skip
    if more := _extra_argv(scenario, extra_voi):
        _step("datagen voi", [scenario_file, "--labels", "voi", "--model", str(lsp_model), *more,
                              "--out", str(root / "data/voi"), *w], datagen.main)  # fmt: skip
    times["datagen_voi_s"] = time.perf_counter() - t0 - sum(times.values())
    cfg = _train_config(env, "voi", root / "data/voi", voi_model, profile.voi_steps,
                        root / "train_voi.yaml")  # fmt: skip
    if not voi_model.exists():
        _step("train voi", [cfg, "--no-progress"], train.main)
    times["train_voi_s"] = time.perf_counter() - t0 - sum(times.values())
    _step("eval", [scenario_file, "--planners", PLANNERS[env], "--seeds", eval_seeds,
                   "--out", str(root / "eval"), "--set", f"planner.models.lsp={lsp_model}",
                   "--set", f"planner.models.voi={voi_model}", "--set", "logging.enabled=false",
                   *w], eval_main)  # fmt: skip
    times["eval_s"] = time.perf_counter() - t0 - sum(times.values())
    extra_summary = {
        "params": extra.params if extra else {},
        "lsp_seeds": [extra_lsp.start, extra_lsp.stop],
        "voi_seeds": [extra_voi.start, extra_voi.stop],
    }
    summary = {
        "environment": env,
        "profile": profile_name,
        "train_seeds": train_seeds,
        "voi_seeds": voi_seeds,
        "extra_maps": None if extra is None else extra_summary,
        "eval_seeds": eval_seeds,
        "wall_time_s": round(time.perf_counter() - t0, 1),
        "step_times_s": {k: round(v, 1) for k, v in times.items()},
        "table": str(root / "eval" / "table.md"),
    }
    (root / "reproduce.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def main(argv: list[str] | None = None) -> int:
    p = OneLineParser(prog="python -m lsp_aig_mj.reproduce", description=__doc__)
    p.add_argument("env", choices=(*ENVIRONMENTS, "all"))
    p.add_argument("--profile", choices=tuple(PROFILES), default="quick")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--out", default="logs/reproduce")
    p.add_argument("--train-seeds", type=int, help="override the profile's number of maps")
    p.add_argument("--eval-seeds", type=int, help="override the profile's evaluation maps")
    p.add_argument("--steps", type=int, help="override the profile's training steps (both nets)")
    args = p.parse_args(argv)
    for name in ("workers", "train_seeds", "eval_seeds", "steps"):
        value = getattr(args, name)
        if value is not None and value < 1:
            print(f"error: --{name.replace('_', '-')} {value}: must be >= 1", file=sys.stderr)
            return 2
    base = PROFILES[args.profile]
    profile = Profile(
        train_seeds=args.train_seeds or base.train_seeds,
        eval_seeds=args.eval_seeds or base.eval_seeds,
        lsp_steps=args.steps or base.lsp_steps,
        voi_steps=args.steps or base.voi_steps,
    )
    envs = ENVIRONMENTS if args.env == "all" else (args.env,)
    try:
        for env in envs:
            load_scenario(REPO / f"scenarios/{env}.yaml")
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    for env in envs:
        try:
            s = reproduce_env(env, args.profile, profile, Path(args.out), args.workers)
        except StepFailedError as err:  # finished steps and trials are kept: a rerun resumes
            print(f"error: reproduce {env}: {err}; rerun the same command to resume",
                  file=sys.stderr)  # fmt: skip
            return 1
        print(f"[reproduce] {env} ({args.profile}): {s['wall_time_s']:.0f} s -> {s['table']}")
        print(Path(s["table"]).read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
