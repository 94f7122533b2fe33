"""Edge lengths of the LSP-GNN input graph (:mod:`lsp_aig_mj.learning.graph`, steps 4-5).

Subgoal nodes join their geodesically nearest skeleton vertex through observed
free space (:func:`attach_subgoals`); every node joins the goal node with its
optimistic goal distance through the naive planner's grid (:func:`goal_edge_lengths`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from lsp_aig_mj.mapping.partial_map import PartialMap
from lsp_aig_mj.planning.distances import (
    PlanningGrid,
    attach_cell,
    field_at_cells,
    make_planning_grid,
)
from lsp_aig_mj.planning.fields import field_cells
from lsp_aig_mj.planning.geodesic import Search, bounding_box, in_grid

_OFFSETS = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]
_NEIGHBOURHOOD = np.array([(0, 0), *_OFFSETS], dtype=np.int64)
_NB_R = _NEIGHBOURHOOD[:, 0].copy()
_NB_C = _NEIGHBOURHOOD[:, 1].copy()
_SQRT2 = math.sqrt(2.0)


def goal_edge_lengths(
    partial_map: PartialMap,
    node_rc: np.ndarray,
    node_xy: np.ndarray,
    inflation_m: float,
    planning_grid: PlanningGrid | None,
) -> np.ndarray:
    """Step 5: length (cells) of each non-goal node's edge to the goal node (the last node).

    The optimistic goal distance through the inflated partial map, or the straight
    line where that field does not reach.
    """
    res = partial_map.resolution_m
    occ = partial_map.occupancy
    euclid = np.linalg.norm(node_xy[:-1] - node_xy[-1], axis=1) / res
    if len(node_rc) == 1:
        return euclid
    if (
        planning_grid is None
        or planning_grid.occupancy is not occ
        or (planning_grid.inflation_m != inflation_m)
    ):
        planning_grid = make_planning_grid(occ, res, inflation_m)
    geo = _goal_distances(planning_grid, node_rc[-1], node_rc[:-1])
    return np.where(np.isfinite(geo), geo, euclid)


def attach_subgoals(
    free: np.ndarray, vert_rc: np.ndarray, sub_rc: np.ndarray
) -> list[tuple[int, float]]:
    """For each subgoal cell, (nearest vertex, distance in cells) through ``free`` cells.

    One multi-source MCP from all vertices that stops once every free neighbour
    of every subgoal is settled (subgoals usually lie a few cells from a vertex).
    A subgoal's distance is the least ``cost + step`` over itself and its neighbours
    (the first in :data:`_NEIGHBOURHOOD` order on a tie), its vertex the start of that
    cell's MCP traceback; with no such cell, the Euclidean-nearest vertex.
    """
    near = (sub_rc[:, None, :] + _NEIGHBOURHOOD[1:][None]).reshape(-1, 2)
    near = near[in_grid(near, free.shape)]
    near = near[free[near[:, 0], near[:, 1]]]
    cum = np.full(free.shape, np.inf)
    search = None
    if len(near):
        # MCP_Geometric(where(free | vertex, 1, inf)).find_costs(vertices, ends): same
        # costs and the same sources by traceback, over the free cells' box.
        ends = np.unique(np.ravel_multi_index(near.T, free.shape))  # sorted (row, column)
        ends = np.stack(np.unravel_index(ends, free.shape), axis=1)
        (r0, r1), (c0, c1) = bounding_box(free, vert_rc)
        corner = np.array([r0, c0])
        search = Search(free[r0:r1, c0:c1], vert_rc - corner, ends - corner)
        cum[r0:r1, c0:c1] = search.costs
    vertex_of = np.full(free.shape, -1, np.int64)
    vertex_of[vert_rc[:, 0], vert_rc[:, 1]] = np.arange(len(vert_rc))
    best, best_rc = _least_neighbour(cum, np.ascontiguousarray(sub_rc, np.int64))
    out = []
    for k, (r, c) in enumerate(sub_rc.tolist()):
        if search is not None and np.isfinite(best[k]):
            sr, sc = search.source(best_rc[k] - corner)
            out.append((int(vertex_of[sr + r0, sc + c0]), float(best[k])))
        else:
            d = np.hypot(vert_rc[:, 0] - r, vert_rc[:, 1] - c)
            i = int(np.argmin(d))
            out.append((i, float(d[i])))
    return out


@njit(cache=True)
def _least_neighbour(cum, cells):
    """Per cell the least ``cum[n] + step`` over the cell itself (step 0) and its
    8 neighbours, in :data:`_NEIGHBOURHOOD` order (the first on a tie), and that ``n``."""
    rows, cols = cum.shape
    best = np.full(cells.shape[0], np.inf)
    best_rc = np.zeros((cells.shape[0], 2), np.int64)
    for i in range(cells.shape[0]):
        for m in range(9):
            rr, cc = cells[i, 0] + _NB_R[m], cells[i, 1] + _NB_C[m]
            if 0 <= rr < rows and 0 <= cc < cols:
                step = 0.0 if m == 0 else (_SQRT2 if _NB_R[m] != 0 and _NB_C[m] != 0 else 1.0)
                d = cum[rr, cc] + step
                if d < best[i]:
                    best[i] = d
                    best_rc[i, 0], best_rc[i, 1] = rr, cc
    return best, best_rc


def _goal_distances(grid: PlanningGrid, goal_rc: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """Optimistic goal distance (cells) of each cell: unknown counted free, inflated walls
    blocked; cells in the inflation band are entered by a step or attached (``inf``: not
    reached). The field is kept whole between calls and repaired where the grid changed
    (:mod:`~lsp_aig_mj.planning.fields`)."""
    goal = (int(goal_rc[0]), int(goal_rc[1]))
    trav, passable = grid.optimistic_traversable, grid.passable
    start = attach_cell(trav, passable, goal)
    if start is None:
        return np.full(len(cells), np.inf)
    field = field_cells(trav, np.array([start[0]]), resume="goal, optimistic") + start[1]
    out = field_at_cells(field, cells)
    for i in np.flatnonzero(~np.isfinite(out)).tolist():
        attached = attach_cell(trav, passable, tuple(cells[i]))
        if attached is not None:
            out[i] = field[attached[0]] + attached[1]
    return out
