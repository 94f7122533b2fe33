"""MuJoCo model, robot and semantic lidar on a small hand-built world."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from lsp_aig_mj.config import LidarConfig
from lsp_aig_mj.grid import WALL, xy_to_cell
from lsp_aig_mj.sim import Pose2D, Sim, arena_geom_counts, build_arena, world_to_mjcf_xml
from lsp_aig_mj.sim.arena import merge_rectangles
from lsp_aig_mj.sim.robot import wheel_speeds_radps


def test_merge_rectangles_is_exact_and_small() -> None:
    rng = np.random.default_rng(3)
    mask = rng.random((30, 40)) < 0.3
    mask[5:15, 5:25] = True
    rects = merge_rectangles(mask)
    cover = np.zeros(mask.shape, int)
    for r0, c0, r1, c1 in rects:
        cover[r0:r1, c0:c1] += 1
    assert np.array_equal(cover, mask.astype(int))  # every cell exactly once
    assert len(merge_rectangles(np.ones((50, 50), bool))) == 1


def test_arena_merges_walls_and_round_trips(box_world) -> None:
    counts = arena_geom_counts(box_world)
    assert counts["walls"] <= 8  # 4 borders + the split wall, not one box per cell
    xml = world_to_mjcf_xml(box_world)
    again = mujoco.MjSpec.from_string(xml).compile()
    assert again.ngeom == build_arena(box_world).spec.compile().ngeom


def test_drives_straight_and_turns(box_world) -> None:
    sim = Sim(box_world)
    sim.command(0.5, 0.0)
    for _ in range(80):  # 4 s
        sim.step(25)
    pose = sim.pose()
    assert abs(pose.y_m - box_world.start_xy_m[1]) < 0.02
    assert abs(pose.yaw_rad) < 0.02
    assert 1.8 < pose.x_m - box_world.start_xy_m[0] < 2.05  # 0.5 m/s x 4 s, less spin-up
    v, _ = sim.velocity()
    assert abs(v - 0.5) < 0.03
    assert abs(sim.odometry.x_m - pose.x_m) < 0.05
    sim.command(0.0, 1.0)
    for _ in range(60):  # 3 s at 1 rad/s
        sim.step(25)
    turned = sim.pose().yaw_rad
    assert 2.4 < turned < 3.05
    assert np.hypot(*(sim.pose().xy - pose.xy)) < 0.1  # turns in place
    assert sim.wall_contacts == 0


def test_counts_a_wall_contact(box_world) -> None:
    sim = Sim(box_world)
    sim.teleport(Pose2D(10.5, 4.0, 0.0))  # wall face at x = 12.0 (col 30), door above
    sim.command(0.6, 0.0)
    for _ in range(100):
        sim.step(25)
    assert sim.wall_contacts >= 1
    assert sim.pose().x_m < 12.0 - 0.2  # the wall stopped it


def test_lidar_ranges_classes_and_never_hits_robot(box_world) -> None:
    sim = Sim(box_world, lidar=LidarConfig(num_beams=720))
    scan = sim.scan()
    assert np.all(scan.ranges_m[np.isfinite(scan.ranges_m)] > box_world_robot_radius())
    hit = np.isfinite(scan.ranges_m)
    assert 0.8 < hit.mean() < 1.0  # beams through the door see nothing within 12 m
    assert np.all(scan.hit_class[hit] == WALL)
    # A beam straight down -x from (4.2, 8.2) meets the border wall face at x = 0.4.
    i = np.argmin(np.abs(np.angle(np.exp(1j * (scan.angles_rad - np.pi)))))
    assert abs(scan.ranges_m[i] - 3.8) < 0.01
    # The floor rings see the class the known map has under each point.
    cells = xy_to_cell(scan.floor_xy_m)
    known = box_world.semantic[cells[:, 0], cells[:, 1]]
    assert len(cells) > 100
    assert np.mean(known == scan.floor_class) > 0.99


def box_world_robot_radius() -> float:
    from lsp_aig_mj.config import RobotConfig

    return RobotConfig().radius_m


def test_lidar_noise_is_optional_and_seeded(box_world) -> None:
    quiet = Sim(box_world).scan().ranges_m
    a = Sim(box_world, lidar=LidarConfig(noise_std_m=0.05), rng=np.random.default_rng(1)).scan()
    b = Sim(box_world, lidar=LidarConfig(noise_std_m=0.05), rng=np.random.default_rng(1)).scan()
    assert np.array_equal(a.ranges_m, b.ranges_m)
    hit = np.isfinite(quiet)
    assert np.array_equal(hit, np.isfinite(a.ranges_m))
    assert 0.03 < np.std(a.ranges_m[hit] - quiet[hit]) < 0.07


def test_wheel_speeds_hand_computed():
    left, right = wheel_speeds_radps(0.5, 1.0, wheel_base_m=0.4, wheel_radius_m=0.1)
    assert left == pytest.approx((0.5 - 0.2) / 0.1)
    assert right == pytest.approx((0.5 + 0.2) / 0.1)
    assert wheel_speeds_radps(0.0, 0.0, 0.4, 0.1) == (0.0, 0.0)
