"""Value-of-information labels (V_I) from counterfactual reveals (the LSP-AIG paper's V_I label).

While the base LSP policy ``pi`` drives the robot, each labelling step ``t``
asks, for every frontier ``a`` that does not lead to the goal (P_S label 0),
how much better the policy's next primitive step would be if the region behind
``a`` were known::

    v_I(m_t, a) = Q_known(pi(m_t)) - Q_known(pi(m_t U a))
    Q_known(step) = step length + known-map goal distance from the step's end

*One step* is :data:`STEP_M` metres of travel along the plan's path (less when
the path is shorter). ``m_t U a`` is a copy of the partial map with the region
behind ``a`` revealed from the known map: the regions of
:func:`~lsp_aig_mj.learning.labels.label_frontiers_and_regions` grown by
:func:`~lsp_aig_mj.learning.labels.region_reveal_mask`, or the whole map when
the region holds a map-room cell (entering the map room reveals everything).

``V_I(a, t)`` sums ``v_I(a, t')`` over the rest of the trajectory while the
tracked frontier id ``a`` stays present (an id that disappears stops
accumulating). Labelling steps need not lie exactly one step apart (replans
also fire on events; ``label_every`` skips some), so each ``v_I`` counts in
proportion to the travel until the next replan: ``V_I(a, t) = sum_{t' >= t}
v_I(a, t') * ds(t') / STEP_M``, the plain sum when replans are STEP_M apart.
A replan that is not labelled holds the last value; one whose goal is in known
space (or that failed) contributes 0. Distances are metres.
"""

from __future__ import annotations

import copy
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from lsp_aig_mj.grid import xy_to_cell
from lsp_aig_mj.learning.graph import GraphCache, PartialMapGraph, build_graph
from lsp_aig_mj.learning.labels import (
    FrontierLabels,
    FrontierRegions,
    LabelCache,
    known_planning_grid,
    label_frontiers_and_regions,
    region_reveal_mask,
)
from lsp_aig_mj.mapping.partial_map import PartialMap
from lsp_aig_mj.planning.base import Plan
from lsp_aig_mj.planning.distances import DEFAULT_INFLATION_M, field_from_cell
from lsp_aig_mj.worlds import World

STEP_M = 2.0
"""One primitive step of the policy: this much travel along its plan's path (metres)."""

MIN_REGION_CELLS = 12
"""Frontiers whose region behind has fewer unknown traversable cells get v_I = 0 unevaluated."""


def step_end(path_xy_m: np.ndarray, step_m: float = STEP_M) -> tuple[np.ndarray, float]:
    """The point ``step_m`` along a polyline (its end if shorter) and the length travelled."""
    path = np.asarray(path_xy_m, dtype=float).reshape(-1, 2)
    if len(path) == 0:
        raise ValueError("an empty path has no step")
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    if arc[-1] <= step_m:
        return path[-1].copy(), float(arc[-1])
    i = int(np.searchsorted(arc, step_m, side="right")) - 1
    frac = (step_m - arc[i]) / seg[i]
    return path[i] + frac * (path[i + 1] - path[i]), float(step_m)


class KnownGoalCost:
    """Known-map geodesic goal distance (inflated known map, computed once per world).

    Cells the field does not reach (walls, the inflation band) take the value of
    the nearest reached cell plus the straight-line distance to it; points are
    interpolated bilinearly between cell centres.
    """

    def __init__(
        self,
        known_occupancy: np.ndarray,
        goal_xy_m,
        resolution_m: float,
        inflation_m: float = DEFAULT_INFLATION_M,
    ):
        self.resolution_m = float(resolution_m)
        grid = known_planning_grid(known_occupancy, resolution_m, inflation_m)
        goal = tuple(int(v) for v in xy_to_cell(np.asarray(goal_xy_m, float)[:2], resolution_m))
        cells = field_from_cell(grid.known_traversable, grid.passable, goal)
        reached = np.isfinite(cells)
        if not reached.any():
            raise ValueError("the goal is not reachable in the known map")
        gap, (ir, ic) = ndimage.distance_transform_edt(~reached, return_indices=True)
        self.field_m = (cells[ir, ic] + gap) * self.resolution_m

    def goal_distance_m(self, xy_m) -> float:
        rc = np.asarray(xy_m, float)[:2][::-1] / self.resolution_m - 0.5
        return float(ndimage.map_coordinates(self.field_m, rc.reshape(2, 1), order=1,
                                             mode="nearest")[0])

    def step_cost_m(self, path_xy_m: np.ndarray, step_m: float = STEP_M) -> float:
        """``Q_known``: length of the path's first step + goal distance from where it ends."""
        end, length = step_end(path_xy_m, step_m)
        return length + self.goal_distance_m(end)


