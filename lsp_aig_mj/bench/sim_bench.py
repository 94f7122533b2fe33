"""``bench sim``: MuJoCo's own cost against the cost of our sim loop, in one run.

* ``raw_steps_per_s``: ``mj_step`` alone on the environment's model.
* ``floor_steps_per_s``: the same steps plus the same ``mj_multiRay`` casts at
  the lidar rate, nothing else (MuJoCo's own cost of the loop).
* ``loop_steps_per_s``: physics + lidar (ray casts and packing into a Scan) +
  mapping + command handling at the scenario rates, no planning.
* ``loop_over_floor``: the ratio; ``rtf``: simulated seconds per wall second of
  the loop. Each figure is the median of ``repeats`` interleaved repetitions.

:func:`bench_sim_against` times two scenarios (a map world against
``scenarios/parallel.yaml``, say) one repetition each in turn, and gives the ratios.
"""

from __future__ import annotations

import time

import mujoco
import numpy as np

from lsp_aig_mj.config import Scenario
from lsp_aig_mj.mapping import PartialMap
from lsp_aig_mj.sim import Pose2D, Sim
from lsp_aig_mj.worlds import generate


def _raw(sim: Sim, n_ticks: int, steps_per_tick: int) -> float:
    t0 = time.perf_counter()
    for _ in range(n_ticks):
        mujoco.mj_step(sim.model, sim.data, nstep=steps_per_tick)
    return time.perf_counter() - t0


def _floor(sim: Sim, n_ticks: int, steps_per_tick: int, ticks_per_scan: int) -> float:
    lidar = sim.lidar
    vec = lidar.directions(0.0).reshape(-1).copy()
    t0 = time.perf_counter()
    for k in range(n_ticks):
        mujoco.mj_step(sim.model, sim.data, nstep=steps_per_tick)
        if k % ticks_per_scan == 0:
            origin = sim.data.site_xpos[lidar.site_id].copy()
            mujoco.mj_multiRay(
                sim.model,
                sim.data,
                origin,
                vec,
                lidar.geomgroup,
                1,
                -1,
                lidar._geomid,
                lidar._dist,
                None,
                lidar.num_rays,
                sim.lidar_cfg.range_m,
            )
    return time.perf_counter() - t0


def _loop(sim: Sim, n_ticks: int, steps_per_tick: int, ticks_per_scan: int, timings: dict) -> float:
    pmap = PartialMap(sim.world.shape_cells, sim.world.resolution_m)
    t0 = time.perf_counter()
    for k in range(n_ticks):
        # Command handling: a slow arc from the current state (stands in for the controller).
        sim.command(0.4, 0.3 if (k // 100) % 2 == 0 else -0.3)
        sim.step(steps_per_tick)
        if k % ticks_per_scan == 0:
            t1 = time.perf_counter()
            scan = sim.scan()
            t2 = time.perf_counter()
            pmap.update(scan)
            t3 = time.perf_counter()
            timings["lidar"].append(t2 - t1)
            timings["map"].append(t3 - t2)
    return time.perf_counter() - t0


def bench_sim(
    scenario: Scenario, seed: int = 0, sim_seconds: float = 20.0, repeats: int = 5
) -> dict:
    """Figures of the sim loop on ``scenario``'s environment; see the module docstring."""
    world = generate(scenario.environment.name, seed, **scenario.environment.params)
    sim = Sim(world, scenario.robot, scenario.lidar, scenario.rates.physics_dt_s)
    dt = scenario.rates.physics_dt_s
    steps_per_tick = max(1, round(1.0 / (scenario.rates.control_hz * dt)))
    ticks_per_scan = max(1, round(scenario.rates.control_hz / scenario.rates.lidar_hz))
    n_ticks = int(sim_seconds / (steps_per_tick * dt))
    n_steps = n_ticks * steps_per_tick
    start = Pose2D(*world.start_xy_m, world.start_yaw_rad)
    raw, floor, loop = [], [], []
    timings: dict[str, list[float]] = {"lidar": [], "map": []}
    for _ in range(repeats):
        sim.reset(start)
        raw.append(_raw(sim, n_ticks, steps_per_tick))
        sim.reset(start)
        floor.append(_floor(sim, n_ticks, steps_per_tick, ticks_per_scan))
        sim.reset(start)
        loop.append(_loop(sim, n_ticks, steps_per_tick, ticks_per_scan, timings))
    raw_s, floor_s, loop_s = (float(np.median(x)) for x in (raw, floor, loop))
    return {
        "env": world.env,
        "seed": seed,
        "ngeom": int(sim.model.ngeom),
        "rays_per_scan": int(sim.lidar.num_rays),
        "physics_dt_s": dt,
        "control_hz": scenario.rates.control_hz,
        "lidar_hz": scenario.rates.lidar_hz,
        "sim_seconds": n_steps * dt,
        "repeats": repeats,
        "raw_steps_per_s": n_steps / raw_s,
        "floor_steps_per_s": n_steps / floor_s,
        "loop_steps_per_s": n_steps / loop_s,
        "loop_over_floor": floor_s / loop_s,
        "rtf": n_steps * dt / loop_s,
        "lidar_ms": 1e3 * float(np.median(timings["lidar"])),
        "map_update_ms": 1e3 * float(np.median(timings["map"])),
    }


def bench_sim_against(
    scenario: Scenario, baseline: Scenario, seed: int = 0, sim_seconds: float = 20.0,
    repeats: int = 5,
) -> dict:
    """:func:`bench_sim` of ``scenario`` and of ``baseline``, one repetition of each in turn
    (the host's speed drifts), medians per figure and ``scenario`` over ``baseline``."""
    runs: dict[str, list[dict]] = {"scenario": [], "baseline": []}
    for _ in range(repeats):
        runs["scenario"].append(bench_sim(scenario, seed, sim_seconds, 1))
        runs["baseline"].append(bench_sim(baseline, seed, sim_seconds, 1))
    out = {}
    for key, figures in runs.items():
        first = figures[0]
        out[key] = {k: (float(np.median([f[k] for f in figures])) if isinstance(v, float) else v)
                    for k, v in first.items()}
        out[key]["repeats"] = repeats
    ratio = {k: out["scenario"][k] / out["baseline"][k]
             for k in ("raw_steps_per_s", "loop_steps_per_s", "rtf")}
    return {**out, "scenario_over_baseline": ratio}
