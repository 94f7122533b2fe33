"""One trial: (scenario, planner, seed) -> summary + run.mcap, in simulation time.

Rates (scenario ``rates``): physics at ``physics_dt_s``; the controller runs
every control tick (``control_hz``); the lidar every ``ticks_per_scan`` ticks;
the planner at ``replan_hz`` and on events (map revealed, path blocked, no
plan, a recovery finished). The trial ends when the robot is within
``goal_tolerance_m`` of the goal, at ``max_sim_time_s``, when recoveries give
up, or when interrupted (SIGINT/SIGTERM set :data:`STOP`).
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from lsp_aig_mj import __version__
from lsp_aig_mj.config import LEARNED_PLANNERS, Scenario
from lsp_aig_mj.control import (
    PurePursuitConfig,
    RecoveryConfig,
    RegulatedPurePursuit,
    Supervisor,
    resample_path,
)
from lsp_aig_mj.grid import OCCUPIED, in_bounds, xy_to_cell
from lsp_aig_mj.mapping import PartialMap
from lsp_aig_mj.planning import Plan, make_planner
from lsp_aig_mj.sim import Pose2D, Sim
from lsp_aig_mj.sim.events import CueMilestones, RegionWatcher
from lsp_aig_mj.trial_log import TrialLog
from lsp_aig_mj.worlds import World, generate

STOP = threading.Event()
"""Set by the signal handlers of ``run``/``eval``: the trial ends as ``interrupted``."""


@dataclass
class TrialSpec:
    """What to run. ``mode="kinematic"`` moves the robot along its plan without
    dynamics (same MuJoCo lidar and mapping; data generation's fast mode).
    ``on_replan(time_s, partial_map, pose, plan, planner)`` is called after
    every replan; ``planner_obj`` replaces the named planner (data generation)."""

    scenario: Scenario
    planner: str
    seed: int
    out_dir: Path
    scenario_path: str = ""
    mode: str = "physics"
    on_replan: Callable | None = None
    planner_obj: object | None = None


class KinematicMover:
    """Moves the robot along the current path at a fixed speed by teleporting it."""

    SPACING_M = 0.05

    def __init__(self) -> None:
        self.path = np.zeros((0, 2))
        self.index = 0

    def set_path(self, path_xy_m: np.ndarray) -> None:
        self.path = resample_path(path_xy_m, self.SPACING_M) if len(path_xy_m) > 1 else path_xy_m
        self.index = 0

    def advance(self, sim: Sim, distance_m: float, dt_s: float) -> None:
        if len(self.path) > 1:
            n = max(1, int(round(distance_m / self.SPACING_M)))
            new = min(self.index + n, len(self.path) - 1)
            a, b = self.path[max(new - 1, 0)], self.path[new]
            yaw = float(np.arctan2(b[1] - a[1], b[0] - a[0])) if new > 0 else sim.pose().yaw_rad
            self.index = new
            sim.place(Pose2D(float(b[0]), float(b[1]), yaw), dt_s)
        else:
            sim.place(sim.pose(), dt_s)


def trial_dir(out_root: Path, scenario: Scenario, planner: str, seed: int) -> Path:
    return Path(out_root) / scenario.name / f"{planner}-seed{seed}"


def file_sha256(path: str | Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def write_json_atomic(path: Path, data: dict) -> None:
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    tmp.write_text(json.dumps(data, indent=2) + "\n")
    os.replace(tmp, path)


def build_planner(scenario: Scenario, planner: str, world: World):
    """The named planner with the scenario's planning parameters (and models)."""
    p = scenario.planning
    common = dict(
        resolution_m=world.resolution_m,
        inflation_m=p.inflation_m,
        min_frontier_size_m=p.min_frontier_size_m,
    )
    if planner == "known":
        return make_planner("known", known_occupancy=world.occupancy, **common)
    if planner == "map_seeker":  # layout prior only: both ends of the top hallway
        from lsp_aig_mj.planning.map_seeker import map_room_candidates

        return make_planner("map_seeker", candidates_xy_m=map_room_candidates(world), **common)
    if planner in LEARNED_PLANNERS:
        models = scenario.planner.models
        voi = models.get("voi") if planner == "lsp_aig" else None
        return make_planner(planner, model_path=models["lsp"], voi_model_path=voi,
                            max_frontiers=p.max_frontiers, switch_margin_m=p.switch_margin_m,
                            voi_scale=p.voi_scale, ps_prior_correction=p.ps_prior_correction,
                            **common)  # fmt: skip
    return make_planner(planner, **common)


def controller_config(scenario: Scenario) -> PurePursuitConfig:
    c, r = scenario.controller, scenario.robot
    return PurePursuitConfig(
        desired_speed_mps=min(c.desired_speed_mps, r.max_speed_mps),
        lookahead_time_s=c.lookahead_time_s,
        min_lookahead_m=c.min_lookahead_m,
        max_lookahead_m=c.max_lookahead_m,
        max_angular_speed_radps=r.max_omega_radps,
        rotate_to_heading_threshold_rad=c.rotate_to_heading_rad,
        goal_tolerance_m=0.5 * c.goal_tolerance_m,
    )


def _percentile(values: list[float], q: float) -> float | None:
    return round(float(np.percentile(values, q)), 3) if values else None


def _path_blocked(plan: Plan, pmap: PartialMap) -> bool:
    """Whether a cell on the plan's remaining path has been seen occupied since."""
    if not plan.ok:
        return False
    cells = xy_to_cell(resample_path(plan.path_xy_m, 0.5 * pmap.resolution_m), pmap.resolution_m)
    cells = cells[in_bounds(cells, pmap.shape)]
    return bool(np.any(pmap.occupancy[cells[:, 0], cells[:, 1]] == OCCUPIED))


def run_trial(spec: TrialSpec) -> dict:
    """Run one trial to its end; write ``run.mcap``, then ``summary.json``; return the summary."""
    wall_start = time.perf_counter()
    sc = spec.scenario
    out = Path(spec.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary_path = out / "summary.json"
    if summary_path.exists():
        summary_path.unlink()  # a rerun must not trust the old result while it runs

    world = generate(sc.environment.name, spec.seed, **sc.environment.params)
    rng = np.random.default_rng(spec.seed)
    sim = Sim(world, sc.robot, sc.lidar, sc.rates.physics_dt_s, rng=rng)
    pmap = PartialMap(world.shape_cells, world.resolution_m)
    planner = spec.planner_obj or build_planner(sc, spec.planner, world)
    planner.reset()
    kinematic = spec.mode == "kinematic"
    mover = KinematicMover()
    controller = RegulatedPurePursuit(controller_config(sc))
    supervisor = Supervisor(
        RecoveryConfig(
            stuck_window_s=sc.controller.stuck_window_s,
            stuck_progress_m=sc.controller.stuck_progress_m,
            max_recoveries=sc.controller.max_recoveries,
        )
    )
    watcher = RegionWatcher(world)
    milestones = CueMilestones(world)
    goal = np.asarray(world.goal_xy_m, float)

    dt = sc.rates.physics_dt_s
    steps_per_tick = max(1, round(1.0 / (sc.rates.control_hz * dt)))
    tick_s = steps_per_tick * dt
    ticks_per_scan = max(1, round(sc.rates.control_hz / sc.rates.lidar_hz))
    ticks_per_replan = max(1, round(sc.rates.control_hz / sc.rates.replan_hz))
    max_ticks = int(np.ceil(sc.limits.max_sim_time_s / tick_s))

    metadata = {
        "scenario": sc.name,
        "scenario_file": spec.scenario_path,
        "environment": sc.environment.name,
        "planner": spec.planner,
        "seed": spec.seed,
        "lsp_aig_mj": __version__,
        "mujoco": mujoco.__version__,
        "numpy": np.__version__,
        "python": platform.python_version(),
        "scenario_json": sc.model_dump_json(),
    }
    log = TrialLog(out, sc, sim, world, metadata)
    plan: Plan | None = None
    need_replan = True
    replans = 0
    cost_m = 0.0
    map_revealed = False
    termination = "timeout"
    replan_ms: list[float] = []
    prev_xy = sim.pose().xy
    try:
        for tick in range(max_ticks):
            t = sim.time_s
            pose = sim.pose()
            if STOP.is_set():
                termination = "interrupted"
                break
            if np.hypot(*(pose.xy - goal)) <= sc.controller.goal_tolerance_m:
                termination = "goal_reached"
                break
            if tick % ticks_per_scan == 0:
                scan = sim.scan()
                pmap.update(scan)
                log.scan(t, scan, pose)
                milestones.update(t, pose.xy, pmap.semantic)
                for event in watcher.update(pose.xy):
                    log.event(t, event.text, kind=event.kind)
                    if event.kind == "reveal":
                        pmap.reveal(
                            np.ones(world.shape_cells, bool), world.occupancy, world.semantic
                        )
                        map_revealed = True
                        need_replan = True
                if plan is not None and _path_blocked(plan, pmap):
                    need_replan = True
            if supervisor.wants_replan():
                planner.set_aside(supervisor.take_set_aside())
                need_replan = True
            if (need_replan or tick % ticks_per_replan == 0) and not supervisor.recovering:
                t0 = time.perf_counter()
                plan = planner.plan(pmap, pose.xy, goal)
                replan_ms.append(1e3 * (time.perf_counter() - t0))
                replans += 1
                need_replan = False
                controller.set_path(plan.path_xy_m)
                mover.set_path(plan.path_xy_m)
                supervisor.note_plan(plan.chosen_frontier_id)
                log.plan(t, plan, replan_ms[-1])
                if spec.on_replan is not None:
                    spec.on_replan(t, pmap, pose, plan, planner)
            if kinematic:
                mover.advance(sim, controller.config.desired_speed_mps * tick_s, tick_s)
                xy = sim.pose().xy
                cost_m += float(np.hypot(*(xy - prev_xy)))
                prev_xy = xy
                log.tick(sim.time_s, sim.pose(), (0.0, 0.0), pmap, cost_m)
                continue
            v, w = sim.velocity()
            cmd = supervisor.command(t, pose, v)
            if cmd is None:
                cmd = controller.compute(np.array([pose.x_m, pose.y_m, pose.yaw_rad]), v)
            if supervisor.gave_up:
                termination = "stuck"
                log.event(t, "recoveries exhausted: giving up", level="error", kind="stuck")
                break
            for event in supervisor.pop_events():
                log.event(t, event, kind="recovery")
            sim.command(*cmd)
            sim.step(steps_per_tick)
            xy = sim.pose().xy
            cost_m += float(np.hypot(*(xy - prev_xy)))
            prev_xy = xy
            log.tick(sim.time_s, sim.pose(), sim.velocity(), pmap, cost_m)
        success = termination == "goal_reached"
        summary = {
            "scenario": sc.name,
            "environment": sc.environment.name,
            "planner": spec.planner,
            "seed": spec.seed,
            "success": success,
            "termination": termination,
            "cost_m": round(cost_m, 4),
            "cost_cells": round(cost_m / world.resolution_m, 3),
            "sim_time_s": round(sim.time_s, 3),
            "wall_time_s": round(time.perf_counter() - wall_start, 3),
            "rtf": round(sim.time_s / max(time.perf_counter() - wall_start, 1e-9), 3),
            "replans": replans,
            "replan_ms_p50": _percentile(replan_ms, 50),
            "replan_ms_p95": _percentile(replan_ms, 95),
            "collisions": sim.wall_contacts,
            # None where the world has no map room (not applicable, not "no")
            "map_revealed": map_revealed if world.map_room is not None else None,
            **milestones.summary(),
            "recoveries": supervisor.recoveries,
            "shortest_path_m": world.info.get("shortest_path_m"),
            "models": {  # the model files this planner used
                key: {"file": sc.planner.models[key], "sha256": file_sha256(sc.planner.models[key])}
                for key in LEARNED_PLANNERS.get(spec.planner, ())
            },
            "mcap": str(out / "run.mcap") if sc.logging.enabled else None,
        }
        log.event(sim.time_s, f"termination: {termination}", kind="termination")
    except BaseException:
        log.close({"termination": "crashed"})
        raise
    log.close(summary)
    write_json_atomic(summary_path, summary)
    return summary


__all__ = ["STOP", "TrialSpec", "run_trial", "trial_dir", "Pose2D"]