def reveal_mask(
    regions: FrontierRegions,
    index: int,
    occupancy: np.ndarray,
    map_room: np.ndarray | None,
    known_occupancy: np.ndarray | None = None,
) -> np.ndarray:
    """Cells to reveal for the ``index``-th frontier: its region (+ the faces of its
    walls, given ``known_occupancy``; see
    :func:`~lsp_aig_mj.learning.labels.region_reveal_mask`), or all when it holds a
    cell of ``map_room`` (boolean mask, or ``None`` in worlds without one)."""
    region = regions.mask(index)
    if map_room is not None and bool((region & map_room).any()):
        return np.ones(occupancy.shape, dtype=bool)
    return region_reveal_mask(region, occupancy, known_occupancy=known_occupancy)


@contextmanager
def planner_state_kept(planner) -> Iterator[None]:
    """Run counterfactual ``plan`` calls without disturbing the planner's trial state
    (frontier tracker, carried estimates, set-aside frontiers are restored after)."""
    tracker = getattr(planner, "tracker", None)
    saved_tracker = copy.deepcopy(vars(tracker)) if tracker is not None else None
    saved = {k: copy.copy(getattr(planner, k)) for k in ("estimates", "set_aside_ids")
             if hasattr(planner, k)}
    try:
        yield
    finally:
        if tracker is not None:
            planner.tracker = tracker
            vars(tracker).clear()
            vars(tracker).update(saved_tracker)
        for k, v in saved.items():
            setattr(planner, k, v)


@dataclass
class ReplanRecord:
    """One replan as :func:`integrate_voi` sees it.

    ``values``: one-step v_I per frontier id (labelled), ``None`` (not labelled:
    hold the last values) or ``{}`` (goal in known space / no plan: all 0).
    """

    travel_m: float
    present_ids: frozenset[int]
    values: dict[int, float] | None


def integrate_voi(
    records: Sequence[ReplanRecord], end_travel_m: float, step_m: float = STEP_M
) -> list[dict[int, float]]:
    """Per record, ``V_I`` of every present frontier id (see the module docstring)."""
    held: list[dict[int, float]] = []
    prev: dict[int, float] = {}
    for rec in records:
        source = prev if rec.values is None else rec.values
        prev = {a: float(source.get(a, 0.0)) for a in rec.present_ids}
        held.append(prev)
    travel = [r.travel_m for r in records] + [max(end_travel_m, records[-1].travel_m)]
    out: list[dict[int, float]] = [{} for _ in records]
    after: dict[int, float] = {}
    for j in reversed(range(len(records))):
        ds = travel[j + 1] - travel[j]
        after = {a: v * ds / step_m + after.get(a, 0.0) for a, v in held[j].items()}
        out[j] = after
    return out


@dataclass
class LabelledStep:
    """A labelling step: the LSP labels of its frontiers, their one-step ``v_i_m`` and,
    after :meth:`VoiLabeller.finish`, the accumulated ``V_I`` (``vi_m``) of each frontier
    id with P_S label 0. ``record`` indexes :attr:`VoiLabeller.records`."""

    graph: PartialMapGraph
    labels: list[FrontierLabels]
    v_i_m: dict[int, float]
    record: int
    vi_m: dict[int, float] = field(default_factory=dict)


