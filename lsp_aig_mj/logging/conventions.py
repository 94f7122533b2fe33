"""What the MCAP writer and reader agree on: topics, frames, time, map colours, metadata.

One time base: simulation seconds, stored as integer nanoseconds from 0, are
every message's MCAP log time *and* its ``timestamp`` field. Frames: ``map``
(the grid frame of :mod:`lsp_aig_mj.grid`) -> ``base_link`` -> ``lidar``.

Map cells are coloured through one lookup table, indexed by
``(occupancy + 1) * 5 + (semantic + 1)``; the reader inverts it to get the
occupancy (and, for free cells, the class) back from a logged Grid.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

import numpy as np

from lsp_aig_mj.grid import CLASS_RGBA

MAP_FRAME, BASE_FRAME, LIDAR_FRAME, CAMERA_FRAME = "map", "base_link", "lidar", "camera_topdown"

TOPIC_TF, TOPIC_ODOM, TOPIC_SCAN, TOPIC_MAP = "/tf", "/odom", "/scan", "/map"
TOPIC_PLAN, TOPIC_TRAJECTORY = "/plan", "/trajectory"
TOPIC_FRONTIERS, TOPIC_GOAL, TOPIC_EVENTS = "/frontiers", "/goal", "/events"
TOPIC_DECISIONS, TOPIC_IMAGE = "/decisions", "/camera/topdown"

METADATA_RUN, METADATA_OUTCOME = "run", "outcome"
DECISION_SCHEMA_NAME = "lsp_aig_mj.Decision"
DECISION_JSON_SCHEMA = {
    "type": "object",
    "properties": {
        "time_s": {"type": "number"},
        "frontier_id": {"type": "integer"},
        "x_m": {"type": "number"},
        "y_m": {"type": "number"},
        "values": {"type": "object", "additionalProperties": {"type": ["number", "null"]}},
    },
    "required": ["time_s", "frontier_id", "x_m", "y_m"],
}

UNKNOWN_RGBA = (128, 128, 128, 90)
"""Unknown cells: translucent grey."""
OCCUPIED_RGBA = (28, 28, 32, 255)
"""Occupied cells: near black, whatever their class."""
FREE_UNCLASSIFIED_RGBA = (232, 232, 232, 255)
"""Free cells whose class has not been seen: light grey."""


def _build_map_lut() -> np.ndarray:
    lut = np.zeros((15, 4), dtype=np.uint8)
    lut[0:5] = UNKNOWN_RGBA
    lut[5] = FREE_UNCLASSIFIED_RGBA
    lut[6:10] = np.round(CLASS_RGBA * 255).astype(np.uint8)
    lut[6:10, 3] = 255
    lut[10:15] = OCCUPIED_RGBA
    lut.setflags(write=False)
    return lut


MAP_LUT = _build_map_lut()
"""``(15, 4)`` uint8 RGBA per ``(occupancy + 1) * 5 + (semantic + 1)``."""


def map_to_rgba(occupancy: np.ndarray, semantic: np.ndarray) -> np.ndarray:
    """``(rows, cols, 4)`` uint8: unknown translucent grey, occupied dark, free by class.

    ``semantic`` -1 (class not seen) on a free cell gives light grey; out-of-range
    codes are clipped into the table rather than raising.
    """
    occ = np.asarray(occupancy, dtype=np.int8)
    sem = np.asarray(semantic, dtype=np.int8)
    if occ.shape != sem.shape or occ.ndim != 2:
        raise ValueError(f"occupancy {occ.shape} and semantic {sem.shape} must be equal 2-D shapes")
    index = (occ + np.int8(1)) * np.int8(5) + sem + np.int8(1)
    return MAP_LUT.take(index, axis=0, mode="clip")


def rgba_to_map(rgba: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Invert :func:`map_to_rgba`: ``(occupancy, semantic)`` int8, or None for foreign colours.

    The semantic class comes back for free cells only (-1 elsewhere).
    """
    packed = np.ascontiguousarray(rgba, dtype=np.uint8).view(np.uint32)[..., 0]
    codes = np.ascontiguousarray(MAP_LUT[[0, 5, 6, 7, 8, 9, 10]]).view(np.uint32)[:, 0]
    occ_of = np.array([-1, 0, 0, 0, 0, 0, 1], dtype=np.int8)
    sem_of = np.array([-1, -1, 0, 1, 2, 3, -1], dtype=np.int8)
    order = np.argsort(codes)
    pos = np.searchsorted(codes[order], packed).clip(0, len(codes) - 1)
    if not np.array_equal(codes[order][pos], packed):
        return None
    return occ_of[order][pos], sem_of[order][pos]


def seconds_to_ns(time_s: float) -> int:
    """Sim seconds (>= 0) -> integer nanoseconds, the MCAP log time."""
    if not time_s >= 0.0:
        raise ValueError(f"sim time must be >= 0 s, got {time_s}")
    return round(time_s * 1e9)


def metadata_strings(values: Mapping[str, Any]) -> dict[str, str]:
    """MCAP metadata is str -> str: strings are kept, anything else is stored as JSON."""
    return {str(k): v if isinstance(v, str) else json.dumps(v) for k, v in values.items()}


def parse_metadata_values(values: Mapping[str, str]) -> dict[str, Any]:
    """Undo :func:`metadata_strings` as far as possible: JSON numbers, bools, lists, null.

    A string that happens to read as JSON (``"true"``, ``"12"``) comes back typed.
    """
    out: dict[str, Any] = {}
    for key, text in values.items():
        try:
            out[key] = json.loads(text)
        except ValueError:
            out[key] = text
    return out
