"""Parallel-Hallway results split by where the map room lies, or by the start's hallway.

``python experiments/map_room/split.py RESULTS.csv [--scenario scenarios/parallel.yaml]
[--by map_room_end|start_hallway]`` regenerates each seed's world from the scenario
(worlds are pure functions of the seed) and prints, per group, each planner's mean
cost and map-room entries, and its mean cost with and without entering the map room.

- ``map_room_end`` (default): the map room at the end of the top hallway nearer the
  start, or the farther one. The Map-seeker walks to the nearer end first, so this
  split shows where it gains.
- ``start_hallway``: the hallway the start lies in (bottom, middle, top). On
  ``parallel_near_goal.yaml`` this separates the start below the goal's hallway
  from the start above it.

See README.md beside this file for the question and the measured answer.
"""

from __future__ import annotations

import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

from lsp_aig_mj.cli import OneLineParser
from lsp_aig_mj.config import ConfigError, load_scenario
from lsp_aig_mj.eval.report import read_results_csv
from lsp_aig_mj.planning.map_seeker import map_room_candidates
from lsp_aig_mj.worlds import World, generate
from lsp_aig_mj.worlds.parallel import hallway_index

NEAR, FAR = "map room at the nearer end", "map room at the farther end"
HALLWAY_NAMES = ("start in the bottom hallway", "start in the middle hallway",
                 "start in the top hallway")


def map_room_at_nearer_end(world: World) -> bool:
    """Whether the map room is the top hallway's end room nearer the start (straight line)."""
    left, right = (np.asarray(p) for p in map_room_candidates(world))
    start = np.asarray(world.start_xy_m, float)[:2]
    nearer = "left" if np.hypot(*(start - left)) <= np.hypot(*(start - right)) else "right"
    return world.info["map_room_end"] == nearer


def start_hallway(world: World) -> str:
    """The name of the hallway holding the start (``HALLWAY_NAMES``, by increasing y)."""
    return HALLWAY_NAMES[hallway_index(world, world.start_rc[0])]


GROUPINGS = {
    "map_room_end": lambda world: NEAR if map_room_at_nearer_end(world) else FAR,
    "start_hallway": start_hallway,
}


def _mean_cost(trials: list[dict]) -> str:
    return f"{np.mean([float(r['cost_m']) for r in trials]):.1f}" if trials else "-"


def split_table(rows: list[dict], group_by_seed: dict[int, str]) -> str:
    """Markdown: per group, planner, trials, mean cost (m), map-room entries, and the
    mean cost of the trials that entered the map room and of those that did not."""
    groups: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for row in rows:
        if str(row.get("success")) == "True":
            groups[group_by_seed[int(row["seed"])], row["planner"]].append(row)
    lines = ["| group | planner | trials | mean cost (m) | entered the map room "
             "| mean cost, entered / not (m) |",
             "| --- | --- | ---: | ---: | ---: | ---: |"]
    planners = list(dict.fromkeys(row["planner"] for row in rows))
    for group in sorted(set(group_by_seed.values()), key=_group_order):
        for planner in planners:
            trials = groups.get((group, planner), [])
            if not trials:
                continue
            cost = _mean_cost(trials)
            entered = [r for r in trials if str(r.get("map_revealed")) == "True"]
            others = [r for r in trials if r not in entered]
            lines.append(
                f"| {group} | {planner} | {len(trials)} | {cost} | {len(entered)} "
                f"| {_mean_cost(entered)} / {_mean_cost(others)} |"
            )
    return "\n".join(lines) + "\n"


def _group_order(group: str) -> int:
    order = [NEAR, FAR, *HALLWAY_NAMES]
    return order.index(group) if group in order else len(order)


def main(argv: list[str] | None = None) -> int:
    p = OneLineParser(prog="experiments/map_room/split.py", description=__doc__)
    p.add_argument("results", help="an eval's results.csv")
    p.add_argument(
        "--scenario",
        default="scenarios/parallel.yaml",
        help="the scenario the trials ran (its environment makes the worlds)",
    )
    p.add_argument("--by", choices=sorted(GROUPINGS), default="map_room_end",
                   help="how to group the seeds (default: map_room_end)")
    args = p.parse_args(argv)
    try:
        scenario = load_scenario(args.scenario)
        if scenario.environment.name != "parallel":
            raise ConfigError(f"{args.scenario}: environment.name: expected parallel")
        rows = read_results_csv(args.results)
        if not rows or not {"planner", "seed", "cost_m"} <= set(rows[0]):
            raise ConfigError(f"{args.results}: no rows with planner, seed and cost_m")
        seeds = sorted({int(r["seed"]) for r in rows})
    except OSError as err:
        print(f"error: {args.results}: cannot read ({err.strerror})", file=sys.stderr)
        return 2
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    except ValueError:
        print(f"error: {args.results}: field seed: not an integer in every row", file=sys.stderr)
        return 2
    params = scenario.environment.params
    group_of = GROUPINGS[args.by]
    groups = {s: group_of(generate("parallel", s, **params)) for s in seeds}
    counts = ", ".join(f"{group}: {sum(g == group for g in groups.values())}"
                       for group in sorted(set(groups.values()), key=_group_order))
    print(f"{Path(args.results)}: {len(seeds)} seeds ({counts})")
    print(split_table(rows, groups), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
