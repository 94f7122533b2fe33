"""Ring-Office: a broken ring of hallways lined with dead-end rooms, a cue down a side spur.

The lab's Ring-Office is not public; this is our design from the paper's
description. Grid 140 x 190 cells (rows x cols, 0.4 m; sketched with +y up,
as pictures show it); hallways 11 cells wide::

      rooms  rooms  rooms  rooms  rooms  rooms
    r +--------------------X-G------------------+ r     X: cut, G: goal
    o |  rooms  rooms  rooms   rooms  rooms     | o     (or G in the room
    o | r                                     r | o      above the cut)
    m | o            solid core               o | m
    s | o                                     o | s     left / right halves
      |  rooms  rooms  rooms   rooms  rooms     |       of the ring: red
      +------------------S----------------------+       and blue floor
       rooms  rooms      | +--------+   rooms
                         +-+  cue   |                   cue: goal colour
                           +--------+

- A rectangular ring of hallways, symmetric about the start column, 121-145
  cells wide and 66-84 cells tall at random. Every side is flanked on both sides
  (outside and toward the core) by dead-end rooms, 16 cells deep and 14-22
  wide, each with one 6-cell door; 21-34 rooms in all. Rooms are plain
  HALLWAY floor; only hallways carry colour.
- The robot starts at the centre of the three-way intersection in the middle of
  the bottom side: left, right, and a short spur down. The left and right halves
  of the ring are the two candidate hallways; the goal side (50/50) gets the
  goal colour (red or blue, 50/50), the other side the other colour.
- The ring is cut by a 2-cell wall near the top middle, on the wrong side of the
  goal, so the wrong hallway is a dead end as long as the whole route (150-215
  cells each way). The goal is in the top hallway next to the cut or in the room
  just above it (50/50), at a column offset drawn independently of the goal side.
- The spur runs down 7-12 cells and turns left or right into a leg: 7 cells of
  plain floor (the part the start can see past the spur's corner), then 10-14
  cells whose floor (the ``cue_region``) shows the goal colour. The spur's side
  wall hides the cue from the start (checked by ray cast at lidar range);
  seeing it costs a detour of about 40-50 cells down the spur and back.
"""

from __future__ import annotations

import numpy as np

from lsp_aig_mj.grid import BLUE, HALLWAY, RED
from lsp_aig_mj.worlds.checks import (
    Canvas,
    check_cut_off,
    check_hidden,
    finish,
    with_retries,
)
from lsp_aig_mj.worlds.world import DEFAULT_INFLATION_M, Room, World, WorldGenerationError

ENV = "ring"
SHAPE_CELLS = (140, 190)
W = 11
"""Hallway width in cells (odd, so the start is the exact centre of the intersection)."""
HALF = W // 2
ROOM_DEEP_CELLS = 16
ROOM_WIDTH_CELLS = (14, 22)
DOOR_CELLS = 6
SCREEN_GAP_CELLS = 6
"""Gap between a room's screen wall and its back wall (the way round the screen)."""
LEG_LEAD_CELLS = 7
"""Plain floor between the spur and the cue: the spur's bottom corner shows this much of the leg."""
INTERSECTION_CLEAR_CELLS = 12
"""No room doors within this many columns of the start on the bottom hallway's walls."""


def generate(
    seed: int, *, inflation_m: float = DEFAULT_INFLATION_M, max_attempts: int = 8
) -> World:
    """The Ring-Office map of ``seed`` (checked; see the module docstring)."""
    return with_retries(ENV, seed, lambda rng: _build(seed, rng, inflation_m), max_attempts)


def _build(seed: int, rng: np.random.Generator, inflation_m: float) -> World:
    d = ROOM_DEEP_CELLS
    half_w = int(rng.integers(60, 73))
    height = int(rng.integers(66, 85))
    spur = int(rng.integers(7, 13))
    cs = int(rng.integers(d + 2 + half_w, SHAPE_CELLS[1] - d - 3 - half_w + 1))
    top = int(rng.integers(d + 2, SHAPE_CELLS[0] - height - 2 * W - spur + 1))
    bot = top + height - W
    left, right = cs - half_w, cs + half_w + 1
    goal_side = "left" if rng.random() < 0.5 else "right"
    goal_class = RED if rng.random() < 0.5 else BLUE
    colours = {goal_side: goal_class, _other(goal_side): BLUE if goal_class == RED else RED}

    canvas = Canvas.blank(SHAPE_CELLS)
    goal_rc, cut = _top_side(canvas, rng, top, left, right, cs, goal_side, colours)
    first = _ring_sides(canvas, top, bot, left, right, cs, colours)
    _inner_and_side_rooms(canvas, rng, top, bot, left, right, cs)
    cue, cue_side = _spur(canvas, rng, bot, left, right, cs, spur, goal_class)
    start_rc, goal_rc = canvas.flip_cell((bot + HALF, cs)), canvas.flip_cell(goal_rc)
    flip = canvas.flip_rows()
    cue, first = flip(cue), {side: flip(room) for side, room in first.items()}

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
            "hallway_classes": {k: int(v) for k, v in colours.items()},
            "cue_side": cue_side,
            "cut_cols": list(cut),
        },
    )
    world, trav = finish(world, inflation_m, canvas.doors)
    check_hidden(world, cue, "cue region")
    check_cut_off(world, trav, first[goal_side], "the goal-side hallway")
    if first[goal_side].semantic != cue.semantic:
        raise WorldGenerationError("the cue does not show the goal hallway's colour")
    return world


