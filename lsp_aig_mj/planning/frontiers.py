"""Frontiers of the partial map and their identity across replans.

A frontier cell is an unknown cell that touches known free space (8-neighbour:
the unknown cells inside a 3x3 dilation of the free cells). Frontier cells are
grouped into 8-connected components; a group's *size* is its number of cells
times the resolution (a length in metres, not its geometric extent), and groups
smaller than ``min_frontier_size_m`` are dropped. A frontier's *subgoal* is its
cell nearest the group's centroid (``get_frontiers`` and ``Frontier.get_frontier_point``
in the lab's ``modules/lsp/lsp/core.py``).

:class:`FrontierTracker` gives frontiers stable ids across replans, so per-
frontier estimates (P_S, R_S, R_E, V_I) can carry over from one replan to the
next.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree
from skimage import measure

from lsp_aig_mj.grid import FREE, RESOLUTION_M, UNKNOWN, cell_to_xy

DEFAULT_MIN_FRONTIER_SIZE_M = 0.8
DEFAULT_MATCH_DISTANCE_M = 1.0


@dataclass(eq=False)
class Frontier:
    """One frontier: a connected group of unknown cells bordering free space.

    ``cells`` is ``(n, 2)`` int64 (row, col); ``subgoal_rc`` is the cell of
    ``cells`` nearest their centroid and ``subgoal_xy_m`` its metric centre;
    ``size_m`` is ``len(cells) * resolution_m``. ``id`` is ``-1`` until a
    :class:`FrontierTracker` assigns one.
    """

    id: int
    cells: np.ndarray
    subgoal_rc: tuple[int, int]
    subgoal_xy_m: np.ndarray
    size_m: float

    @property
    def num_cells(self) -> int:
        return int(len(self.cells))


def frontier_mask(occupancy: np.ndarray) -> np.ndarray:
    """Unknown cells with a free cell among their 8 neighbours."""
    out = np.zeros(occupancy.shape, dtype=bool)
    box = _free_box(occupancy)
    if box is not None:
        out[box] = _frontier_mask(occupancy[box])
    return out


def _frontier_mask(occupancy: np.ndarray) -> np.ndarray:
    """:func:`frontier_mask` by shifted ORs (the 3 x 3 dilation, cells off the grid not free)."""
    free = np.pad(occupancy == FREE, 1)
    near = np.zeros(occupancy.shape, dtype=bool)
    rows, cols = occupancy.shape
    for dr in range(3):
        for dc in range(3):
            near |= free[dr : dr + rows, dc : dc + cols]
    return (occupancy == UNKNOWN) & near


def _free_box(occupancy: np.ndarray) -> tuple[slice, slice] | None:
    """The free cells' bounding box grown by one cell (clipped): it holds every frontier cell."""
    free = occupancy == FREE
    rows = np.flatnonzero(free.any(axis=1))
    if len(rows) == 0:
        return None
    cols = np.flatnonzero(free.any(axis=0))
    r1, c1 = occupancy.shape
    return (slice(max(rows[0] - 1, 0), min(rows[-1] + 2, r1)),
            slice(max(cols[0] - 1, 0), min(cols[-1] + 2, c1)))


def detect_frontiers(
    occupancy: np.ndarray,
    resolution_m: float = RESOLUTION_M,
    min_frontier_size_m: float = DEFAULT_MIN_FRONTIER_SIZE_M,
) -> list[Frontier]:
    """Frontiers of an occupancy grid (free 0 / occupied 1 / unknown -1), ids ``-1``.

    Deterministic: frontiers come in the raster order of their first cell.
    """
    box = _free_box(occupancy)
    if box is None:
        return []
    labels = measure.label(_frontier_mask(occupancy[box]), connectivity=2)
    rows, cols = np.nonzero(labels)
    if len(rows) == 0:
        return []
    lab = labels[rows, cols]
    rows, cols = rows + box[0].start, cols + box[1].start
    order = np.argsort(lab, kind="stable")
    cells_all = np.stack([rows[order], cols[order]], -1).astype(np.int64)
    _, starts, counts = np.unique(lab[order], return_index=True, return_counts=True)
    frontiers = []
    for start, count in zip(starts, counts, strict=True):
        size_m = float(count) * resolution_m
        if size_m + 1e-9 < min_frontier_size_m:
            continue
        cells = cells_all[start : start + count]
        centroid = cells.mean(axis=0)
        sub = cells[int(np.argmin(((cells - centroid) ** 2).sum(axis=1)))]
        subgoal_rc = (int(sub[0]), int(sub[1]))
        frontiers.append(
            Frontier(-1, cells, subgoal_rc, cell_to_xy(subgoal_rc, resolution_m), size_m)
        )
    return frontiers


