"""The robot's partial semantic occupancy map, built from scans only."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lsp_aig_mj.grid import FREE, OCCUPIED, RESOLUTION_M, UNKNOWN, WALL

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

    def linear_cells(self, x_m: np.ndarray, y_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Flat cell indices of metric points, and which points lie on the grid.

        The hot-path twin of :func:`lsp_aig_mj.grid.xy_to_cell` (same convention):
        separate x/y arrays and flat indices avoid building ``(n, 2)`` arrays.
        """
        rows, cols = self.shape
        u = x_m / self.resolution_m
        v = y_m / self.resolution_m
        ok = (u >= 0) & (v >= 0) & (u < cols) & (v < rows)
        return v[ok].astype(np.int64) * cols + u[ok].astype(np.int64), ok

    def update(self, scan: Scan) -> bool:
        """Carve free space along every beam, mark hits occupied, record classes.

        Vectorised over beams and samples (no Python loop per ray); samples are
        half a cell apart. Returns whether any cell changed.
        """
        occ = self.occupancy.reshape(-1)
        sem = self.semantic.reshape(-1)
        steps = self._beam_steps(scan.max_range_m)
        dx, dy = np.cos(scan.angles_rad), np.sin(scan.angles_rad)
        hit = np.isfinite(scan.ranges_m)
        reach = np.where(hit, scan.ranges_m - 1e-3, scan.max_range_m)
        ox, oy = scan.origin_xy_m
        # Free space: samples strictly before each beam's hit.
        keep = steps[None, :] < reach[:, None]
        idx, _ = self.linear_cells(
            (ox + np.outer(dx, steps))[keep], (oy + np.outer(dy, steps))[keep]
        )
        changed = _assign(occ, idx, FREE, only_unknown=True)
        # Hits: nudge the point into the wall face it touched.
        wall = hit & (scan.hit_class == WALL)
        if wall.any():
            r = scan.ranges_m[wall] + 1e-3
            idx, _ = self.linear_cells(ox + r * dx[wall], oy + r * dy[wall])
            changed |= _assign(occ, idx, OCCUPIED, only_unknown=False)
            changed |= _assign(sem, idx, WALL, only_unknown=False)
        # Floor classes seen by the downward rings; seen floor is free space too.
        if len(scan.floor_xy_m):
            idx, ok = self.linear_cells(scan.floor_xy_m[:, 0], scan.floor_xy_m[:, 1])
            cls = scan.floor_class[ok]
            # A point exactly on a patch edge can round into the wall cell next to it.
            floor = (cls != WALL) & (cls >= 0) & (occ[idx] != OCCUPIED)
            idx, cls = idx[floor], cls[floor]
            changed |= _assign(occ, idx, FREE, only_unknown=True)
            changed |= _assign(sem, idx, cls, only_unknown=False)
        if changed:
            self.version += 1
        return changed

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


def _assign(flat: np.ndarray, idx: np.ndarray, value, only_unknown: bool) -> bool:
    """``flat[idx] = value`` (only where still unknown, if asked); whether anything changed."""
    if len(idx) == 0:
        return False
    current = flat[idx]
    sel = current == UNKNOWN if only_unknown else current != value
    if not sel.any():
        return False
    flat[idx[sel]] = value if np.isscalar(value) else value[sel]
    return True
