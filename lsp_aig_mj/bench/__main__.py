"""``python -m lsp_aig_mj.bench {sim,planner,datagen,eval,cue,voi,ps} [--json]``: figures
measured in one run (speed; ``cue``: whether the base network reads the colour cue; ``voi``:
the V_I network against its labels on held-out maps; ``ps``: P_S calibration there)."""

from __future__ import annotations

import json
import sys

from lsp_aig_mj.cli import OneLineParser
from lsp_aig_mj.config import ConfigError, load_scenario


def main(argv: list[str] | None = None) -> int:
    parser = OneLineParser(prog="python -m lsp_aig_mj.bench", description=__doc__)
    sub = parser.add_subparsers(dest="what", required=True)
    p_sim = sub.add_parser("sim", help="physics + lidar + mapping loop against MuJoCo's own cost")
    p_sim.add_argument("--scenario", default="scenarios/parallel.yaml")
    p_sim.add_argument("--seed", type=int, default=0)
    p_sim.add_argument("--sim-seconds", type=float, default=20.0)
    p_sim.add_argument("--repeats", type=int, default=5)
    p_plan = sub.add_parser("planner", help="replan latency and trial speed per planner")
    p_plan.add_argument("--scenario", default="scenarios/parallel.yaml")
    p_plan.add_argument("--planners", default="naive")
    p_plan.add_argument("--seeds", default="0", help="comma-separated seeds")
    p_data = sub.add_parser("datagen", help="labelled graphs/s, kinematic vs physics mode")
    p_data.add_argument("--scenario", default="scenarios/jint.yaml")
    p_data.add_argument("--seeds", default="0,1", help="comma-separated seeds")
    p_eval = sub.add_parser("eval", help="eval throughput: 1 vs 2 workers, Ray vs process pool")
    p_eval.add_argument("--scenario", default="scenarios/jint.yaml")
    p_eval.add_argument("--planner", default="naive")
    p_eval.add_argument("--trials", type=int, default=8, help="trials per configuration")
    p_eval.add_argument("--sim-seconds", type=float, default=40.0, help="sim time per trial")
    p_cue = sub.add_parser("cue", help="P_S of the goal-coloured branch with the cue seen or not")
    p_cue.add_argument("--scenario", default="scenarios/jint.yaml")
    p_cue.add_argument("--model", default=None, help="LSP-GNN model (default: the scenario's)")
    p_cue.add_argument("--seeds", default="10000:10012", help="A:B")
    p_voi = sub.add_parser("voi", help="V_I predictions against labels on held-out maps")
    p_voi.add_argument("--scenario", default="scenarios/parallel.yaml")
    p_voi.add_argument("--model", default=None, help="V_I model (default: the scenario's)")
    p_voi.add_argument("--data", required=True, help="a V_I datagen folder")
    p_voi.add_argument("--seeds", default=None, help="A:B (default: the model's val maps)")
    p_ps = sub.add_parser("ps", help="P_S calibration of an LSP network on held-out maps")
    p_ps.add_argument("--scenario", default="scenarios/parallel.yaml")
    p_ps.add_argument("--model", default=None, help="LSP model (default: the scenario's)")
    p_ps.add_argument("--data", required=True, help="a datagen folder (LSP or V_I labels)")
    p_ps.add_argument("--seeds", default=None, help="A:B (default: the model's val maps)")
    for p in (p_sim, p_plan, p_data, p_eval, p_cue, p_voi, p_ps):
        p.add_argument("--json", action="store_true", help="print the figures as JSON")
        p.add_argument("--set", dest="overrides", action="append", default=[], metavar="K=V")
    args = parser.parse_args(argv)
    try:
        scenario = load_scenario(args.scenario, args.overrides)
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    if args.what == "sim":
        from lsp_aig_mj.bench.sim_bench import bench_sim

        figures = bench_sim(scenario, args.seed, args.sim_seconds, args.repeats)
    elif args.what == "planner":
        from lsp_aig_mj.bench.planner_bench import bench_planner

        seeds = [int(s) for s in args.seeds.split(",")]
        figures = bench_planner(scenario, args.planners.split(","), seeds)
    elif args.what == "eval":
        from lsp_aig_mj.bench.eval_bench import bench_eval

        figures = bench_eval(scenario, args.planner, args.trials, args.sim_seconds)
    elif args.what == "datagen":
        from lsp_aig_mj.bench.datagen_bench import bench_datagen

        figures = bench_datagen(scenario, [int(s) for s in args.seeds.split(",")])
    elif args.what == "cue":
        from lsp_aig_mj.bench.cue_bench import bench_cue
        from lsp_aig_mj.datagen import parse_seed_range

        try:
            seeds = list(parse_seed_range(args.seeds))
            model = args.model or scenario.planner.models["lsp"]
        except (ConfigError, KeyError) as err:
            print(f"error: {args.scenario}: planner.models.lsp or --seeds: {err}", file=sys.stderr)
            return 2
        if scenario.environment.name not in ("jint", "ring"):
            print(f"error: {args.scenario}: environment.name: no colour cue", file=sys.stderr)
            return 2
        figures = bench_cue(scenario, model, seeds)
    elif args.what in ("voi", "ps"):  # a network against its labels on a datagen folder
        from lsp_aig_mj.bench.ps_bench import bench_ps
        from lsp_aig_mj.bench.voi_bench import bench_voi
        from lsp_aig_mj.datagen import parse_seed_range

        kind = "voi" if args.what == "voi" else "lsp"
        try:
            seeds = list(parse_seed_range(args.seeds)) if args.seeds else None
            model = args.model or scenario.planner.models[kind]
        except (ConfigError, KeyError) as err:
            print(f"error: {args.scenario}: planner.models.{kind} or --seeds: {err}",
                  file=sys.stderr)  # fmt: skip
            return 2
        try:
            if args.what == "voi":
                figures = bench_voi(scenario, model, args.data, seeds)
            else:
                figures = bench_ps(model, args.data, seeds)
        except (OSError, ValueError) as err:
            print(f"error: {err}", file=sys.stderr)
            return 2
    if args.json:
        print(json.dumps(figures))
    else:
        for key, value in figures.items():
            print(f"{key:>28}: {value:.4g}" if isinstance(value, float) else f"{key:>28}: {value}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
