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
from lsp_aig_mj.planning.fields import FieldCache, field_cells
from lsp_aig_mj.planning.geodesic import NOT_REACHED, _dijkstra, _source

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
    cache: FieldCache | None = None,
) -> np.ndarray:
    """Step 5: length (cells) of each non-goal node's edge to the goal node (the last node).

    The optimistic goal distance through the inflated partial map, or the straight
    line where that field does not reach; ``cache``: that goal field's, kept between
    calls and repaired where the grid changed (:mod:`~lsp_aig_mj.planning.fields`).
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
    geo = _goal_distances(planning_grid, node_rc[-1], node_rc[:-1], cache)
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
    vertex, dist = _attach(np.ascontiguousarray(free, np.bool_),
                           np.ascontiguousarray(vert_rc, np.int64),
                           np.ascontiguousarray(sub_rc, np.int64))
    out = []
    for k, (r, c) in enumerate(sub_rc.tolist()):
        if vertex[k] >= 0:
            out.append((int(vertex[k]), float(dist[k])))
        else:
            d = np.hypot(vert_rc[:, 0] - r, vert_rc[:, 1] - c)
            i = int(np.argmin(d))
            out.append((i, float(d[i])))
    return out


@njit(cache=True)
def _attach(free, vert_rc, sub_rc):
    """:func:`attach_subgoals`'s search, per subgoal its vertex (``-1``: not reached) and
    distance. The search is ``geodesic.Search(free[box], vertices, ends)`` over the box of
    the free cells and vertices (``MCP_Geometric(where(free | vertex, 1, inf))
    .find_costs(vertices, ends)``: the same costs and the same sources by traceback),
    the ends the free neighbours of the subgoals in raster order."""
    rows, cols = free.shape
    n_sub = sub_rc.shape[0]
    vertex = np.full(n_sub, -1, np.int64)
    dist = np.full(n_sub, np.inf)
    is_end = np.zeros(rows * cols, np.uint8)
    ends = np.int64(0)  # typed, not a literal: _dijkstra compiles once, not per literal
    for i in range(n_sub):
        for m in range(1, 9):
            rr, cc = sub_rc[i, 0] + _NB_R[m], sub_rc[i, 1] + _NB_C[m]
            if 0 <= rr < rows and 0 <= cc < cols and free[rr, cc] and not is_end[rr * cols + cc]:
                is_end[rr * cols + cc] = 1
                ends += 1
    if ends == 0:
        return vertex, dist
    r0, r1, c0, c1 = rows, -1, cols, -1
    for r in range(rows):
        for c in range(cols):
            if free[r, c]:
                r0, r1, c0, c1 = min(r0, r), max(r1, r), min(c0, c), max(c1, c)
    for v in range(vert_rc.shape[0]):
        r0, r1 = min(r0, vert_rc[v, 0]), max(r1, vert_rc[v, 0])
        c0, c1 = min(c0, vert_rc[v, 1]), max(c1, vert_rc[v, 1])
    pcols = c1 - c0 + 3  # the box, padded by a blocked border
    passable = np.zeros((r1 - r0 + 3, pcols), np.uint8)
    group = np.zeros(passable.size, np.int32)
    k = 0
    for r in range(r0, r1 + 1):
        for c in range(c0, c1 + 1):
            passable[r - r0 + 1, c - c0 + 1] = free[r, c]
            if is_end[r * cols + c]:
                k += 1
                group[(r - r0 + 1) * pcols + (c - c0 + 1)] = k
    starts = (vert_rc[:, 0] - r0 + 1) * pcols + (vert_rc[:, 1] - c0 + 1)
    vertex_of = np.full(passable.size, -1, np.int64)
    flat_pass = passable.ravel()
    for v in range(starts.shape[0]):
        flat_pass[starts[v]] = 1
        vertex_of[starts[v]] = v
    cap = np.int64(1024)
    while True:
        cum = np.full(passable.shape, np.inf)
        trace = np.full(passable.shape, NOT_REACHED, np.int8)
        if _dijkstra(passable, starts, group, True, ends, True, cum, trace, cap):
            break
        cap *= 8
    for i in range(n_sub):
        at = -1
        for m in range(9):
            rr, cc = sub_rc[i, 0] + _NB_R[m], sub_rc[i, 1] + _NB_C[m]
            if r0 <= rr <= r1 and c0 <= cc <= c1:
                step = 0.0 if m == 0 else (_SQRT2 if _NB_R[m] != 0 and _NB_C[m] != 0 else 1.0)
                p = (rr - r0 + 1) * pcols + (cc - c0 + 1)
                d = cum.ravel()[p] + step
                if d < dist[i]:
                    dist[i], at = d, p
        if at >= 0:
            vertex[i] = vertex_of[_source(trace, at, pcols)]
    return vertex, dist


def _goal_distances(
    grid: PlanningGrid, goal_rc: np.ndarray, cells: np.ndarray, cache: FieldCache | None
) -> np.ndarray:
    """Optimistic goal distance (cells) of each cell: unknown counted free, inflated walls
    blocked; cells in the inflation band are entered by a step or attached (``inf``: not
    reached). With a ``cache`` the field is repaired from the one it keeps."""
    goal = (int(goal_rc[0]), int(goal_rc[1]))
    trav, passable = grid.optimistic_traversable, grid.passable
    start = attach_cell(trav, passable, goal)
    if start is None:
        return np.full(len(cells), np.inf)
    field = field_cells(trav, np.array([start[0]]), cache=cache) + start[1]
    out = field_at_cells(field, cells)
    for i in np.flatnonzero(~np.isfinite(out)).tolist():
        attached = attach_cell(trav, passable, tuple(cells[i]))
        if attached is not None:
            out[i] = field[attached[0]] + attached[1]
    return out