class VoiLabeller:
    """Collects V_I labels along one trial; pass :meth:`on_replan` as the trial's callback.

    ``planner``: the base policy, any object with ``plan(partial_map, robot_xy_m,
    goal_xy_m) -> Plan`` (the same object that drives the robot). Frontiers
    evaluated per step: every one with P_S label 0 and a region of at least
    :data:`MIN_REGION_CELLS` (also those outside the planner's search: a frontier
    left out of it still changes the step once its region is known).
    ``label_every``: label every k-th replan whose goal is not in known space.
    The saved graphs are built as the planner's model builds its own (its
    ``graph_params``; the defaults for a planner without one). ``graph_cache``: the
    cache they are built through; pass the planner's own (``planner.cache.graph``) and
    a step's graph is the one the planner has just built, not built again. The labels'
    goal fields are kept in the labeller's own :class:`~.labels.LabelCache`.
    """

    def __init__(self, world: World, planner, inflation_m: float = DEFAULT_INFLATION_M,
                 label_every: int = 1, graph_cache: GraphCache | None = None):
        self.world, self.planner = world, planner
        self.graph_cache = GraphCache() if graph_cache is None else graph_cache
        self.label_cache = LabelCache()
        self.graph_params = dict(getattr(planner, "graph_params", {}))
        """How the saved graphs are built: as the base policy's model."""
        self.inflation_m, self.label_every = float(inflation_m), max(1, int(label_every))
        self.goal_xy_m = np.asarray(world.goal_xy_m, float)
        self.known_grid = known_planning_grid(world.occupancy, world.resolution_m, inflation_m)
        self.cost = KnownGoalCost(world.occupancy, self.goal_xy_m, world.resolution_m, inflation_m)
        room = world.map_room
        self.map_room = None if room is None else room.mask(world.shape_cells)
        self.records: list[ReplanRecord] = []
        self.steps: list[LabelledStep] = []
        self.counterfactual_plans = 0
        self.failed_counterfactuals = 0
        self._last_xy: np.ndarray | None = None
        self._travel_m = 0.0
        self._labelable = 0

    def on_replan(self, time_s, partial_map: PartialMap, pose, plan: Plan, planner=None) -> None:
        xy = np.asarray(pose.xy if hasattr(pose, "xy") else pose, float)[:2]
        if self._last_xy is not None:
            self._travel_m += float(np.hypot(*(xy - self._last_xy)))
        self._last_xy = xy
        present = frozenset(int(f.id) for f in plan.frontiers)
        values: dict[int, float] | None = {}
        if plan.ok and plan.frontiers and not plan.goal_in_known_space:
            values = None
            if self._labelable % self.label_every == 0:
                values = self.label_step(partial_map, xy, plan)
            self._labelable += 1
        self.records.append(ReplanRecord(self._travel_m, present, values))

    def label_step(self, partial_map: PartialMap, robot_xy_m, plan: Plan) -> dict[int, float]:
        """One labelling step: LSP labels + one-step v_I of each evaluated frontier."""
        frontiers = plan.frontiers
        labels, regions = label_frontiers_and_regions(
            None, partial_map, frontiers, robot_xy_m, self.goal_xy_m, self.inflation_m,
            known_grid=self.known_grid, cache=self.label_cache,
        )
        # Before the plans on revealed maps: through the planner's graph cache, its graph
        # of this map is still the last one built, so it comes back without being rebuilt.
        graph = build_graph(
            partial_map, frontiers, self.goal_xy_m, inflation_m=self.inflation_m,
            cache=self.graph_cache, **self.graph_params,
        )
        base_q = self.cost.step_cost_m(plan.path_xy_m)
        by_region: dict[object, float] = {}  # frontiers into the same region share one plan
        values: dict[int, float] = {}
        for i, lab in enumerate(labels):
            if lab.is_success or lab.region_size_cells < MIN_REGION_CELLS:
                continue
            mask = reveal_mask(
                regions, i, partial_map.occupancy, self.map_room, self.world.occupancy
            )
            key = "all" if mask.all() else lab.region_ids
            if key not in by_region:
                q = self._revealed_step_cost(partial_map, mask, robot_xy_m)
                by_region[key] = 0.0 if q is None else base_q - q
            values[lab.frontier_id] = by_region[key]
        self.steps.append(LabelledStep(graph, labels, values, len(self.records)))
        return values

    def _revealed_step_cost(
        self, partial_map: PartialMap, mask: np.ndarray, robot_xy_m
    ) -> float | None:
        """``Q_known`` of the policy's step on the revealed copy (``None``: no plan there)."""
        revealed = partial_map.copy()
        revealed.reveal(mask, self.world.occupancy, self.world.semantic)
        with planner_state_kept(self.planner):
            plan = self.planner.plan(revealed, robot_xy_m, self.goal_xy_m)
        self.counterfactual_plans += 1
        if not plan.ok:
            self.failed_counterfactuals += 1
            return None
        return self.cost.step_cost_m(plan.path_xy_m)

    def finish(self, end_travel_m: float | None = None) -> list[LabelledStep]:
        """Accumulate V_I over the trial (``end_travel_m``: total travel, e.g. the cost)."""
        if not self.records:
            return []
        end = self._travel_m if end_travel_m is None else float(end_travel_m)
        totals = integrate_voi(self.records, end)
        for step in self.steps:  # V_I applies to frontiers that do not lead to the goal
            failing = {lab.frontier_id for lab in step.labels if not lab.is_success}
            step.vi_m = {a: v for a, v in totals[step.record].items() if a in failing}
        return self.steps


def vi_node_array(graph, vi_m: dict[int, float]) -> np.ndarray:
    """Per-node V_I (float32 ``(N,)``): the frontier's value on its subgoal node, else 0."""
    out = np.zeros(graph.num_nodes, dtype=np.float32)
    for fid, value in vi_m.items():
        node = graph.subgoal_node.get(int(fid))
        if node is not None:
            out[node] = value
    return out
