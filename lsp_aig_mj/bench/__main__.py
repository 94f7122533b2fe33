"""``python -m lsp_aig_mj.bench {sim,planner,datagen,eval} [--json]``: speed figures
measured in one run."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path

from lsp_aig_mj.cli import OneLineParser, run_command
from lsp_aig_mj.config import ConfigError, Scenario, load_scenario

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
"""The checkout's shipped scenarios: the defaults, found from any working directory."""


def _seed_list(text: str) -> list[int]:
    return [int(s) for s in text.split(",")]


def build_parser() -> OneLineParser:
    parser = OneLineParser(prog="python -m lsp_aig_mj.bench", description=__doc__)
    sub = parser.add_subparsers(dest="what", required=True)
    p_sim = sub.add_parser("sim", help="physics + lidar + mapping loop against MuJoCo's own cost")
    p_sim.add_argument("--scenario", default=str(SCENARIOS / "parallel.yaml"))
    p_sim.add_argument("--seed", type=int, default=0)
    p_sim.add_argument("--sim-seconds", type=float, default=20.0)
    p_sim.add_argument("--repeats", type=int, default=5)
    p_sim.add_argument("--baseline", metavar="SCENARIO",
                       help="also time SCENARIO (no --set), in turn; give the ratios")
    p_plan = sub.add_parser("planner", help="replan latency and trial speed per planner")
    p_plan.add_argument("--scenario", default=str(SCENARIOS / "parallel.yaml"))
    p_plan.add_argument("--planners", default="naive")
    p_plan.add_argument("--seeds", default="0", help="comma-separated seeds")
    p_data = sub.add_parser("datagen", help="labelled graphs/s per worker, per labels and mode")
    p_data.add_argument("--scenario", default=str(SCENARIOS / "jint.yaml"))
    p_data.add_argument("--seeds", default="0,1", help="comma-separated seeds")
    p_data.add_argument("--labels", default="lsp", help="comma-separated: lsp, voi")
    p_data.add_argument("--modes", default="kinematic,physics",
                        help="comma-separated datagen modes for --labels lsp")
    p_data.add_argument("--model", help="LSP-GNN model for voi (default: the scenario's)")
    p_data.add_argument("--voi-every", type=int, help="default: the scenario's datagen.voi_every")
    p_data.add_argument("--against", metavar="DIR",
                        help="also time the source tree DIR (a git worktree), back to back")
    p_eval = sub.add_parser("eval", help="eval throughput: 1 vs 2 workers, Ray vs process pool")
    p_eval.add_argument("--scenario", default=str(SCENARIOS / "jint.yaml"))
    p_eval.add_argument("--planner", default="naive")
    p_eval.add_argument("--trials", type=int, default=8, help="trials per configuration")
    p_eval.add_argument("--sim-seconds", type=float, default=40.0, help="sim time per trial")
    for p in (p_sim, p_plan, p_data, p_eval):
        p.add_argument("--json", action="store_true", help="print the figures as JSON")
        p.add_argument("--set", dest="overrides", action="append", default=[], metavar="K=V")
    return parser


def _sim(scenario: Scenario, args: argparse.Namespace) -> dict:
    from lsp_aig_mj.bench.sim_bench import bench_sim, bench_sim_against

    if args.baseline:
        return bench_sim_against(scenario, load_scenario(args.baseline), args.seed,
                                 args.sim_seconds, args.repeats)
    return bench_sim(scenario, args.seed, args.sim_seconds, args.repeats)


def _planner(scenario: Scenario, args: argparse.Namespace) -> dict:
    from lsp_aig_mj.bench.planner_bench import bench_planner

    return bench_planner(scenario, args.planners.split(","), _seed_list(args.seeds))


def _datagen(scenario: Scenario, args: argparse.Namespace) -> dict:
    from pathlib import Path

    from lsp_aig_mj.bench.datagen_bench import bench_datagen

    return bench_datagen(args.scenario, args.overrides, _seed_list(args.seeds),
                         args.labels.split(","), args.modes.split(","), args.model,
                         args.voi_every, Path(args.against) if args.against else None)


def _eval(scenario: Scenario, args: argparse.Namespace) -> dict:
    from lsp_aig_mj.bench.eval_bench import bench_eval

    return bench_eval(scenario, args.planner, args.trials, args.sim_seconds)


BENCHES: dict[str, Callable[[Scenario, argparse.Namespace], dict]] = {
    "sim": _sim,
    "planner": _planner,
    "datagen": _datagen,
    "eval": _eval,
}
"""Per subcommand: the scenario and the parsed arguments -> its figures."""


def _text(value) -> str:
    """A figure as text: floats to 4 significant digits, a dict as ``key value, ...``."""
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, dict):
        return ", ".join(f"{k} {_text(v)}" for k, v in value.items())
    return str(value)


def print_figures(figures: dict, as_json: bool) -> None:
    """The figures as JSON, or one line each (a dict of figures as an indented block)."""
    if as_json:
        print(json.dumps(figures))
        return
    for key, value in figures.items():
        if isinstance(value, dict):
            print(f"{key:>28}:")
            for sub, v in value.items():
                print(f"{sub:>32}: {_text(v)}")
        else:
            print(f"{key:>28}: {_text(value)}")


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        scenario = load_scenario(args.scenario, args.overrides)
        if getattr(args, "baseline", None):
            load_scenario(args.baseline)
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print_figures(BENCHES[args.what](scenario, args), args.json)
    return 0


if __name__ == "__main__":
    sys.exit(run_command(main))
