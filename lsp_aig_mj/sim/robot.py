"""The differential-drive robot as MjSpec elements, and its drive kinematics.

A free-joint cylinder chassis, two hinge wheels driven by velocity actuators,
and two sphere casters with ``condim=1`` and ``priority=1`` (without priority
the floor's friction wins and the robot barely moves; REFERENCE). All robot
geoms sit in :data:`ROBOT_GROUP` so the lidar never sees them.
"""

from __future__ import annotations

import mujoco
import numpy as np

from lsp_aig_mj.config import RobotConfig
from lsp_aig_mj.sim.arena import ROBOT_GROUP

CHASSIS_HALF_HEIGHT_M = 0.08
WHEEL_HALF_WIDTH_M = 0.02
CASTER_RADIUS_M = 0.025


def wheel_speeds_radps(
    v_mps: float, omega_radps: float, wheel_base_m: float, wheel_radius_m: float
) -> tuple[float, float]:
    """Unicycle command (v, omega) -> (left, right) wheel angular speeds."""
    half = 0.5 * wheel_base_m
    return (v_mps - omega_radps * half) / wheel_radius_m, (
        v_mps + omega_radps * half
    ) / wheel_radius_m


def add_robot(spec: mujoco.MjSpec, cfg: RobotConfig, lidar_height_m: float) -> None:
    """Add the robot body tree (named ``robot``) and its two wheel actuators to ``spec``."""
    rgba = [0.1, 0.8, 0.2, 1.0]
    chassis = spec.worldbody.add_body()
    chassis.name = "robot"
    chassis.pos = [0.0, 0.0, cfg.wheel_radius_m]
    chassis.add_freejoint().name = "robot_root"

    body = chassis.add_geom()
    body.name = "chassis"
    body.type = mujoco.mjtGeom.mjGEOM_CYLINDER
    body.size = [cfg.radius_m, CHASSIS_HALF_HEIGHT_M, 0]
    body.pos = [0, 0, CHASSIS_HALF_HEIGHT_M]
    body.mass = cfg.mass_kg
    body.rgba = rgba
    body.group = ROBOT_GROUP

    nose = chassis.add_geom()  # a heading marker for the top-down camera; no contacts
    nose.name = "nose"
    nose.type = mujoco.mjtGeom.mjGEOM_BOX
    nose.size = [cfg.radius_m * 0.45, 0.03, 0.01]
    nose.pos = [cfg.radius_m * 0.5, 0, 2 * CHASSIS_HALF_HEIGHT_M + 0.01]
    nose.rgba = [0.1, 0.1, 0.1, 1]
    nose.contype = nose.conaffinity = 0
    nose.mass = 0.01
    nose.group = ROBOT_GROUP

    for side, y in (("left", 0.5 * cfg.wheel_base_m), ("right", -0.5 * cfg.wheel_base_m)):
        wheel = chassis.add_body()
        wheel.name = f"wheel_{side}"
        wheel.pos = [0, y, 0]
        hinge = wheel.add_joint()
        hinge.name = f"wheel_{side}"
        hinge.type = mujoco.mjtJoint.mjJNT_HINGE
        hinge.axis = [0, 1, 0]
        hinge.damping = [0.01, 0.0, 0.0]
        g = wheel.add_geom()
        g.name = f"wheel_{side}"
        g.type = mujoco.mjtGeom.mjGEOM_CYLINDER
        g.size = [cfg.wheel_radius_m, WHEEL_HALF_WIDTH_M, 0]
        g.quat = [np.sqrt(0.5), np.sqrt(0.5), 0, 0]  # cylinder axis z -> y
        g.mass = 0.3
        g.friction = [1.2, 0.01, 0.001]
        g.rgba = [0.1, 0.1, 0.1, 1]
        g.group = ROBOT_GROUP
        act = spec.add_actuator()
        act.name = f"wheel_{side}"
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.target = f"wheel_{side}"
        act.set_to_velocity(kv=cfg.wheel_kv)
        limit = (
            1.5 * (cfg.max_speed_mps + cfg.max_omega_radps * cfg.wheel_base_m) / cfg.wheel_radius_m
        )
        act.ctrllimited = True
        act.ctrlrange = [-limit, limit]

    drop = cfg.wheel_radius_m - CASTER_RADIUS_M
    for name, x in (("caster_front", 0.75 * cfg.radius_m), ("caster_back", -0.75 * cfg.radius_m)):
        c = chassis.add_geom()
        c.name = name
        c.type = mujoco.mjtGeom.mjGEOM_SPHERE
        c.size = [CASTER_RADIUS_M, 0, 0]
        c.pos = [x, 0, -drop]
        c.condim = 1
        c.priority = 1
        c.mass = 0.05
        c.group = ROBOT_GROUP

    site = chassis.add_site()
    site.name = "lidar"
    site.pos = [0, 0, lidar_height_m - cfg.wheel_radius_m]
