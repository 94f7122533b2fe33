"""``python -m lsp_aig_mj.bench {sim} [--json]``: speed figures measured in one run."""

from __future__ import annotations

import argparse
import json
import sys

from lsp_aig_mj.config import ConfigError, load_scenario


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m lsp_aig_mj.bench", description=__doc__)
    sub = parser.add_subparsers(dest="what", required=True)
    p_sim = sub.add_parser("sim", help="physics + lidar + mapping loop against MuJoCo's own cost")
    p_sim.add_argument("--scenario", default="scenarios/parallel.yaml")
    p_sim.add_argument("--seed", type=int, default=0)
    p_sim.add_argument("--sim-seconds", type=float, default=20.0)
    p_sim.add_argument("--repeats", type=int, default=5)
    for p in (p_sim,):
        p.add_argument("--json", action="store_true", help="print the figures as JSON")
    args = parser.parse_args(argv)
    try:
        scenario = load_scenario(args.scenario)
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    if args.what == "sim":
        from lsp_aig_mj.bench.sim_bench import bench_sim

        figures = bench_sim(scenario, args.seed, args.sim_seconds, args.repeats)
    if args.json:
        print(json.dumps(figures))
    else:
        for key, value in figures.items():
            print(f"{key:>20}: {value:.4g}" if isinstance(value, float) else f"{key:>20}: {value}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
