"""Semantic lidar on ``mj_multiRay``: range + class of the hit, and the floor's class.

One call casts every ray from the lidar site:

* a horizontal ring (``num_beams`` over ``fov_deg``) that hits walls, giving the
  range scan; and
* ``floor_rings`` downward rings that meet the coloured floor patches at radii
  between ``floor_min_m`` and ``floor_max_m`` (or a wall in front of them), so
  the map learns the class of free space *through the sensor*.

The robot's geoms are masked out by geom group, so the lidar never hits them.
"""

from __future__ import annotations

import mujoco
import numpy as np

from lsp_aig_mj.config import LidarConfig
from lsp_aig_mj.grid import WALL
from lsp_aig_mj.mapping import Scan
from lsp_aig_mj.sim.arena import FLOOR_GROUP, WALL_GROUP


def geom_class_table(model: mujoco.MjModel) -> np.ndarray:
    """Semantic class per geom id: walls -> WALL, floor patches -> their class, others -1."""
    table = np.full(model.ngeom, -1, dtype=np.int8)
    for i in range(model.ngeom):
        name = model.geom(i).name
        if name.startswith("wall_"):
            table[i] = WALL
        elif name.startswith("floor_"):
            table[i] = int(name.split("_")[1])
    return table


class SemanticLidar:
    """Casts the configured rays from a site and packs the result as a :class:`Scan`."""

    def __init__(
        self,
        model: mujoco.MjModel,
        cfg: LidarConfig,
        site_name: str = "lidar",
        rng: np.random.Generator | None = None,
    ):
        self.model = model
        self.cfg = cfg
        self.site_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site_name)
        self.geom_class = geom_class_table(model)
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.geomgroup = np.zeros(mujoco.mjNGROUP, dtype=np.uint8)
        self.geomgroup[[WALL_GROUP, FLOOR_GROUP]] = 1

        fov = np.deg2rad(cfg.fov_deg)
        full_circle = np.isclose(cfg.fov_deg, 360.0)
        n = cfg.num_beams
        self.beam_angles_rad = (
            np.arange(n) * fov / n if full_circle else np.linspace(-fov / 2, fov / 2, n)
        ) - (0.0 if not full_circle else np.pi)
        ring_radii_m = (
            np.geomspace(cfg.floor_min_m, cfg.floor_max_m, cfg.floor_rings)
            if cfg.floor_rings
            else np.zeros(0)
        )
        floor_angles = np.arange(cfg.floor_beams) * 2 * np.pi / cfg.floor_beams
        fa, fr = np.meshgrid(floor_angles, ring_radii_m)
        fa, fr = fa.ravel(), fr.ravel()
        horiz = np.stack(
            [np.cos(self.beam_angles_rad), np.sin(self.beam_angles_rad), np.zeros(n)], -1
        )
        down = np.stack([fr * np.cos(fa), fr * np.sin(fa), np.full_like(fa, -cfg.height_m)], -1)
        down /= np.linalg.norm(down, axis=1, keepdims=True)
        self._body_dirs = np.concatenate([horiz, down])
        """Unit ray directions at yaw 0: the ring, then the floor rings."""
        self.num_rays = len(self._body_dirs)
        self._vec = np.zeros((self.num_rays, 3))
        self._vec[:, 2] = self._body_dirs[:, 2]
        self._dist = np.zeros(self.num_rays)
        self._geomid = np.zeros(self.num_rays, dtype=np.int32)

    def directions(self, yaw_rad: float) -> np.ndarray:
        """World-frame unit ray directions ``(num_rays, 3)`` for a lidar at ``yaw_rad``."""
        c, s = np.cos(yaw_rad), np.sin(yaw_rad)
        bx, by = self._body_dirs[:, 0], self._body_dirs[:, 1]
        self._vec[:, 0] = c * bx - s * by
        self._vec[:, 1] = s * bx + c * by
        return self._vec

    def scan(self, data: mujoco.MjData, time_s: float) -> Scan:
        """Cast all rays at the current state (``mj_kinematics`` must be up to date)."""
        origin = data.site_xpos[self.site_id].copy()
        xmat = data.site_xmat[self.site_id]
        yaw = float(np.arctan2(xmat[3], xmat[0]))
        vec = self.directions(yaw)
        mujoco.mj_multiRay(
            self.model, data, origin, vec.reshape(-1), self.geomgroup, 1, -1,
            self._geomid, self._dist, None, self.num_rays, self.cfg.range_m,
        )
        n = self.cfg.num_beams
        dist, gid = self._dist, self._geomid
        cls = self.geom_class[gid]  # gid -1 reads the last entry; masked below
        ranges = dist[:n].copy()
        miss = (gid[:n] < 0) | (ranges > self.cfg.range_m)
        if self.cfg.noise_std_m > 0:
            ranges += self.rng.normal(0.0, self.cfg.noise_std_m, n)
        ranges[miss] = np.inf
        hit_class = cls[:n].copy()
        hit_class[miss] = -1

        fcls = cls[n:]
        seen = (gid[n:] >= 0) & (fcls != WALL) & (fcls >= 0)
        floor_xy = origin[:2] + vec[n:][seen, :2] * dist[n:][seen, None]
        return Scan(
            time_s=time_s,
            origin_xy_m=origin[:2].copy(),
            angles_rad=self.beam_angles_rad + yaw,
            ranges_m=ranges,
            hit_class=hit_class,
            max_range_m=self.cfg.range_m,
            floor_xy_m=floor_xy,
            floor_class=fcls[seen],
        )
