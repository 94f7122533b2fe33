"""Pure builders of Foxglove messages from numpy data (no I/O; RunLogger logs them).

Every builder takes the time as integer nanoseconds (the shared time base of
:mod:`lsp_aig_mj.logging.conventions`) and returns a ``foxglove.messages``
object stamped with it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from foxglove import messages as fm

from lsp_aig_mj.logging import conventions as cv

LEVELS = {
    "debug": fm.LogLevel.Debug,
    "info": fm.LogLevel.Info,
    "warning": fm.LogLevel.Warning,
    "warn": fm.LogLevel.Warning,
    "error": fm.LogLevel.Error,
    "fatal": fm.LogLevel.Fatal,
}
IMAGE_FORMATS = {"png": "png", "jpeg": "jpeg", "jpg": "jpeg", "webp": "webp"}
_RGBA_FIELDS = [
    fm.PackedElementField(name=name, offset=i, type=fm.PackedElementFieldNumericType.Uint8)
    for i, name in enumerate(("red", "green", "blue", "alpha"))
]
_WHITE = fm.Color(r=1.0, g=1.0, b=1.0, a=1.0)
_CHOSEN = fm.Color(r=0.1, g=0.85, b=0.25, a=1.0)
_CANDIDATE = fm.Color(r=1.0, g=0.55, b=0.1, a=0.85)
_GOAL = fm.Color(r=0.9, g=0.1, b=0.8, a=1.0)


def stamp(time_ns: int) -> fm.Timestamp:
    return fm.Timestamp(time_ns // 1_000_000_000, time_ns % 1_000_000_000)


def yaw_quaternion(yaw_rad: float) -> fm.Quaternion:
    return fm.Quaternion(z=math.sin(0.5 * yaw_rad), w=math.cos(0.5 * yaw_rad))


def pose(x_m: float, y_m: float, yaw_rad: float = 0.0, z_m: float = 0.0) -> fm.Pose:
    return fm.Pose(position=fm.Vector3(x=x_m, y=y_m, z=z_m), orientation=yaw_quaternion(yaw_rad))


def path_poses(time_ns: int, xy_m: np.ndarray) -> fm.PosesInFrame:
    """PosesInFrame in ``map`` along a polyline ``(n, 2)``, each pose heading to the next point."""
    xy = np.asarray(xy_m, dtype=float).reshape(-1, 2)
    yaw = np.zeros(len(xy))
    if len(xy) > 1:
        d = np.diff(xy, axis=0)
        yaw[:-1] = np.arctan2(d[:, 1], d[:, 0])
        yaw[-1] = yaw[-2]
    qz, qw = np.sin(0.5 * yaw).tolist(), np.cos(0.5 * yaw).tolist()
    poses = [
        fm.Pose(position=fm.Vector3(x=x, y=y), orientation=fm.Quaternion(z=z, w=w))
        for (x, y), z, w in zip(xy.tolist(), qz, qw, strict=True)
    ]
    return fm.PosesInFrame(timestamp=stamp(time_ns), frame_id=cv.MAP_FRAME, poses=poses)


def laser_scan(
    time_ns: int,
    angles_rad: np.ndarray,
    ranges_m: np.ndarray,
    max_range_m: float,
    robot_yaw_rad: float,
    intensities: np.ndarray | None = None,
) -> fm.LaserScan:
    """LaserScan in ``lidar`` from world-frame, uniformly spaced beams; misses become ``+inf``."""
    rel = np.unwrap(np.asarray(angles_rad, dtype=float) - robot_yaw_rad)
    ranges = np.asarray(ranges_m, dtype=float)
    if rel.shape != ranges.shape or rel.ndim != 1 or len(rel) == 0:
        raise ValueError(f"angles {rel.shape} and ranges {ranges.shape}: need equal 1-D, n > 0")
    if len(rel) > 2 and np.ptp(np.diff(rel)) > 1e-6:
        raise ValueError("LaserScan needs uniformly spaced beam angles")
    ranges = np.where(np.isfinite(ranges) & (ranges <= max_range_m), ranges, np.inf)
    start = (float(rel[0]) + math.pi) % (2 * math.pi) - math.pi
    return fm.LaserScan(
        timestamp=stamp(time_ns),
        frame_id=cv.LIDAR_FRAME,
        pose=pose(0.0, 0.0),
        start_angle=start,
        end_angle=start + float(rel[-1] - rel[0]),
        ranges=ranges.tolist(),
        intensities=None if intensities is None else np.asarray(intensities, float).tolist(),
    )


def rgba_grid(time_ns: int, rgba: np.ndarray, resolution_m: float) -> fm.Grid:
    """Grid in ``map`` with cell (0, 0) at the origin: columns along x, rows along y."""
    cols = rgba.shape[1]
    return fm.Grid(
        timestamp=stamp(time_ns),
        frame_id=cv.MAP_FRAME,
        pose=pose(0.0, 0.0),
        column_count=cols,
        cell_size=fm.Vector2(x=resolution_m, y=resolution_m),
        row_stride=4 * cols,
        cell_stride=4,
        fields=_RGBA_FIELDS,
        data=np.ascontiguousarray(rgba, dtype=np.uint8).tobytes(),
    )


def _label(x_m: float, y_m: float, z_m: float, text: str) -> fm.TextPrimitive:
    return fm.TextPrimitive(
        pose=pose(x_m, y_m, z_m=z_m),
        billboard=True,
        font_size=14.0,
        scale_invariant=True,
        color=_WHITE,
        text=text,
    )


def frontier_update(
    time_ns: int, frontiers: Sequence[tuple[int, float, float, str, bool]]
) -> fm.SceneUpdate:
    """Delete every entity on the topic, then one ``frontier/<id>`` (sphere + text) each."""
    ts = stamp(time_ns)
    entities = []
    for fid, x_m, y_m, label, chosen in frontiers:
        size = 0.7 if chosen else 0.4
        sphere = fm.SpherePrimitive(
            pose=pose(x_m, y_m, z_m=0.3),
            size=fm.Vector3(x=size, y=size, z=size),
            color=_CHOSEN if chosen else _CANDIDATE,
        )
        entities.append(
            fm.SceneEntity(
                timestamp=ts,
                frame_id=cv.MAP_FRAME,
                id=f"frontier/{int(fid)}",
                metadata=[fm.KeyValuePair(key="chosen", value=str(bool(chosen)).lower())],
                spheres=[sphere],
                texts=[_label(x_m, y_m, 0.8, label or f"F{fid}")],
            )
        )
    deletion = fm.SceneEntityDeletion(timestamp=ts, type=fm.SceneEntityDeletionType.All)
    return fm.SceneUpdate(deletions=[deletion], entities=entities)


def goal_update(time_ns: int, x_m: float, y_m: float) -> fm.SceneUpdate:
    """One entity ``goal``: a magenta cube labelled "goal"."""
    cube = fm.CubePrimitive(
        pose=pose(x_m, y_m, z_m=0.3), size=fm.Vector3(x=0.6, y=0.6, z=0.6), color=_GOAL
    )
    entity = fm.SceneEntity(
        timestamp=stamp(time_ns),
        frame_id=cv.MAP_FRAME,
        id="goal",
        cubes=[cube],
        texts=[_label(x_m, y_m, 0.9, "goal")],
    )
    return fm.SceneUpdate(entities=[entity])