def frontier_id_map(shape_cells: tuple[int, int], frontiers: list[Frontier]) -> np.ndarray:
    """Grid (int64) holding each frontier cell's frontier id, ``-1`` elsewhere."""
    ids = np.full(shape_cells, -1, dtype=np.int64)
    for f in frontiers:
        ids[f.cells[:, 0], f.cells[:, 1]] = f.id
    return ids


class FrontierTracker:
    """Assigns stable ids to frontiers across replans.

    A new frontier takes the id of the previous frontier it shares most cells
    with; if it shares none, the id of the previous frontier with a cell nearest
    to one of its cells, when that is within ``match_distance_m``; otherwise a
    fresh id. Each previous id goes to at most one new frontier (when a frontier
    splits, the part with the largest overlap keeps the id). Ids are never reused.
    Only the last replan's frontiers are remembered.
    """

    def __init__(
        self,
        match_distance_m: float = DEFAULT_MATCH_DISTANCE_M,
        resolution_m: float = RESOLUTION_M,
    ):
        self.match_distance_m = float(match_distance_m)
        self.resolution_m = float(resolution_m)
        self.reset()

    def reset(self) -> None:
        """Forget all frontiers (start of a trial); ids restart from 0."""
        self._next_id = 0
        self._prev_cells = np.zeros((0, 2), dtype=np.int64)
        self._prev_owner = np.zeros(0, dtype=np.int64)
        self._tree: cKDTree | None = None

    def update(self, frontiers: list[Frontier]) -> list[Frontier]:
        """Copies of ``frontiers`` (same order) with tracked ids; remembers them."""
        candidates = self._candidates(frontiers)
        # Greedy: best score first, ties broken by new index then old id.
        candidates.sort(key=lambda c: (-c[0], -c[1], c[2], c[3]))
        assigned: dict[int, int] = {}
        taken: set[int] = set()
        for _, _, new_index, old_id in candidates:
            if new_index in assigned or old_id in taken:
                continue
            assigned[new_index] = old_id
            taken.add(old_id)
        out = []
        for i, f in enumerate(frontiers):
            if i in assigned:
                fid = assigned[i]
            else:
                fid = self._next_id
                self._next_id += 1
            out.append(dataclasses.replace(f, id=fid))
        self._remember(out)
        return out

    def _candidates(self, frontiers: list[Frontier]) -> list[tuple[float, float, int, int]]:
        """(overlap cells, -distance in cells, new index, old id) for every plausible match."""
        if self._tree is None or not frontiers:
            return []
        limit_cells = self.match_distance_m / self.resolution_m
        found = []
        cells = np.concatenate([f.cells for f in frontiers])
        dist_all, idx_all = self._tree.query(cells, k=1, distance_upper_bound=limit_cells + 1e-9)
        starts = np.cumsum([0] + [f.num_cells for f in frontiers])
        for i in range(len(frontiers)):
            dist, idx = dist_all[starts[i] : starts[i + 1]], idx_all[starts[i] : starts[i + 1]]
            ok = np.isfinite(dist)
            if not ok.any():
                continue
            owners, dist = self._prev_owner[idx[ok]], dist[ok]
            overlap = dist == 0
            if overlap.any():
                ids, counts = np.unique(owners[overlap], return_counts=True)
                found += [(float(n), 0.0, i, int(o)) for o, n in zip(ids, counts, strict=True)]
            else:
                for o in np.unique(owners):
                    found.append((0.0, -float(dist[owners == o].min()), i, int(o)))
        return found

    def _remember(self, frontiers: list[Frontier]) -> None:
        if not frontiers:
            self._tree = None
            return
        self._prev_cells = np.concatenate([f.cells for f in frontiers])
        self._prev_owner = np.concatenate([np.full(f.num_cells, f.id) for f in frontiers])
        self._tree = cKDTree(self._prev_cells)