def _other(side: str) -> str:
    return "right" if side == "left" else "left"


def fill_spans(rng: np.random.Generator, lo: int, hi: int) -> list[tuple[int, int]]:
    """Room extents ``[a, b)`` packed into ``[lo, hi)`` with one-cell walls between."""
    spans, a = [], lo + int(rng.integers(0, 4))
    while True:
        b = a + int(rng.integers(ROOM_WIDTH_CELLS[0], ROOM_WIDTH_CELLS[1] + 1))
        if b > hi:
            return spans
        spans.append((a, b))
        a = b + 1


def _rooms_along(canvas, rng, spans, wall: int, direction: int, vertical: bool, avoid=()):
    """Screened dead-end rooms on spans behind hallway wall line ``wall``, going ``direction``.

    ``vertical``: the wall is a column (rooms beside a left/right hallway). Each
    room's door sits at one end of its span, and a screen wall runs from beside
    the door to ``SCREEN_GAP_CELLS`` short of the back wall, so the hallway sees a
    door-wide strip and the rest of the room stays hidden until the robot walks in
    and round the screen (the lure an optimistic planner falls for). Doors stay
    clear of the column (or row) intervals in ``avoid``; a room that cannot get a
    door is left solid.
    """
    near, far = (
        (wall + 1, wall + 1 + ROOM_DEEP_CELLS) if direction > 0 else (wall - ROOM_DEEP_CELLS, wall)
    )
    screen_near, screen_far = (
        (near, far - SCREEN_GAP_CELLS) if direction > 0 else (near + SCREEN_GAP_CELLS, far)
    )
    for a, b in spans:
        ends = [(a + 1, +1), (b - 1 - DOOR_CELLS, -1)]
        if rng.random() < 0.5:
            ends.reverse()
        ends = [
            (o, side)
            for o, side in ends
            if not any(o < y1 and x0 < o + DOOR_CELLS for x0, y1 in avoid)
        ]
        if not ends:
            continue
        o, side = ends[0]
        screen = o + DOOR_CELLS + 1 if side > 0 else o - 2
        if vertical:
            canvas.room("dead_end", (a, near, b, far), HALLWAY)
            canvas.door((o, wall, o + DOOR_CELLS, wall + 1), HALLWAY)
            canvas.wall((screen, screen_near, screen + 1, screen_far))
        else:
            canvas.room("dead_end", (near, a, far, b), HALLWAY)
            canvas.door((wall, o, wall + 1, o + DOOR_CELLS), HALLWAY)
            canvas.wall((screen_near, screen, screen_far, screen + 1))


def _top_side(canvas, rng, top, left, right, cs, goal_side, colours):
    """Top hallway halves, the cut, the goal, and the rooms on both sides of it."""
    goal_rc, cut, above = _goal_and_cut(canvas, rng, top, left, right, cs, goal_side)
    canvas.room("hallway", (top, left, top + W, cut[0]), colours["left"])
    canvas.room("hallway", (top, cut[1], top + W, right), colours["right"])
    clear = [(cut[0] - 2, cut[1] + 2)]
    _rooms_along(canvas, rng, above, top - 1, -1, vertical=False, avoid=clear)
    inner_lo, inner_hi = left + W + 1 + ROOM_DEEP_CELLS + 1, right - W - 1 - ROOM_DEEP_CELLS - 1
    below = fill_spans(rng, inner_lo, cut[0] - 1) + fill_spans(rng, cut[1] + 1, inner_hi)
    _rooms_along(canvas, rng, below, top + W, +1, vertical=False, avoid=clear)
    return goal_rc, cut


