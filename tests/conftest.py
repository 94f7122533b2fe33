"""Shared fixtures: small hand-built worlds so MuJoCo tests stay fast."""

from __future__ import annotations

import numpy as np
import pytest

from lsp_aig_mj.grid import BLUE, HALLWAY, RED, WALL
from lsp_aig_mj.worlds import Room, World


def make_box_world(rows: int = 40, cols: int = 60, seed: int = 0) -> World:
    """A walled rectangle split by an internal wall with a door; left half red, a blue patch.

    Layout (cells): border walls; a vertical wall at col 30 with a 6-cell door
    at rows 17-22; floor left of it RED, right HALLWAY, a BLUE 6x6 patch at
    rows 5-10, cols 45-50. Start at the left, goal at the right.
    """
    occ = np.zeros((rows, cols), bool)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    occ[:, 30] = True
    occ[17:23, 30] = False
    sem = np.full((rows, cols), HALLWAY, np.uint8)
    sem[:, :30] = RED
    sem[5:11, 45:51] = BLUE
    sem[occ] = WALL
    rooms = [
        Room("dead_end", 1, 1, rows - 1, 30, RED),
        Room("hallway", 1, 31, rows - 1, cols - 1, HALLWAY),
        Room("cue_region", 5, 45, 11, 51, BLUE),
    ]
    return World(
        env="box",
        seed=seed,
        occupancy=occ,
        semantic=sem,
        rooms=rooms,
        start_xy_m=(4.0 + 0.2, 8.0 + 0.2),
        start_yaw_rad=0.0,
        goal_xy_m=(20.2, 8.2),
        cue_region=rooms[2],
    )


@pytest.fixture
def box_world() -> World:
    return make_box_world()
