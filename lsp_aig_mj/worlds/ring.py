"""Ring-Office: a large broken ring of hallways flanked by blocked dead-end rooms, a cue
down a side spur.

The lab's Ring-Office is not public; this is our design from the paper's
description (LSP-AIG, Sec. V-B: "much larger than the J-Intersection", "many
dead-end rooms that flank the hallways", which the non-learned baseline "runs
into") and the lab's generators (RAIL-group/RAIL-group-software,
modules/environments/environments/office.py ``gen_map_ring``: a hallway round a
block, offices with one door along it; office2.py: rooms of 20 x 25-35 cells with
one door; parallel.py here: blocked rooms). Grid 190 x 256 cells (rows x cols,
0.4 m; sketched with +y up, as pictures show it); hallways 11 cells wide::

       [##]   [##]   [##]   [##]   [##]   [##]           [##]: a dead-end room, 20
    +-------------------------X-G---------------------+        cells deep, round
 [#]|   [##]   [##]   [##]       [##]   [##]   [##]   |[#]     its view block
 [#]| [#]                                         [#] |[#]   X: cut, G: goal (or
 [#]| [#]        unknown core (solid, never        [#] |[#]      G in the room
 [#]| [#]        seen: it looks like a way          [#] |[#]      above the cut)
 [#]| [#]        through to the goal)              [#] |[#]   left / right halves
 [#]|   [##]   [##]                [##]   [##]        |[#]      of the ring: red
    +-----------------------S-------------------------+         and blue floor
       [##]   [##]          | +--------+  [##]   [##]
                            +-+  cue   |                     cue: goal colour
                              +--------+

- A rectangular ring of hallways, symmetric about the start column, 189-209
  cells wide and 128-142 tall at random (shortest path 113-128 m over the
  design seeds, 1.7x J-Intersection's). Every side is flanked on both sides
  (outside, and toward the core) by dead-end rooms 20 cells deep and 24-32
  wide, each with one 6-cell door; about 30 rooms in all. Rooms are plain
  HALLWAY floor; only hallways carry colour.
- Every dead-end room is a 7-cell ring round a solid view block (the lab's
  ``add_blocks``, as Parallel-Hallway's rooms), and its door faces the block.
  From the hallway the robot sees the block and the strip in front of it; the
  room's far half stays hidden, and behind it lies the unknown core (or the
  unknown outside), so to an optimistic planner a room on the goal's side of a
  hallway looks like a short cut until it walks in and round the block. This is
  what Naive pays for and a learned planner avoids (experiments/ring_offices).
- The robot starts at the centre of the three-way intersection in the middle of
  the bottom side: left, right, and a short spur down. The left and right halves
  of the ring are the two candidate hallways; the goal side (50/50) gets the
  goal colour (red or blue, 50/50), the other side the other colour.
- The ring is cut by a 2-cell wall near the top middle, on the wrong side of the
  goal, so the wrong hallway is a dead end as long as the whole route. The goal
  is in the top hallway next to the cut or in the room just above it (50/50, in
  front of that room's block), at a column offset drawn independently of the
  goal side.
- The spur runs down 7-12 cells and turns left or right into a leg: 7 cells of
  plain floor (the part the start can see past the spur's corner), then 10-14
  cells whose floor (the ``cue_region``) shows the goal colour. The spur's side
  wall hides the cue from the start (checked by ray cast at lidar range);
  seeing it costs a detour of about 40-50 cells down the spur and back. No room
  door opens within 12 columns of the start.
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
SHAPE_CELLS = (190, 256)
W = 11
"""Hallway width in cells (odd, so the start is the exact centre of the intersection)."""
HALF = W // 2
HALF_WIDTH_CELLS = (94, 104)
"""Half the ring's outer width, beside the start column (ring 189-209 cells wide)."""
HEIGHT_CELLS = (128, 142)
"""The ring's outer height, bottom hallway to top hallway included."""
ROOM_DEEP_CELLS = 20
ROOM_WIDTH_CELLS = (24, 32)
DOOR_CELLS = 6
BLOCK_MARGIN_CELLS = 7
"""Free ring kept round each room's view block (as Parallel-Hallway's rooms, after the
lab's ``add_blocks``): a 20-deep room is a 7-cell ring round a 6-deep block."""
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
    half_w = int(rng.integers(HALF_WIDTH_CELLS[0], HALF_WIDTH_CELLS[1] + 1))
    height = int(rng.integers(HEIGHT_CELLS[0], HEIGHT_CELLS[1] + 1))
    spur = int(rng.integers(7, 13))
    below = max(d + 1, spur + W)
    cs = int(rng.integers(d + 2 + half_w, SHAPE_CELLS[1] - d - 3 - half_w + 1))
    top = int(rng.integers(d + 2, SHAPE_CELLS[0] - height - below - 2 + 1))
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
    _add_blocks(canvas)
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