def _goal_and_cut(canvas, rng, top, left, right, cs, goal_side):
    """The goal cell, the cut's columns on the wrong side of it, and the spans left for
    the rooms above the top hallway (the goal's own room is carved here)."""
    shift = int(rng.integers(-8, 9))
    if rng.random() < 0.5:  # goal in the hallway, a few cells from the cut
        goal_rc = (top + HALF, cs + shift)
        mark = goal_rc[1]
        cut = (mark - 5, mark - 3) if goal_side == "right" else (mark + 4, mark + 6)
        above = fill_spans(rng, left, cut[0] - 1) + fill_spans(rng, cut[1] + 1, right)
        return goal_rc, cut, above
    # goal in the room above the cut; the cut keeps the room's door on the goal side
    width = int(rng.integers(ROOM_WIDTH_CELLS[0], ROOM_WIDTH_CELLS[1] + 1))
    a = cs + shift - width // 2
    door = a + 1 + int(rng.integers(0, width - DOOR_CELLS - 1))
    if goal_side == "right":
        cut = (door - 3, door - 1)
    else:
        cut = (door + DOOR_CELLS + 1, door + DOOR_CELLS + 3)
    canvas.room("dead_end", (top - 1 - ROOM_DEEP_CELLS, a, top - 1, a + width), HALLWAY)
    canvas.door((top - 1, door, top, door + DOOR_CELLS), HALLWAY)
    goal_rc = (top - 1 - ROOM_DEEP_CELLS // 2, a + width // 2)
    above = fill_spans(rng, left, a - 1) + fill_spans(rng, a + width + 1, right)
    return goal_rc, cut, above


def _ring_sides(canvas, top, bot, left, right, cs, colours) -> dict[str, Room]:
    """Left/right hallways and the bottom side; returns each side's first bottom piece."""
    canvas.room("hallway", (top + W, left, bot, left + W), colours["left"])
    canvas.room("hallway", (top + W, right - W, bot, right), colours["right"])
    canvas.room("hallway", (bot, cs - HALF, bot + W, cs + HALF + 1), HALLWAY)
    return {
        "left": canvas.room("hallway", (bot, left, bot + W, cs - HALF), colours["left"]),
        "right": canvas.room("hallway", (bot, cs + HALF + 1, bot + W, right), colours["right"]),
    }


def _inner_and_side_rooms(canvas, rng, top, bot, left, right, cs) -> None:
    """Rooms beside the left/right hallways (both faces) and above the bottom hallway."""
    d = ROOM_DEEP_CELLS
    rows_out, rows_in = (top, bot + W), (top + W + 1, bot - 1)
    _rooms_along(canvas, rng, fill_spans(rng, *rows_out), left - 1, -1, vertical=True)
    _rooms_along(canvas, rng, fill_spans(rng, *rows_in), left + W, +1, vertical=True)
    _rooms_along(canvas, rng, fill_spans(rng, *rows_in), right - W - 1, -1, vertical=True)
    _rooms_along(canvas, rng, fill_spans(rng, *rows_out), right, +1, vertical=True)
    inner = fill_spans(rng, left + W + 1 + d + 1, right - W - 1 - d - 1)
    clear = [(cs - INTERSECTION_CLEAR_CELLS, cs + INTERSECTION_CLEAR_CELLS + 1)]
    _rooms_along(canvas, rng, inner, bot - 1, -1, vertical=False, avoid=clear)


def _spur(canvas, rng, bot, left, right, cs, spur, goal_class):
    """The third branch: down ``spur`` cells, then a leg to one side holding the cue.

    Also lines the outside of the bottom hallway with rooms, clear of the spur.
    """
    side = "left" if rng.random() < 0.5 else "right"
    cue_len = int(rng.integers(10, 15))
    leg = LEG_LEAD_CELLS + cue_len
    r0, r1 = bot + W + spur, bot + W + spur + W
    canvas.room("hallway", (bot + W, cs - HALF, r1, cs + HALF + 1), HALLWAY)
    if side == "left":
        lead, cols = (
            (cs - HALF - LEG_LEAD_CELLS, cs - HALF),
            (cs - HALF - leg, cs - HALF - LEG_LEAD_CELLS),
        )
        zone = (cs - HALF - leg - 1, cs + HALF + 1)
    else:
        lead, cols = (
            (cs + HALF + 1, cs + HALF + 1 + LEG_LEAD_CELLS),
            (cs + HALF + 1 + LEG_LEAD_CELLS, cs + HALF + 1 + leg),
        )
        zone = (cs - HALF - 1, cs + HALF + 1 + leg + 1)
    canvas.room("hallway", (r0, lead[0], r1, lead[1]), HALLWAY)
    cue = canvas.room("cue_region", (r0, cols[0], r1, cols[1]), goal_class)
    clear = [(cs - INTERSECTION_CLEAR_CELLS, cs + INTERSECTION_CLEAR_CELLS + 1)]
    spans = fill_spans(rng, left, zone[0] - 1) + fill_spans(rng, zone[1] + 1, right)
    _rooms_along(canvas, rng, spans, bot + W, +1, vertical=False, avoid=clear)
    return cue, side
