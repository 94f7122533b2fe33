"""The project's own small map in the map_server format: ``scenarios/maps/office.*``.

``python -m lsp_aig_mj.worlds.office_map OUT_DIR`` writes ``office.yaml``,
``office.pgm`` (trinary: 254 floor, 0 wall, 205 unknown outside the building: with
``free_thresh: 0.196`` its occupancy 1 - 205/255 = 0.19608 lies above it) and
``office_labels.png`` (one red and one blue room). A 24 m x 16 m image at 0.05 m: a
corridor with three rooms on each side, a lobby at its east end with two pillars and
specks of noise, a passage between two north rooms, and a walled closet nobody can
enter (an unreachable floor island), so the fixture exercises what real maps need.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

RESOLUTION_M = 0.05
SIZE_M = (24.0, 16.0)
ORIGIN = (-2.0, -1.5, 0.0)
WALL_M = 0.15
FREE_PX, WALL_PX, UNKNOWN_PX = 254, 0, 205
YAML = """image: office.pgm
labels: office_labels.png
mode: trinary
resolution: 0.05
origin: [-2.0, -1.5, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
"""


def _px(v_m: float) -> int:
    return int(round(v_m / RESOLUTION_M))


def _box(a: np.ndarray, x0: float, y0: float, x1: float, y1: float, value) -> None:
    """Fill ``[x0, x1) x [y0, y1)`` metres from the image's lower-left corner (y up)."""
    h = a.shape[0]
    a[h - _px(y1) : h - _px(y0), _px(x0) : _px(x1)] = value


def _wall(a: np.ndarray, x0: float, y0: float, x1: float, y1: float) -> None:
    """A wall along a horizontal or vertical segment, ``WALL_M`` thick."""
    t = WALL_M / 2
    _box(a, min(x0, x1) - t, min(y0, y1) - t, max(x0, x1) + t, max(y0, y1) + t, WALL_PX)


def draw_office() -> tuple[np.ndarray, np.ndarray]:
    """``(grey, labels)``: the map image (uint8, top row first) and its RGB label image."""
    w, h = _px(SIZE_M[0]), _px(SIZE_M[1])
    grey = np.full((h, w), UNKNOWN_PX, dtype=np.uint8)
    _box(grey, 1.0, 1.0, 23.0, 15.0, FREE_PX)
    for x0, y0, x1, y1 in ((1, 1, 23, 1), (1, 15, 23, 15), (1, 1, 1, 15), (23, 1, 23, 15)):
        _wall(grey, x0, y0, x1, y1)
    for y in (6.4, 9.2):  # the corridor's walls, with a 2 m door per room
        for x0, x1 in ((1.0, 3.0), (5.0, 9.0), (11.0, 15.0), (17.0, 19.0)):
            _wall(grey, x0, y, x1, y)
    for x in (7.0, 13.0, 19.0):
        _wall(grey, x, 1.0, x, 6.4)
        _wall(grey, x, 9.2, x, 15.0)
    _box(grey, 13.0 - WALL_M, 11.0, 13.0 + WALL_M, 13.0, FREE_PX)  # passage, north rooms 2-3
    _box(grey, 2.0, 12.5, 3.6, 14.1, WALL_PX)  # the closet: walls round a floor island
    _box(grey, 2.2, 12.7, 3.4, 13.9, FREE_PX)
    for x, y in ((20.5, 5.0), (20.5, 11.0)):  # lobby pillars
        _box(grey, x, y, x + 0.4, y + 0.4, WALL_PX)
    rng = np.random.default_rng(41)  # noise specks on the lobby floor (one pixel each)
    rows = rng.integers(h - _px(14.0), h - _px(2.0), 12)
    cols = rng.integers(_px(19.5), _px(22.5), 12)
    grey[rows, cols] = WALL_PX
    labels = np.zeros((h, w, 3), dtype=np.uint8)
    labels[grey != UNKNOWN_PX] = (200, 200, 200)
    _box(labels, 7.0, 1.0, 13.0, 6.4, (220, 40, 40))  # the south middle room: red
    _box(labels, 13.0, 9.2, 19.0, 15.0, (40, 60, 220))  # the north east room: blue
    return grey, labels


def write_office_map(folder: str | Path) -> Path:
    """Write the three files into ``folder``; return the YAML's path."""
    from PIL import Image

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    grey, labels = draw_office()
    Image.fromarray(grey).save(folder / "office.pgm")
    Image.fromarray(labels).save(folder / "office_labels.png")
    (folder / "office.yaml").write_text(YAML)
    return folder / "office.yaml"


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python -m lsp_aig_mj.worlds.office_map OUT_DIR")
    print(write_office_map(sys.argv[1]))
