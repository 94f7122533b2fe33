"""World events the robot triggers by where it is: entering the map room reveals the map."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lsp_aig_mj.grid import BLUE, RED, xy_to_cell
from lsp_aig_mj.worlds import World


@dataclass(frozen=True)
class WorldEvent:
    kind: str  # "reveal" (the map room shows the whole map) or "cue_seen"
    text: str


class RegionWatcher:
    """Fires each special region's event once, the first time the robot is inside it."""

    def __init__(self, world: World):
        self.world = world
        self.fired: set[str] = set()

    def update(self, robot_xy_m: np.ndarray) -> list[WorldEvent]:
        rc = xy_to_cell(robot_xy_m, self.world.resolution_m)
        events = []
        room = self.world.map_room
        if room is not None and "map_room" not in self.fired and room.contains_cell(rc):
            self.fired.add("map_room")
            events.append(WorldEvent("reveal", "entered the map room: the whole map is revealed"))
        cue = self.world.cue_region
        if cue is not None and "cue_region" not in self.fired and cue.contains_cell(rc):
            self.fired.add("cue_region")
            events.append(WorldEvent("cue_entered", "entered the cue region"))
        return events


class CueMilestones:
    """When the robot first saw the colour cue and first entered a coloured branch.

    ``cue_before_branch`` (J-Intersection, Ring-Office) is the paper's check that
    the robot gathers the information before committing to a branch: the cue
    counts as seen once any cue-region cell has a class in the partial map.
    """

    def __init__(self, world: World):
        self.world = world
        shape = world.shape_cells
        self.cue_mask = world.cue_region.mask(shape) if world.cue_region is not None else None
        self.branch_mask = np.zeros(shape, bool)
        for room in world.rooms_of("hallway"):
            if room.semantic in (RED, BLUE):
                self.branch_mask |= room.mask(shape)
        self.cue_seen_s: float | None = None
        self.branch_entered_s: float | None = None

    def update(self, time_s: float, robot_xy_m: np.ndarray, semantic: np.ndarray) -> None:
        if self.cue_mask is None:
            return
        if self.cue_seen_s is None and bool((semantic[self.cue_mask] >= 0).any()):
            self.cue_seen_s = time_s
        if self.branch_entered_s is None:
            r, c = xy_to_cell(robot_xy_m, self.world.resolution_m)
            if self.branch_mask[r, c]:
                self.branch_entered_s = time_s

    def summary(self) -> dict:
        if self.cue_mask is None:
            return {}
        seen, entered = self.cue_seen_s, self.branch_entered_s
        before = seen is not None and (entered is None or seen <= entered)
        return {
            "cue_seen_s": None if seen is None else round(seen, 3),
            "branch_entered_s": None if entered is None else round(entered, 3),
            "cue_before_branch": before,
        }
