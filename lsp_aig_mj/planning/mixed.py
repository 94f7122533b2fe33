"""The data-generation planner: switches between the known-map and naive planners.

REFERENCE: trials that switch between the two diversify the partial maps the
networks learn from (the known planner heads straight for the goal, the naive
one explores dead ends). At each replan it switches with ``switch_prob``; the
random generator is passed in, so a seed fixes the whole trial.
"""

from __future__ import annotations

import numpy as np

from lsp_aig_mj.mapping import PartialMap
from lsp_aig_mj.planning.base import Plan, Planner
from lsp_aig_mj.planning.known import KnownMapPlanner
from lsp_aig_mj.planning.naive import NaivePlanner


class MixedPlanner(Planner):
    def __init__(
        self, known_occupancy: np.ndarray, rng: np.random.Generator, switch_prob: float, **params
    ):
        super().__init__(**params)
        self.rng = rng
        self.switch_prob = float(switch_prob)
        self.known = KnownMapPlanner(known_occupancy, **params)
        self.naive = NaivePlanner(**params)
        self.known.tracker = self.naive.tracker = self.tracker  # one set of frontier ids
        self.use_known = bool(rng.random() < 0.5)

    def reset(self) -> None:
        super().reset()
        self.known.reset()
        self.naive.reset()
        self.known.tracker = self.naive.tracker = self.tracker

    def plan(self, partial_map: PartialMap, robot_xy_m: np.ndarray, goal_xy_m: np.ndarray) -> Plan:
        if self.rng.random() < self.switch_prob:
            self.use_known = not self.use_known
        planner = self.known if self.use_known else self.naive
        return planner.plan(partial_map, robot_xy_m, goal_xy_m)
