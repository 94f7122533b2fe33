"""The World: what a generator returns and every later layer reads."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lsp_aig_mj.grid import RESOLUTION_M, cell_to_xy, xy_to_cell

ROOM_KINDS = ("hallway", "dead_end", "passage", "map_room", "cue_region")
"""Room types. ``hallway``: corridors and intersections; ``dead_end``: a room with
one door; ``passage``: a room joining two hallways; ``map_room``: entering it
reveals the whole map; ``cue_region``: floor whose colour tells where the goal is."""

DEFAULT_INFLATION_M = 0.75
"""Robot radius + safety margin the generators check passability with (lab value)."""


class WorldGenerationError(ValueError):
    """A seed cannot satisfy the generator's invariants."""


@dataclass(frozen=True)
class Room:
    """An axis-aligned rectangle of floor cells, ``[row0, row1) x [col0, col1)``."""

    kind: str
    row0: int
    col0: int
    row1: int
    col1: int
    semantic: int

    def mask(self, shape: tuple[int, int]) -> np.ndarray:
        m = np.zeros(shape, dtype=bool)
        m[self.row0 : self.row1, self.col0 : self.col1] = True
        return m

    def contains_cell(self, rc) -> bool:
        r, c = int(rc[0]), int(rc[1])
        return self.row0 <= r < self.row1 and self.col0 <= c < self.col1

    @property
    def centre_rc(self) -> tuple[float, float]:
        return ((self.row0 + self.row1 - 1) / 2.0, (self.col0 + self.col1 - 1) / 2.0)


@dataclass
class World:
    """A procedurally generated office as grids, plus its task.

    ``occupancy`` is True on walls. ``semantic`` holds one of the four classes of
    :mod:`lsp_aig_mj.grid` per cell (``WALL`` wherever ``occupancy`` is True).
    """

    env: str
    seed: int
    occupancy: np.ndarray
    semantic: np.ndarray
    rooms: list[Room]
    start_xy_m: tuple[float, float]
    start_yaw_rad: float
    goal_xy_m: tuple[float, float]
    resolution_m: float = RESOLUTION_M
    map_room: Room | None = None
    cue_region: Room | None = None
    info: dict = field(default_factory=dict)
    floor_under_walls: bool = False
    """Whether the arena's floor patches may run under walls: one box for a floor of one
    class, where a map's ragged floor takes dozens of long thin patches, many of them
    tested by most lidar rays (``mj_multiRay`` widens a geom's angular bounds by its
    length over its distance). Scans are the same, to the bit in the tests (a wall,
    taller than the lidar, hides the floor under it); the generated worlds keep False,
    so their arenas, and the recorded trajectories, stay as they were."""

    @property
    def shape_cells(self) -> tuple[int, int]:
        return tuple(int(s) for s in self.occupancy.shape)

    @property
    def size_m(self) -> tuple[float, float]:
        """(width along x, height along y) in metres."""
        return (self.shape_cells[1] * self.resolution_m, self.shape_cells[0] * self.resolution_m)

    @property
    def start_rc(self) -> tuple[int, int]:
        return tuple(int(v) for v in xy_to_cell(self.start_xy_m, self.resolution_m))

    @property
    def goal_rc(self) -> tuple[int, int]:
        return tuple(int(v) for v in xy_to_cell(self.goal_xy_m, self.resolution_m))

    def rooms_of(self, kind: str) -> list[Room]:
        return [r for r in self.rooms if r.kind == kind]

    def room_counts(self) -> dict[str, int]:
        return {k: len(self.rooms_of(k)) for k in ROOM_KINDS}

    def cell_centre_xy(self, rc) -> np.ndarray:
        return cell_to_xy(rc, self.resolution_m)
