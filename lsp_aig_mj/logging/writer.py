"""RunLogger: one trial as Foxglove protobuf messages in one MCAP file (foxglove-sdk).

Topics (schema): ``/tf`` FrameTransforms (map->base_link plus the static
base_link->lidar offset, both in every message), ``/odom`` Odometry (pose in
``map``, velocities in ``base_link``), ``/scan`` LaserScan (``lidar``), ``/map``
Grid (RGBA cells), ``/plan`` and ``/trajectory`` PosesInFrame, ``/frontiers``
and ``/goal`` SceneUpdate, ``/events`` Log (``name`` = event kind),
``/decisions`` JSON (schema ``lsp_aig_mj.Decision``), ``/camera/topdown``
CompressedImage. Metadata records: ``run`` (at open) and ``outcome`` (at
:meth:`RunLogger.finish`, or ``termination: exception`` when the ``with`` block
raised). Time base, frames and colours: :mod:`lsp_aig_mj.logging.conventions`.

Each logger owns a private ``foxglove.Context``, so several can be open in one
process. The file is complete once closed; chunks are also flushed every
``flush_every_s`` sim seconds, so a killed process leaves a readable prefix.
With ``live_port`` the same context also feeds foxglove-sdk's WebSocket server on
127.0.0.1 (Foxglove: Open connection -> ``ws://localhost:<port>``), so a viewer
sees the same topics and schemas while the trial runs. It is reached through
:class:`lsp_aig_mj.logging.live.LiveServer`, which also accepts clients that offer
only the older subprotocol name ``foxglove.websocket.v1`` (``@foxglove/ws-protocol``).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import foxglove
import numpy as np
from foxglove import channels as fch
from foxglove import messages as fm
from foxglove.mcap import MCAPWriteOptions

from lsp_aig_mj.logging import conventions as cv
from lsp_aig_mj.logging import messages as msgs
from lsp_aig_mj.logging.conventions import map_to_rgba, metadata_strings, seconds_to_ns
from lsp_aig_mj.logging.live import LiveServer

LIVE_HOST = "127.0.0.1"
"""The live view listens on loopback only."""


def _finite_or_none(value: float) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


class RunLogger:
    """Context manager writing one trial to ``path``; see the module docstring for topics.

    Every ``log_*`` method takes the sim time in seconds first; logging after
    :meth:`close` raises RuntimeError. Not thread-safe: one logger, one thread.
    ``overwrite=False`` refuses to replace an existing file.
    """

    def __init__(
        self,
        path: str | Path,
        metadata: Mapping[str, Any] | None = None,
        *,
        lidar_offset_xyz_m: Sequence[float] = (0.0, 0.0, 0.3),
        overwrite: bool = False,
        flush_every_s: float = 10.0,
        live_port: int | None = None,
    ) -> None:
        self.path = Path(path)
        self.flush_every_s = float(flush_every_s)
        self._closed = True
        self._ctx = ctx = foxglove.Context()
        self._server: LiveServer | None = None
        if live_port is not None:
            self._server = LiveServer(ctx, name="lsp_aig_mj", host=LIVE_HOST, port=int(live_port))
        # Single-threaded zstd: trials run one per worker process, each pinned to one thread.
        options = MCAPWriteOptions(compression_threads=0)
        try:
            self._writer = foxglove.open_mcap(
                self.path, allow_overwrite=overwrite, context=ctx, writer_options=options
            )
        except BaseException:
            if self._server is not None:  # e.g. the file exists: leave no server running
                self._server.stop()
            raise
        self._closed = False
        self._last_flush_s = 0.0
        self._tf = fch.FrameTransformsChannel(cv.TOPIC_TF, context=ctx)
        self._odom = fch.OdometryChannel(cv.TOPIC_ODOM, context=ctx)
        self._scan = fch.LaserScanChannel(cv.TOPIC_SCAN, context=ctx)
        self._map = fch.GridChannel(cv.TOPIC_MAP, context=ctx)
        self._plan = fch.PosesInFrameChannel(cv.TOPIC_PLAN, context=ctx)
        self._traj = fch.PosesInFrameChannel(cv.TOPIC_TRAJECTORY, context=ctx)
        self._frontiers = fch.SceneUpdateChannel(cv.TOPIC_FRONTIERS, context=ctx)
        self._goal = fch.SceneUpdateChannel(cv.TOPIC_GOAL, context=ctx)
        self._events = fch.LogChannel(cv.TOPIC_EVENTS, context=ctx)
        self._image = fch.CompressedImageChannel(cv.TOPIC_IMAGE, context=ctx)
        schema = foxglove.Schema(
            name=cv.DECISION_SCHEMA_NAME,
            encoding="jsonschema",
            data=json.dumps(cv.DECISION_JSON_SCHEMA).encode(),
        )
        self._decisions = foxglove.Channel(
            cv.TOPIC_DECISIONS, schema=schema, message_encoding="json", context=ctx
        )
        self._lidar_xyz_m = tuple(float(v) for v in lidar_offset_xyz_m)
        self._writer.write_metadata(cv.METADATA_RUN, metadata_strings(metadata or {}))
        self._writer.flush()

    # -- lifecycle ---------------------------------------------------------------------------
    def __enter__(self) -> RunLogger:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        try:
            if exc_type is not None and not self._closed:
                error = f"{exc_type.__name__}: {exc}"
                outcome = {"success": False, "termination": "exception", "error": error}
                self._writer.write_metadata(cv.METADATA_OUTCOME, metadata_strings(outcome))
        finally:
            self.close()

    @property
    def closed(self) -> bool:
        return self._closed

    def flush(self) -> None:
        """End the current chunk and write it out (what a killed process keeps)."""
        self._check_open()
        self._writer.flush()

    def finish(self, outcome: Mapping[str, Any]) -> None:
        """Write the ``outcome`` metadata (success, termination, cost_m, ...) and close."""
        self._check_open()
        self._writer.write_metadata(cv.METADATA_OUTCOME, metadata_strings(outcome))
        self.close()

    def close(self) -> None:
        """Write the summary and footer; calling it again does nothing."""
        if not self._closed:
            self._closed = True
            self._writer.close()
            if self._server is not None:
                self._server.stop()
                self._server = None
            # foxglove.Channel (the JSON one) sits in a process-wide registry; drop it.
            registry = getattr(foxglove.channel, "_channels_by_id", {})
            registry.pop(self._decisions.id(), None)

    def _check_open(self) -> None:
        if self._closed:
            raise RuntimeError(f"RunLogger for {self.path} is closed")

    def _now(self, time_s: float) -> int:
        self._check_open()
        time_ns = seconds_to_ns(time_s)
        if self.flush_every_s > 0 and time_s - self._last_flush_s >= self.flush_every_s:
            self._last_flush_s = time_s
            self._writer.flush()
        return time_ns

    # -- robot state and sensing ---------------------------------------------------------------
    def log_pose(
        self,
        time_s: float,
        x_m: float,
        y_m: float,
        yaw_rad: float,
        v_mps: float,
        omega_radps: float,
    ) -> None:
        """``/tf`` (map->base_link, base_link->lidar) and ``/odom`` (velocities in base_link)."""
        t = self._now(time_s)
        ts = msgs.stamp(t)
        position = fm.Vector3(x=x_m, y=y_m, z=0.0)
        rotation = msgs.yaw_quaternion(yaw_rad)
        lx, ly, lz = self._lidar_xyz_m
        base = fm.FrameTransform(
            timestamp=ts,
            parent_frame_id=cv.MAP_FRAME,
            child_frame_id=cv.BASE_FRAME,
            translation=position,
            rotation=rotation,
        )
        lidar = fm.FrameTransform(
            timestamp=ts,
            parent_frame_id=cv.BASE_FRAME,
            child_frame_id=cv.LIDAR_FRAME,
            translation=fm.Vector3(x=lx, y=ly, z=lz),
            rotation=fm.Quaternion(w=1.0),
        )
        self._tf.log(fm.FrameTransforms(transforms=[base, lidar]), log_time=t)
        odom = fm.Odometry(
            timestamp=ts,
            frame_id=cv.MAP_FRAME,
            body_frame_id=cv.BASE_FRAME,
            pose=fm.Pose(position=position, orientation=rotation),
            linear_velocity=fm.Vector3(x=v_mps),
            angular_velocity=fm.Vector3(z=omega_radps),
        )
        self._odom.log(odom, log_time=t)

    def log_scan(
        self,
        time_s: float,
        angles_rad: np.ndarray,
        ranges_m: np.ndarray,
        max_range_m: float,
        robot_yaw_rad: float,
        intensities: np.ndarray | None = None,
    ) -> None:
        """``/scan`` in the ``lidar`` frame from world-frame, uniformly spaced beam angles.

        Misses (non-finite or beyond ``max_range_m``) are written as ``+inf``, the
        ROS "no return" value; Foxglove puts no range limits on a
        foxglove.LaserScan, so they are not drawn. ``intensities`` (e.g. the hit
        class) lets Foxglove colour the points.
        """
        t = self._now(time_s)
        scan = msgs.laser_scan(t, angles_rad, ranges_m, max_range_m, robot_yaw_rad, intensities)
        self._scan.log(scan, log_time=t)

    def log_map(
        self, time_s: float, occupancy: np.ndarray, semantic: np.ndarray, resolution_m: float
    ) -> None:
        """``/map`` Grid in ``map``: cell (0, 0) at the origin, columns along x, rows along y.

        Unknown cells translucent grey, occupied near black, free cells in their
        class colour (grid.CLASS_RGBA; class not seen: light grey).
        """
        t = self._now(time_s)
        grid = msgs.rgba_grid(t, map_to_rgba(occupancy, semantic), resolution_m)
        self._map.log(grid, log_time=t)

    def log_image(self, time_s: float, data: bytes, fmt: str = "png") -> None:
        """``/camera/topdown`` CompressedImage; ``fmt`` is png, jpeg (jpg) or webp."""
        t = self._now(time_s)
        if fmt.lower() not in msgs.IMAGE_FORMATS:
            raise ValueError(f"unsupported image format {fmt!r}")
        image = fm.CompressedImage(
            timestamp=msgs.stamp(t),
            frame_id=cv.CAMERA_FRAME,
            data=bytes(data),
            format=msgs.IMAGE_FORMATS[fmt.lower()],
        )
        self._image.log(image, log_time=t)

    # -- planning ------------------------------------------------------------------------------
    def log_plan(self, time_s: float, path_xy_m: np.ndarray) -> None:
        """``/plan``: the current path ``(n, 2)``, poses heading along it."""
        t = self._now(time_s)
        self._plan.log(msgs.path_poses(t, path_xy_m), log_time=t)

    def log_trajectory(self, time_s: float, xy_m: np.ndarray) -> None:
        """``/trajectory``: the whole chassis trajectory so far (log it at a low rate)."""
        t = self._now(time_s)
        self._traj.log(msgs.path_poses(t, xy_m), log_time=t)

    def log_frontiers(
        self, time_s: float, frontiers: Sequence[tuple[int, float, float, str, bool]]
    ) -> None:
        """``/frontiers``: the full current set, ``(id, x_m, y_m, label, chosen)`` each.

        Each message deletes every entity on the topic, then adds one entity
        ``frontier/<id>`` (sphere, green and larger when chosen, plus the label
        text): the latest message alone is the whole picture.
        """
        t = self._now(time_s)
        self._frontiers.log(msgs.frontier_update(t, frontiers), log_time=t)

    def log_goal(self, time_s: float, x_m: float, y_m: float) -> None:
        """``/goal``: a magenta cube labelled "goal"."""
        t = self._now(time_s)
        self._goal.log(msgs.goal_update(t, x_m, y_m), log_time=t)

    def log_event(self, time_s: float, text: str, level: str = "info", kind: str = "event") -> None:
        """``/events`` Log with ``name`` = ``kind`` (replan, reveal, stuck, recovery, ...)."""
        t = self._now(time_s)
        if level.lower() not in msgs.LEVELS:
            raise ValueError(f"unknown log level {level!r}; use one of {sorted(msgs.LEVELS)}")
        log = fm.Log(
            timestamp=msgs.stamp(t), level=msgs.LEVELS[level.lower()], message=text, name=kind
        )
        self._events.log(log, log_time=t)

    def log_decision(
        self,
        time_s: float,
        frontier_id: int,
        x_m: float,
        y_m: float,
        values: Mapping[str, float] | None = None,
    ) -> None:
        """``/decisions`` JSON: the chosen frontier, with optional numbers (P_S, R_S, V_I, Q...).

        Non-finite values are written as null (strict JSON, which Foxglove parses).
        """
        t = self._now(time_s)
        msg = {
            "time_s": float(time_s),
            "frontier_id": int(frontier_id),
            "x_m": float(x_m),
            "y_m": float(y_m),
            "values": {str(k): _finite_or_none(v) for k, v in (values or {}).items()},
        }
        self._decisions.log(msg, log_time=t)
