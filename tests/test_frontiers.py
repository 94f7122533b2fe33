"""Frontier detection, size filtering, subgoals and id tracking on hand-made grids."""

from __future__ import annotations

import numpy as np
import pytest

from lsp_aig_mj.grid import FREE, OCCUPIED, UNKNOWN, cell_to_xy
from lsp_aig_mj.planning.frontiers import (
    Frontier,
    FrontierTracker,
    detect_frontiers,
    frontier_id_map,
    frontier_mask,
)


def room_map(opening_rows: range = range(1, 5)) -> np.ndarray:
    """8 x 10 unknown grid; free 4 x 4 room at rows 1-4, cols 1-4, walls around it
    except on the right (col 5), which is open at ``opening_rows``."""
    occ = np.full((8, 10), UNKNOWN, np.int8)
    occ[0:6, 0:6] = OCCUPIED
    occ[1:5, 1:5] = FREE
    for r in opening_rows:
        occ[r, 5] = UNKNOWN
    return occ


def as_set(cells: np.ndarray) -> set[tuple[int, int]]:
    return {(int(r), int(c)) for r, c in cells}


def make_frontier(cells) -> Frontier:
    cells = np.asarray(cells, np.int64)
    sub = tuple(int(v) for v in cells[len(cells) // 2])
    return Frontier(-1, cells, sub, cell_to_xy(sub), 0.4 * len(cells))


def test_frontier_cells_exact():
    occ = room_map()
    assert as_set(np.argwhere(frontier_mask(occ))) == {(1, 5), (2, 5), (3, 5), (4, 5)}
    (f,) = detect_frontiers(occ, 0.4, 0.8)
    assert as_set(f.cells) == {(1, 5), (2, 5), (3, 5), (4, 5)}
    assert f.size_m == pytest.approx(1.6)
    # Centroid (2.5, 5): (2, 5) and (3, 5) tie, the first in raster order wins.
    assert f.subgoal_rc == (2, 5)
    np.testing.assert_allclose(f.subgoal_xy_m, [5.5 * 0.4, 2.5 * 0.4])
    assert f.id == -1


def test_diagonal_contact_counts_and_subgoal_is_a_frontier_cell():
    occ = np.full((7, 7), UNKNOWN, np.int8)
    occ[3, 3] = FREE
    (f,) = detect_frontiers(occ, 0.4, 0.8)
    assert len(f.cells) == 8  # the full ring around the free cell
    assert f.subgoal_rc in as_set(f.cells)


def test_min_size_filter():
    occ = room_map(opening_rows=range(2, 3))  # a one-cell opening
    assert as_set(np.argwhere(frontier_mask(occ))) == {(2, 5)}
    assert detect_frontiers(occ, 0.4, min_frontier_size_m=0.8) == []
    (f,) = detect_frontiers(occ, 0.4, min_frontier_size_m=0.4)
    assert f.subgoal_rc == (2, 5)
    two = room_map(opening_rows=range(2, 4))  # two cells = 0.8 m: kept at the default
    assert len(detect_frontiers(two, 0.4)) == 1


def test_separate_frontiers_are_separate_components():
    occ = np.full((5, 12), OCCUPIED, np.int8)
    occ[2, 1:11] = FREE
    occ[2, 0] = occ[2, 11] = UNKNOWN
    occ[1:4, 0] = UNKNOWN
    occ[1:4, 11] = UNKNOWN
    fs = detect_frontiers(occ, 0.4, 0.8)
    assert [as_set(f.cells) for f in fs] == [{(1, 0), (2, 0), (3, 0)}, {(1, 11), (2, 11), (3, 11)}]
    ids = frontier_id_map(occ.shape, FrontierTracker().update(fs))
    assert ids[2, 0] == 0 and ids[2, 11] == 1 and ids[2, 5] == -1


def test_tracker_keeps_ids_when_shrinking_or_moving():
    tracker = FrontierTracker(match_distance_m=1.0, resolution_m=0.4)
    a = make_frontier([(r, 5) for r in range(1, 5)])
    b = make_frontier([(r, 20) for r in range(1, 5)])
    first = tracker.update([a, b])
    assert [f.id for f in first] == [0, 1]
    shrunk = tracker.update([make_frontier([(r, 5) for r in range(2, 5)]), b])
    assert [f.id for f in shrunk] == [0, 1]
    # Moved one column deeper (no shared cell, 0.4 m away) and listed in another order.
    moved = tracker.update([b, make_frontier([(r, 6) for r in range(2, 5)])])
    assert [f.id for f in moved] == [1, 0]
    new = tracker.update([make_frontier([(r, 40) for r in range(1, 5)])])
    assert [f.id for f in new] == [2]


def test_tracker_split_gives_one_part_the_old_id():
    tracker = FrontierTracker(resolution_m=0.4)
    tracker.update([make_frontier([(r, 5) for r in range(0, 10)])])
    parts = tracker.update(
        [
            make_frontier([(r, 5) for r in range(0, 3)]),
            make_frontier([(r, 5) for r in range(4, 10)]),
        ]
    )
    assert [f.id for f in parts] == [1, 0]  # the larger overlap keeps id 0


def test_tracker_far_frontier_gets_fresh_id_and_reset_restarts():
    tracker = FrontierTracker(match_distance_m=1.0, resolution_m=0.4)
    tracker.update([make_frontier([(0, 0), (0, 1)])])
    (far,) = tracker.update([make_frontier([(0, 4), (0, 5)])])  # 3 cells = 1.2 m away
    assert far.id == 1
    tracker.reset()
    assert tracker.update([make_frontier([(0, 4), (0, 5)])])[0].id == 0
