"""J-Intersection: a stem corridor, a colour cue around a corner, two long coloured branches.

Grid 100 x 110 cells (rows x cols, 0.4 m; sketched with +y up, as pictures
show it), corridors 10 cells wide, after the lab's layout: a rectangular loop
of corridors (rows 10-90, cols 10-100) whose bottom side is cut by a one-cell
wall, so it is really two long branches that end back to back. A stem corridor
hangs down from the middle of the top side (the T intersection); the robot
starts low in the stem::

      +------------------T------------------+      T: hallway floor
      |  left branch     |     right branch |      branches: red / blue
      |           +------+ stem             |
      |           | cue  |                  |      cue: goal colour
      |           +--+   |  start           |
      |              |   |                  |
      +-----------------|G------------------+      |: cut, G: goal

- The goal branch (left or right, 50/50) is painted the goal colour (red or blue,
  50/50), the other branch the other colour; the T, the stem and the alcove are
  HALLWAY floor.
- The cue is a J-shaped alcove off the stem (random side and height): a short
  leg leaves the stem, then a second leg turns down; past ``CUE_LEAD_CELLS`` of
  plain floor, the rest of that second leg is the ``cue_region`` in the goal
  colour. It is out of the way: hidden from every cell of the stem and the T
  (checked by ray cast at lidar range), so only a robot that walks into the
  alcove and round its corner sees it; the detour is roughly twice the first
  leg plus the lead (about 65-75 cells), against a wrong-branch round trip of about
  300 cells.
- The goal sits in the bottom corridor a few cells from the cut, at a column
  drawn independently of the goal side (the cut moves to the wrong side of it),
  so the goal's position says nothing about which branch reaches it.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from lsp_aig_mj.grid import BLUE, HALLWAY, RED
from lsp_aig_mj.worlds.checks import (
    Canvas,
    check_cut_off,
    check_hidden,
    finish,
    with_retries,
)
from lsp_aig_mj.worlds.world import DEFAULT_INFLATION_M, World, WorldGenerationError

ENV = "jint"
SHAPE_CELLS = (100, 110)
CORRIDOR_CELLS = 10
LOOP_ROWS = (10, 90)
LOOP_COLS = (10, 100)
CUT_GAP_CELLS = 5
CUE_LEAD_CELLS = 14
"""Plain floor at the top of the alcove's second leg, before the cue (hides it from the stem)."""
"""Columns between the goal and the one-cell wall that ends the wrong branch."""


def generate(
    seed: int, *, inflation_m: float = DEFAULT_INFLATION_M, max_attempts: int = 8
) -> World:
    """The J-Intersection of ``seed`` (checked; see the module docstring)."""
    return with_retries(ENV, seed, lambda rng: _build(seed, rng, inflation_m), max_attempts)


def _build(seed: int, rng: np.random.Generator, inflation_m: float) -> World:
    w = CORRIDOR_CELLS
    (top, bottom), (left, right) = LOOP_ROWS, LOOP_COLS
    stem_c0 = int(rng.integers(45, 56))
    goal_side = "left" if rng.random() < 0.5 else "right"
    goal_class = RED if rng.random() < 0.5 else BLUE
    colours = {goal_side: goal_class, _other(goal_side): BLUE if goal_class == RED else RED}
    goal_rc = (bottom - w // 2 - int(rng.integers(0, 2)), stem_c0 + 5 + int(rng.integers(-3, 4)))
    cut_c = goal_rc[1] - CUT_GAP_CELLS if goal_side == "right" else goal_rc[1] + CUT_GAP_CELLS

    canvas = Canvas.blank(SHAPE_CELLS)
    t_room = canvas.room("hallway", (top, stem_c0, top + w, stem_c0 + w), HALLWAY)
    branch_top = {
        "left": canvas.room("hallway", (top, left, top + w, stem_c0), colours["left"]),
        "right": canvas.room("hallway", (top, stem_c0 + w, top + w, right), colours["right"]),
    }
    canvas.room("hallway", (top + w, left, bottom - w, left + w), colours["left"])
    canvas.room("hallway", (top + w, right - w, bottom - w, right), colours["right"])
    canvas.room("hallway", (bottom - w, left, bottom, cut_c), colours["left"])
    canvas.room("hallway", (bottom - w, cut_c + 1, bottom, right), colours["right"])
    stem_end = int(rng.integers(66, 73))
    stem = canvas.room("hallway", (top + w, stem_c0, stem_end, stem_c0 + w), HALLWAY)
    cue, cue_side = _alcove(canvas, rng, stem_c0, goal_class)
    start_r = int(rng.integers(cue.row1 + 2, stem_end - 3))
    start_rc = canvas.flip_cell((start_r, stem_c0 + 4 + int(rng.integers(0, 2))))
    goal_rc = canvas.flip_cell(goal_rc)
    flip = canvas.flip_rows()
    cue, goal_branch = flip(cue), flip(branch_top[goal_side])
    stem, t_room = flip(stem), flip(t_room)

    world = canvas.world(
        ENV,
        seed,
        rng,
        start_rc,
        goal_rc,
        cue_region=cue,
        info={
            "goal_side": goal_side,
            "goal_class": int(goal_class),
            "branch_classes": {k: int(v) for k, v in colours.items()},
            "cue_side": cue_side,
        },
    )
    world, trav = finish(world, inflation_m, canvas.doors)
    # Out of the way: hidden from every cell the robot's centre can take in the stem and
    # the T, with two rows of the lead as margin (the lidar's rays are not cell-centred).
    lanes = np.argwhere((stem.mask(world.shape_cells) | t_room.mask(world.shape_cells)) & trav)
    lanes = lanes[lanes[:, 0] % 2 == 0]  # every other row: the view changes slowly along it
    check_hidden(world, replace(cue, row1=cue.row1 + 2), "cue region", origins_rc=lanes)
    check_cut_off(world, trav, goal_branch, "the goal branch")
    if world.semantic[world.goal_rc] != cue.semantic:
        raise WorldGenerationError("the goal does not lie in the cue's colour")
    return world


def _other(side: str) -> str:
    return "right" if side == "left" else "left"


def _alcove(canvas: Canvas, rng: np.random.Generator, stem_c0: int, goal_class: int):
    """Carve the J-shaped alcove off the stem; return its cue leg and the side it leaves to."""
    w = CORRIDOR_CELLS
    side = "left" if rng.random() < 0.5 else "right"
    row0 = int(rng.integers(22, 27))
    leg1_cells = int(rng.integers(18, 23))
    cue_cells = int(rng.integers(8, 11))
    if side == "left":
        c0, c1 = stem_c0 - leg1_cells, stem_c0
        cue_cols = (c0, c0 + w)
    else:
        c0, c1 = stem_c0 + w, stem_c0 + w + leg1_cells
        cue_cols = (c1 - w, c1)
    canvas.room("hallway", (row0, c0, row0 + w, c1), HALLWAY)
    lead = row0 + w + CUE_LEAD_CELLS
    canvas.room("hallway", (row0 + w, cue_cols[0], lead, cue_cols[1]), HALLWAY)
    rect = (lead, cue_cols[0], lead + cue_cells, cue_cols[1])
    return canvas.room("cue_region", rect, goal_class), side
