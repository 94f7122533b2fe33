"""World events the robot triggers by where it is: entering the map room reveals the map."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lsp_aig_mj.grid import xy_to_cell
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