def fill_spans_down(rng: np.random.Generator, lo: int, hi: int) -> list[tuple[int, int]]:
    """As :func:`fill_spans`, packed from ``hi`` down to ``lo`` (the mirror image)."""
    return [(-b, -a) for a, b in fill_spans(rng, -hi, -lo)]


def door_offset(rng: np.random.Generator, a: int, b: int, avoid=()) -> int | None:
    """First cell of a door into the room spanning ``[a, b)``, in front of its view block
    and clear of the intervals in ``avoid``; ``None`` when no place is left."""
    m = BLOCK_MARGIN_CELLS
    places = [
        o
        for o in range(a + m, b - m - DOOR_CELLS + 1)
        if not any(o < y1 and x0 < o + DOOR_CELLS for x0, y1 in avoid)
    ]
    return int(places[int(rng.integers(0, len(places)))]) if places else None


def _rooms_along(canvas, rng, spans, wall: int, direction: int, vertical: bool, avoid=()):
    """Dead-end rooms on spans behind hallway wall line ``wall``, going ``direction``.

    ``vertical``: the wall is a column (rooms beside a left/right hallway). Each
    room's door faces its view block (:func:`_add_blocks`), so from the hallway the
    robot sees the block and the strip in front of it while the room's far half, and
    whether its back wall closes it, stays hidden until the robot walks round the
    block: the lure an optimistic planner falls for. Doors stay clear of the column
    (or row) intervals in ``avoid``; a room that cannot get a door is left solid.
    """
    near, far = (
        (wall + 1, wall + 1 + ROOM_DEEP_CELLS) if direction > 0 else (wall - ROOM_DEEP_CELLS, wall)
    )
    for a, b in spans:
        o = door_offset(rng, a, b, avoid)
        if o is None:
            continue
        if vertical:
            canvas.room("dead_end", (a, near, b, far), HALLWAY)
            canvas.door((o, wall, o + DOOR_CELLS, wall + 1), HALLWAY)
        else:
            canvas.room("dead_end", (near, a, far, b), HALLWAY)
            canvas.door((wall, o, wall + 1, o + DOOR_CELLS), HALLWAY)


def _add_blocks(canvas: Canvas) -> None:
    """Fill the middle of every dead-end room with wall (the lab's ``add_blocks``:
    "place blocks to obscure the view inside rooms")."""
    m = BLOCK_MARGIN_CELLS
    for room in canvas.rooms:
        if room.kind == "dead_end":
            canvas.wall((room.row0 + m, room.col0 + m, room.row1 - m, room.col1 - m))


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
    # goal in the room above the cut, in front of its block; the cut keeps the door
    # on the goal side
    width = int(rng.integers(ROOM_WIDTH_CELLS[0], ROOM_WIDTH_CELLS[1] + 1))
    a = cs + shift - width // 2
    door = door_offset(rng, a, a + width)
    if goal_side == "right":
        cut = (door - 3, door - 1)
    else:
        cut = (door + DOOR_CELLS + 1, door + DOOR_CELLS + 3)
    canvas.room("dead_end", (top - 1 - ROOM_DEEP_CELLS, a, top - 1, a + width), HALLWAY)
    canvas.door((top - 1, door, top, door + DOOR_CELLS), HALLWAY)
    goal_rc = (top - 1 - (BLOCK_MARGIN_CELLS + 1) // 2, door + DOOR_CELLS // 2)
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
    # Packed outwards from the start on each side alike, so that neither branch has
    # its first door nearer the start by construction (packing the row from its left
    # end put the first door on the left in 23 of 30 design maps).
    c0, c1 = cs - INTERSECTION_CLEAR_CELLS, cs + INTERSECTION_CLEAR_CELLS + 1
    inner = fill_spans_down(rng, left + W + 1 + d + 1, c0) + fill_spans(
        rng, c1, right - W - 1 - d - 1
    )
    _rooms_along(canvas, rng, inner, bot - 1, -1, vertical=False, avoid=[(c0, c1)])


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
