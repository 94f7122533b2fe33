"""``Sim``: the world's arena + the robot compiled into MuJoCo, stepped by (v, omega)."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from lsp_aig_mj.config import LidarConfig, RobotConfig
from lsp_aig_mj.mapping import Scan
from lsp_aig_mj.sim.arena import WALL_GROUP, build_arena
from lsp_aig_mj.sim.lidar import SemanticLidar
from lsp_aig_mj.sim.robot import add_robot, wheel_speeds_radps
from lsp_aig_mj.worlds import World


@dataclass(frozen=True)
class Pose2D:
    x_m: float
    y_m: float
    yaw_rad: float

    @property
    def xy(self) -> np.ndarray:
        return np.array([self.x_m, self.y_m])


def _yaw_quat(yaw_rad: float) -> np.ndarray:
    return np.array([np.cos(yaw_rad / 2), 0.0, 0.0, np.sin(yaw_rad / 2)])


class Sim:
    """Physics of one trial.

    ``command(v, omega)`` sets wheel velocity targets (clamped to the robot's
    limits); ``step(n)`` advances physics; ``pose()``, ``velocity()``,
    ``odometry`` and ``wall_contacts`` report state; ``scan()`` runs the lidar.
    ``teleport(pose)`` moves the robot without dynamics (kinematic mode).
    """

    def __init__(
        self,
        world: World,
        robot: RobotConfig | None = None,
        lidar: LidarConfig | None = None,
        timestep_s: float = 0.002,
        rng: np.random.Generator | None = None,
    ):
        self.world = world
        self.robot_cfg = robot or RobotConfig()
        self.lidar_cfg = lidar or LidarConfig()
        arena = build_arena(world)
        add_robot(arena.spec, self.robot_cfg, self.lidar_cfg.height_m)
        arena.spec.option.timestep = timestep_s
        # Velocity actuators on light wheels are stiff: integrate their damping implicitly.
        arena.spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        self.spec = arena.spec
        self.model = arena.spec.compile()
        self.data = mujoco.MjData(self.model)
        self.lidar = SemanticLidar(self.model, self.lidar_cfg, rng=rng)

        m = self.model
        self._root_qpos = m.jnt_qposadr[
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "robot_root")
        ]
        self._root_qvel = m.jnt_dofadr[
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "robot_root")
        ]
        self._wheel_qpos = [
            m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"wheel_{s}")]
            for s in ("left", "right")
        ]
        self._act = [
            mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, f"wheel_{s}")
            for s in ("left", "right")
        ]
        robot_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "robot")
        self._robot_geoms = np.flatnonzero(m.body_rootid[m.geom_bodyid] == robot_body)
        self._is_robot_geom = np.zeros(m.ngeom, bool)
        self._is_robot_geom[self._robot_geoms] = True
        self._is_wall_geom = (m.geom_group == WALL_GROUP) & (m.geom_bodyid == 0)
        self.reset(Pose2D(*world.start_xy_m, world.start_yaw_rad))

    @property
    def time_s(self) -> float:
        return float(self.data.time)

    def reset(self, pose: Pose2D) -> None:
        mujoco.mj_resetData(self.model, self.data)
        self.teleport(pose)
        self.data.time = 0.0
        self.odometry = Pose2D(pose.x_m, pose.y_m, pose.yaw_rad)
        self._last_wheels = self._wheel_angles()
        self.wall_contacts = 0
        self._touching = False
        self.command(0.0, 0.0)

    def teleport(self, pose: Pose2D) -> None:
        """Place the robot at ``pose`` at rest (no dynamics), and update kinematics."""
        q = self.data.qpos
        a = self._root_qpos
        q[a : a + 3] = [pose.x_m, pose.y_m, self.robot_cfg.wheel_radius_m]
        q[a + 3 : a + 7] = _yaw_quat(pose.yaw_rad)
        self.data.qvel[self._root_qvel : self._root_qvel + 6] = 0.0
        mujoco.mj_kinematics(self.model, self.data)

    def place(self, pose: Pose2D, dt_s: float) -> None:
        """Kinematic mode: put the robot at ``pose`` and advance the clock by ``dt_s``."""
        self.teleport(pose)
        self.odometry = pose
        self.data.time += dt_s

    def command(self, v_mps: float, omega_radps: float) -> None:
        c = self.robot_cfg
        v = float(np.clip(v_mps, -c.max_speed_mps, c.max_speed_mps))
        w = float(np.clip(omega_radps, -c.max_omega_radps, c.max_omega_radps))
        left, right = wheel_speeds_radps(v, w, c.wheel_base_m, c.wheel_radius_m)
        self.data.ctrl[self._act[0]] = left
        self.data.ctrl[self._act[1]] = right

    def step(self, n: int = 1) -> None:
        """Advance physics ``n`` steps; update odometry and wall-contact count."""
        mujoco.mj_step(self.model, self.data, nstep=n)
        self._update_odometry()
        self._update_contacts()

    def pose(self) -> Pose2D:
        q = self.data.qpos[self._root_qpos : self._root_qpos + 7]
        w, x, y, z = q[3:7]
        yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
        return Pose2D(float(q[0]), float(q[1]), float(yaw))

    def velocity(self) -> tuple[float, float]:
        """(forward speed m/s, yaw rate rad/s) of the chassis."""
        qv = self.data.qvel[self._root_qvel : self._root_qvel + 6]
        yaw = self.pose().yaw_rad
        return float(qv[0] * np.cos(yaw) + qv[1] * np.sin(yaw)), float(qv[5])

    def scan(self) -> Scan:
        return self.lidar.scan(self.data, self.time_s)

    def _wheel_angles(self) -> np.ndarray:
        return np.array([self.data.qpos[i] for i in self._wheel_qpos])

    def _update_odometry(self) -> None:
        angles = self._wheel_angles()
        d_left, d_right = (angles - self._last_wheels) * self.robot_cfg.wheel_radius_m
        self._last_wheels = angles
        ds = 0.5 * (d_left + d_right)
        dth = (d_right - d_left) / self.robot_cfg.wheel_base_m
        o = self.odometry
        mid = o.yaw_rad + 0.5 * dth
        self.odometry = Pose2D(o.x_m + ds * np.cos(mid), o.y_m + ds * np.sin(mid), o.yaw_rad + dth)

    def _update_contacts(self) -> None:
        nc = self.data.ncon
        touching = False
        if nc:
            g1 = self.data.contact.geom1[:nc]
            g2 = self.data.contact.geom2[:nc]
            touching = bool(
                np.any(
                    (self._is_robot_geom[g1] & self._is_wall_geom[g2])
                    | (self._is_robot_geom[g2] & self._is_wall_geom[g1])
                )
            )
        if touching and not self._touching:
            self.wall_contacts += 1
        self._touching = touching
