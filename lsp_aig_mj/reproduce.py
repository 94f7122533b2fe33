"""``python -m lsp_aig_mj.reproduce ENV --profile {quick,paper}``, ENV one of
``jint, ring, parallel, parallel_blocked, all``.

The shipped recipe of a scenario, end to end, with the scenario file's seed ranges:
LSP datagen -> train LSP-GNN -> V_I datagen under that policy -> train V_I -> eval
of every planner on the evaluation seeds. :data:`RECIPES` names, per scenario, the
training configs that make its shipped models. Each step is the project's own
command (printed before it runs), so any step can be rerun by hand; every step
resumes, so a killed reproduction picks up where it stopped.
(``parallel_near_goal.yaml`` runs the models of ``parallel``'s recipe.)

Profiles: ``paper`` uses the scenario files' full seed ranges: 600 training maps for
J-Intersection, 200 for Ring-Office, 300 for Parallel-Hallway (the paper: 500) and 500
for ``parallel_blocked``; 100 evaluation maps (``parallel_blocked``: 250); the
scenario's V_I recipe (the first ``datagen.voi_maps`` training maps, every
``datagen.voi_every``-th replan) and the recipe's training configs. ``quick`` uses a
handful of seeds and a few hundred training steps, so it finishes in minutes (CI runs
it at its smallest: ``--train-seeds 2 --eval-seeds 1 --steps 20``). Everything goes
under ``OUT/<env>/<profile>/`` (default OUT ``logs/reproduce``); the shipped ``models/``
are never overwritten.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import yaml

from lsp_aig_mj.cli import OneLineParser, run_command
from lsp_aig_mj.config import ConfigError, Scenario, load_scenario

REPO = Path(__file__).resolve().parents[1]
"""Scenario and training files are read from the checkout (``scenarios/``)."""


@dataclass(frozen=True)
class Recipe:
    """A shipped scenario, the training configs of its two models, the planners to eval."""

    scenario: str
    lsp_config: str
    voi_config: str
    planners: str


RECIPES = {
    "jint": Recipe("scenarios/jint.yaml", "scenarios/train/jint_lsp.yaml",
                   "scenarios/train/jint_voi.yaml", "naive,lsp_gnn,lsp_aig"),
    "ring": Recipe("scenarios/ring.yaml", "scenarios/train/ring_lsp.yaml",
                   "scenarios/train/ring_voi.yaml", "naive,lsp_gnn,lsp_aig"),
    "parallel": Recipe("scenarios/parallel.yaml", "scenarios/train/parallel_lsp.yaml",
                       "scenarios/train/parallel_voi.yaml",
                       "naive,lsp_gnn,lsp_aig,map_seeker"),
    "parallel_blocked": Recipe("scenarios/parallel_blocked.yaml",
                               "scenarios/train/parallel_blocked_lsp.yaml",
                               "scenarios/train/parallel_blocked_voi.yaml",
                               "naive,lsp_gnn,lsp_aig,map_seeker"),
}
ENVIRONMENTS = tuple(RECIPES)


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


@dataclass(frozen=True)
class Seeds:
    """The seed ranges one reproduction uses (``A:B`` strings, as the commands take)."""

    train: str
    voi: str
    eval: str


def _seed_range(full: tuple[int, int], count: int | None) -> str:
    a, b = full
    return f"{a}:{b if count is None else min(b, a + count)}"


def plan_seeds(scenario: Scenario, profile: Profile) -> Seeds:
    """The profile's share of the scenario's training, V_I and evaluation seeds."""
    train = _seed_range(scenario.seeds.train, profile.train_seeds)
    voi_maps = [n for n in (profile.train_seeds, scenario.datagen.voi_maps) if n is not None]
    voi = _seed_range(scenario.seeds.train, min(voi_maps) if voi_maps else None)
    return Seeds(train, voi, _seed_range(scenario.seeds.eval, profile.eval_seeds))


class StepFailedError(RuntimeError):
    """A datagen/train/eval step exited non-zero (its own output says why)."""


def _step(name: str, argv: list[str], main) -> None:
    print(
        f"[reproduce] {name}: python -m lsp_aig_mj.{name.split()[0]} {' '.join(argv)}", flush=True
    )
    rc = main(argv)
    if rc not in (0, None):
        raise StepFailedError(f"{name} exited with {rc}")


def _train_config(config: str, data: Path, out: Path, steps: int | None, dest: Path) -> str:
    """The recipe's training config with this reproduction's data, output and steps."""
    cfg = yaml.safe_load((REPO / config).read_text())
    cfg.update({"data": str(data), "out": str(out)})
    if steps is not None:
        cfg["steps"] = steps
    dest.write_text(yaml.safe_dump(cfg, sort_keys=False))
    return str(dest)


def _datagen(kind: str, scenario_file: str, seeds: str, data: Path, base_argv: list[str]) -> None:
    """``kind``'s data on the maps ``seeds`` into ``data``."""
    from lsp_aig_mj.datagen.__main__ import main as datagen_main

    _step(f"datagen {kind}", [scenario_file, *base_argv, "--seeds", seeds, "--out", str(data)],
          datagen_main)


