"""The robot's partial semantic occupancy map, built from scans only."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lsp_aig_mj.grid import FREE, OCCUPIED, RESOLUTION_M, UNKNOWN, WALL, in_bounds, xy_to_cell

UNKNOWN_CLASS = -1
"""Semantic value of a cell whose class the sensor has not seen yet."""


@dataclass
class Scan:
    """One semantic lidar sweep in the map frame.

    ``angles_rad`` are world-frame beam directions; ``ranges_m`` are ``inf`` for
    beams that hit nothing within ``max_range_m``; ``hit_class`` is the semantic
    class of what each beam hit (-1 on a miss). ``floor_xy_m`` / ``floor_class``
    are the points where the downward rings met the floor and the class they saw.
    """

    time_s: float
    origin_xy_m: np.ndarray
    angles_rad: np.ndarray
    ranges_m: np.ndarray
    hit_class: np.ndarray
    max_range_m: float
    floor_xy_m: np.ndarray
    floor_class: np.ndarray


class PartialMap:
    """Occupancy (unknown -1 / free 0 / occupied 1) and semantic class per cell.

    ``version`` increases whenever a cell changes, so planners can tell when to
    replan.
    """

    def __init__(self, shape_cells: tuple[int, int], resolution_m: float = RESOLUTION_M):
        self.resolution_m = float(resolution_m)
        self.occupancy = np.full(shape_cells, UNKNOWN, dtype=np.int8)
        self.semantic = np.full(shape_cells, UNKNOWN_CLASS, dtype=np.int8)
        self.version = 0
        self._steps_cache: tuple[float, np.ndarray] | None = None

    @property
    def shape(self) -> tuple[int, int]:
        return self.occupancy.shape

    @property
    def free(self) -> np.ndarray:
        return self.occupancy == FREE

    @property
    def observed(self) -> np.ndarray:
        return self.occupancy != UNKNOWN

    def copy(self) -> PartialMap:
        other = PartialMap(self.shape, self.resolution_m)
        other.occupancy = self.occupancy.copy()
        other.semantic = self.semantic.copy()
        other.version = self.version
        return other

    def _beam_steps(self, max_range_m: float) -> np.ndarray:
        if self._steps_cache is None or self._steps_cache[0] != max_range_m:
            step_m = 0.5 * self.resolution_m
            self._steps_cache = (max_range_m, np.arange(0.0, max_range_m, step_m))
        return self._steps_cache[1]

    def update(self, scan: Scan) -> bool:
        """Carve free space along every beam, mark hits occupied, record classes.

        Vectorised over beams and samples (no Python loop per ray). Returns
        whether any cell changed.
        """
        changed = False
        shape = self.shape
        res = self.resolution_m
        steps = self._beam_steps(scan.max_range_m)
        dirs = np.stack([np.cos(scan.angles_rad), np.sin(scan.angles_rad)], -1)
        reach = np.where(np.isfinite(scan.ranges_m), scan.ranges_m - 1e-3, scan.max_range_m)
        # Free space: samples strictly before each beam's hit.
        keep = steps[None, :] < reach[:, None]
        pts = scan.origin_xy_m[None, None, :] + steps[None, :, None] * dirs[:, None, :]
        cells = xy_to_cell(pts[keep], res)
        cells = cells[in_bounds(cells, shape)]
        changed |= self._set(cells, FREE, only_unknown=True)
        # Hits: nudge the point into the surface it touched.
        hit = np.isfinite(scan.ranges_m)
        if hit.any():
            hit_xy = scan.origin_xy_m + (scan.ranges_m[hit, None] + 1e-3) * dirs[hit]
            hit_cells = xy_to_cell(hit_xy, res)
            ok = in_bounds(hit_cells, shape)
            hit_cells, cls = hit_cells[ok], scan.hit_class[hit][ok]
            wall = cls == WALL
            changed |= self._set(hit_cells[wall], OCCUPIED, only_unknown=False)
            changed |= self._set_class(hit_cells[wall], cls[wall])
        # Floor classes seen by the downward rings; seen floor is free space too.
        if len(scan.floor_xy_m):
            fcells = xy_to_cell(scan.floor_xy_m, res)
            ok = in_bounds(fcells, shape) & (scan.floor_class != WALL) & (scan.floor_class >= 0)
            fcells, fcls = fcells[ok], scan.floor_class[ok]
            # A point exactly on a patch edge can round into the wall cell next to it.
            on_floor = self.occupancy[fcells[:, 0], fcells[:, 1]] != OCCUPIED
            fcells, fcls = fcells[on_floor], fcls[on_floor]
            changed |= self._set(fcells, FREE, only_unknown=True)
            changed |= self._set_class(fcells, fcls)
        if changed:
            self.version += 1
        return changed

    def _set(self, cells: np.ndarray, value: int, only_unknown: bool) -> bool:
        if len(cells) == 0:
            return False
        r, c = cells[:, 0], cells[:, 1]
        current = self.occupancy[r, c]
        sel = current == UNKNOWN if only_unknown else current != value
        if not sel.any():
            return False
        self.occupancy[r[sel], c[sel]] = value
        return True

    def _set_class(self, cells: np.ndarray, classes: np.ndarray) -> bool:
        if len(cells) == 0:
            return False
        r, c = cells[:, 0], cells[:, 1]
        sel = self.semantic[r, c] != classes
        if not sel.any():
            return False
        self.semantic[r[sel], c[sel]] = classes[sel]
        return True

    def reveal(
        self, mask: np.ndarray, known_occupancy: np.ndarray, known_semantic: np.ndarray
    ) -> bool:
        """Copy the known map into the cells of ``mask`` (the map room shows the whole map)."""
        occ = np.where(known_occupancy, OCCUPIED, FREE).astype(np.int8)
        new_occ = np.where(mask, occ, self.occupancy)
        new_sem = np.where(mask, known_semantic.astype(np.int8), self.semantic)
        changed = not (
            np.array_equal(new_occ, self.occupancy) and np.array_equal(new_sem, self.semantic)
        )
        if changed:
            self.occupancy, self.semantic = new_occ, new_sem
            self.version += 1
        return changed
