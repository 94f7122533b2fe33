"""A learned planner's first decision on Parallel-Hallway maps whose map room is at the
top hallway's end nearer the start (where the Map-seeker gains: ``split.py`` here).

``python experiments/map_room/first_choice.py --seeds A:B [--scenario S] [--set KEY=VALUE]``
runs the scenario's planner (kinematic, no log) up to its first replan on each such
seed and prints the estimates of the frontier nearest the map room's end: P_S, R_E,
V_I, the ``(1 - P_S) V_I`` that V_I takes off its expected cost (the paper's Eq. 3),
its Q, the best Q of the search, and whether it was chosen; then the medians. Seeds
whose map room is at the farther end are skipped. See README.md beside this file.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path
from tempfile import TemporaryDirectory

import numpy as np
from split import map_room_at_nearer_end  # split.py beside this script

from lsp_aig_mj.cli import OneLineParser, parse_seed_range
from lsp_aig_mj.config import ConfigError, Scenario, load_scenario
from lsp_aig_mj.planning.map_seeker import map_room_candidates
from lsp_aig_mj.trial import TrialObserver, TrialSpec, run_trial
from lsp_aig_mj.worlds import generate


@dataclass(frozen=True)
class FirstChoice:
    """The first replan's view of the frontier nearest the map room's end."""

    seed: int
    start_to_map_room_m: float  # straight line
    prob_success: float
    r_e_m: float
    v_i_m: float
    q_m: float
    best_q_m: float
    chosen: bool

    @property
    def voi_credit_m(self) -> float:
        """What V_I takes off the frontier's expected cost: ``(1 - P_S) V_I`` (Eq. 3)."""
        return (1.0 - self.prob_success) * self.v_i_m


class _StopAtFirstReplanError(Exception):
    """Raised from the replan callback to end the trial there."""


def first_choice(scenario: Scenario, seed: int) -> FirstChoice | None:
    """The first decision on ``seed``, or ``None`` if its map room is at the farther end."""
    world = generate(scenario.environment.name, seed, **scenario.environment.params)
    if not map_room_at_nearer_end(world):
        return None
    left, right = map_room_candidates(world)
    room_xy = np.asarray(left if world.info["map_room_end"] == "left" else right)
    seen: list[FirstChoice] = []

    class FirstReplan(TrialObserver):
        def on_plan(self, state, time_s, pose, plan, replan_ms) -> None:
            values = plan.frontier_values
            searched = [f for f in plan.frontiers if "Q" in values.get(f.id, {})]
            if not searched:
                return  # no frontier search yet (goal in known space or no plan): wait
            toward = min(searched, key=lambda f: float(np.hypot(*(f.subgoal_xy_m - room_xy))))
            v = values[toward.id]
            seen.append(FirstChoice(
                seed, float(np.hypot(*(np.asarray(world.start_xy_m) - room_xy))), v["P_S"],
                v["R_E"], v.get("V_I", 0.0), v["Q"], min(values[f.id]["Q"] for f in searched),
                plan.chosen_frontier_id == toward.id,
            ))
            raise _StopAtFirstReplanError

    with TemporaryDirectory() as tmp:
        spec = TrialSpec(scenario, scenario.planner.name, seed, Path(tmp), mode="kinematic")
        try:
            run_trial(spec, observers=[FirstReplan()])
        except _StopAtFirstReplanError:
            pass
    return seen[0] if seen else None


def table(choices: list[FirstChoice]) -> str:
    """Markdown rows per seed, then a line of medians."""
    lines = ["| seed | start to map room (m) | P_S | R_E (m) | V_I (m) | (1 - P_S) V_I (m) "
             "| Q (m) | best Q (m) | chosen |",
             "| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |"]
    for c in choices:
        lines.append(f"| {c.seed} | {c.start_to_map_room_m:.1f} | {c.prob_success:.2f} | "
                     f"{c.r_e_m:.1f} | {c.v_i_m:.1f} | {c.voi_credit_m:.1f} | {c.q_m:.1f} | "
                     f"{c.best_q_m:.1f} | {'yes' if c.chosen else 'no'} |")
    if choices:
        med = {k: float(np.median([getattr(c, k) for c in choices]))
               for k in ("prob_success", "v_i_m", "voi_credit_m")}
        gap = float(np.median([c.q_m - c.best_q_m for c in choices]))
        chosen = sum(c.chosen for c in choices)
        lines.append(f"\nmedians over {len(choices)} maps: P_S {med['prob_success']:.2f}, V_I "
                     f"{med['v_i_m']:.1f} m, (1 - P_S) V_I {med['voi_credit_m']:.1f} m, Q above "
                     f"the best {gap:.1f} m; chosen on {chosen}")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = OneLineParser(prog="experiments/map_room/first_choice.py", description=__doc__)
    p.add_argument("--seeds", required=True, help="A:B, the half-open range of seeds")
    p.add_argument("--scenario", default="scenarios/parallel.yaml", help="a parallel scenario")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario field, e.g. planner.models.voi=FILE")
    args = p.parse_args(argv)
    try:
        seeds = parse_seed_range(args.seeds)
        scenario = load_scenario(args.scenario, overrides=[*args.overrides,
                                                           "logging.enabled=false"])
        if scenario.environment.name != "parallel":
            raise ConfigError(f"{args.scenario}: environment.name: expected parallel")
        if scenario.planner.name not in ("lsp_gnn", "lsp_aig"):
            raise ConfigError(f"{args.scenario}: planner.name: expected lsp_gnn or lsp_aig")
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    choices = [c for c in (first_choice(scenario, s) for s in seeds) if c is not None]
    print(table(choices), end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