def _train(kind: str, config: str, root: Path, model: Path, steps: int | None) -> None:
    """Fit ``kind``'s network on ``root/data/<kind>`` unless ``model`` is already there."""
    from lsp_aig_mj import train

    cfg = _train_config(config, root / f"data/{kind}", model, steps, root / f"train_{kind}.yaml")
    if not model.exists():
        _step(f"train {kind}", [cfg, *([] if sys.stderr.isatty() else ["--no-progress"])],
              train.main)


def reproduce_env(
    env: str, profile_name: str, profile: Profile, out_root: Path, workers: int,
    backend: str = "process", address: str | None = None,
) -> dict:
    from lsp_aig_mj.eval.__main__ import main as eval_main

    recipe = RECIPES[env]
    scenario_file = str(REPO / recipe.scenario)
    scenario = load_scenario(scenario_file)
    root = out_root / env / profile_name
    root.mkdir(parents=True, exist_ok=True)
    seeds = plan_seeds(scenario, profile)
    lsp_model, voi_model = root / "models" / "lsp_gnn.pt", root / "models" / "voi.pt"
    # The steps' own progress bars show when a person watches (stderr is a terminal).
    w = ["--workers", str(workers), "--backend", backend,
         *(["--address", address] if address else []),
         *([] if sys.stderr.isatty() else ["--no-progress"])]
    t0, times = time.perf_counter(), {}

    def lap(name: str) -> None:
        times[name] = time.perf_counter() - t0 - sum(times.values())

    _datagen("lsp", scenario_file, seeds.train, root / "data/lsp", w)
    lap("datagen_lsp_s")
    _train("lsp", recipe.lsp_config, root, lsp_model, profile.lsp_steps)
    lap("train_lsp_s")
    _datagen("voi", scenario_file, seeds.voi, root / "data/voi",
             ["--labels", "voi", "--model", str(lsp_model), *w])
    lap("datagen_voi_s")
    _train("voi", recipe.voi_config, root, voi_model, profile.voi_steps)
    lap("train_voi_s")
    _step("eval", [scenario_file, "--planners", recipe.planners, "--seeds", seeds.eval,
                   "--out", str(root / "eval"), "--set", f"planner.models.lsp={lsp_model}",
                   "--set", f"planner.models.voi={voi_model}", "--set", "logging.enabled=false",
                   *w], eval_main)
    lap("eval_s")
    summary = _summary(env, profile_name, seeds, root, time.perf_counter() - t0, times)
    (root / "reproduce.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def _summary(env: str, profile_name: str, seeds: Seeds, root: Path, wall_s: float,
             times: dict[str, float]) -> dict:
    """What ``reproduce.json`` records: the seeds each step used and the step times."""
    return {
        "environment": env,
        "profile": profile_name,
        "train_seeds": seeds.train,
        "voi_seeds": seeds.voi,
        "eval_seeds": seeds.eval,
        "wall_time_s": round(wall_s, 1),
        "step_times_s": {k: round(v, 1) for k, v in times.items()},
        "table": str(root / "eval" / "table.md"),
    }


def _parse_args(argv: list[str] | None):
    p = OneLineParser(prog="python -m lsp_aig_mj.reproduce", description=__doc__)
    p.add_argument("env", choices=(*ENVIRONMENTS, "all"))
    p.add_argument("--profile", choices=tuple(PROFILES), default="quick")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--backend", choices=("process", "ray"), default="process",
                   help="datagen's and eval's engine (ray: one task per trial)")
    p.add_argument("--address", help="--backend ray: the cluster to join (default: a local one)")
    p.add_argument("--out", default="logs/reproduce")
    p.add_argument("--train-seeds", type=int, help="override the profile's number of maps")
    p.add_argument("--eval-seeds", type=int, help="override the profile's evaluation maps")
    p.add_argument("--steps", type=int, help="override the profile's training steps (both nets)")
    return p.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = _parse_args(argv)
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
            load_scenario(REPO / RECIPES[env].scenario)
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    for env in envs:
        try:
            s = reproduce_env(env, args.profile, profile, Path(args.out), args.workers,
                              args.backend, args.address)
        except StepFailedError as err:  # finished steps and trials are kept: a rerun resumes
            print(f"error: reproduce {env}: {err}; rerun the same command to resume",
                  file=sys.stderr)
            return 1
        print(f"[reproduce] {env} ({args.profile}): {s['wall_time_s']:.0f} s -> {s['table']}")
        print(Path(s["table"]).read_text())
    return 0


if __name__ == "__main__":
    sys.exit(run_command(main))
