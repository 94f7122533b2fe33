"""The compiled kernels give scikit-image's results bit for bit: MCP_Geometric's costs and
traceback paths (ties included), and skeletonize's pixels."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage
from skimage.graph import MCP_Geometric
from skimage.morphology import skeletonize

from lsp_aig_mj.grid import distance_field_cells
from lsp_aig_mj.learning import thinning
from lsp_aig_mj.learning.thinning import thin
from lsp_aig_mj.planning import fields
from lsp_aig_mj.planning.distances import component_of
from lsp_aig_mj.planning.fields import field_cells
from lsp_aig_mj.planning.geodesic import Search, bounding_box


def random_case(rng: np.random.Generator):
    rows, cols = (int(v) for v in rng.integers(1, 40, size=2))
    trav = rng.random((rows, cols)) < rng.uniform(0.3, 1.0)
    cells = lambda k: [(int(rng.integers(rows)), int(rng.integers(cols))) for _ in range(k)]  # noqa: E731
    starts = cells(int(rng.integers(1, 4)))
    if rng.random() < 0.2:
        starts = starts + starts[:1]  # a repeated start
    ends, all_ends = None, True
    if rng.random() < 0.5:
        ends, all_ends = cells(int(rng.integers(0, 4))), bool(rng.random() < 0.5)
    return trav, starts, ends, all_ends


def test_search_is_mcp_geometric_bit_for_bit():
    rng = np.random.default_rng(0)
    for _ in range(300):
        trav, starts, ends, all_ends = random_case(rng)
        costs = np.where(trav, 1.0, np.inf)
        for s in starts:
            costs[s] = 1.0
        mcp = MCP_Geometric(costs, fully_connected=True)
        cum, _ = mcp.find_costs(starts, ends, find_all_ends=all_ends)
        mine = Search(trav, starts, ends, all_ends)
        assert np.array_equal(np.asarray(cum), mine.costs)
        reached = np.argwhere(np.isfinite(mine.costs))
        for r, c in reached[rng.permutation(len(reached))[:10]]:
            assert np.array_equal(np.asarray(mcp.traceback((r, c))), mine.traceback((r, c)))
            assert mine.source((r, c)) == tuple(mine.traceback((r, c))[0])


def test_search_traceback_of_an_unreached_cell_raises():
    trav = np.ones((3, 5), bool)
    trav[:, 2] = False
    with pytest.raises(ValueError):
        Search(trav, [(1, 0)]).traceback((1, 4))


def test_field_cells_is_distance_field_cells_on_a_crop():
    rng = np.random.default_rng(1)
    for _ in range(50):
        trav = np.zeros((50, 60), bool)
        r0, c0 = rng.integers(0, 30, size=2)
        trav[r0 : r0 + 15, c0 : c0 + 20] = rng.random((15, 20)) < 0.8
        sources = np.array([[r0 + 3, c0 + 4], [-1, 5], [r0, c0 + 25]])
        assert np.array_equal(field_cells(trav, sources), distance_field_cells(trav, sources))
    assert np.isinf(field_cells(np.zeros((4, 4), bool), [(9, 9)])).all()
    assert bounding_box(np.zeros((3, 3), bool)) is None


def test_field_cells_with_end_groups_stops_with_exact_values():
    rng = np.random.default_rng(2)
    trav = rng.random((40, 40)) < 0.85
    trav[14:27, 14:27] = True
    full = distance_field_cells(trav, np.array([[20, 20]]))
    ends = np.array([[21, 22], [14, 15], [15, 14], [26, 25]])
    part = field_cells(trav, [(20, 20)], ends, np.array([1, 2, 2, 3]))
    popped = np.isfinite(part)
    assert np.array_equal(part[popped], full[popped]) and popped.sum() < np.isfinite(full).sum()


def test_component_of_is_the_labelled_component():
    """The flood fill keeps ndimage.label's 8-connected component of the cell, in a box or not."""
    rng = np.random.default_rng(4)
    for _ in range(100):
        rows, cols = (int(v) for v in rng.integers(1, 40, size=2))
        mask = rng.random((rows, cols)) < rng.uniform(0.2, 0.8)
        if not mask.any():
            continue
        cells = np.argwhere(mask)
        rc = tuple(int(v) for v in cells[rng.integers(len(cells))])
        labels, _ = ndimage.label(mask, structure=np.ones((3, 3), bool))
        expect = labels == labels[rc]
        assert np.array_equal(component_of(mask, rc), expect)
        (r0, r1), (c0, c1) = bounding_box(mask)
        assert np.array_equal(component_of(mask, rc, (slice(r0, r1), slice(c0, c1))), expect)


def test_thin_is_skeletonize():
    rng = np.random.default_rng(3)
    for _ in range(200):
        rows, cols = (int(v) for v in rng.integers(1, 60, size=2))
        img = rng.random((rows, cols)) < rng.uniform(0.2, 0.95)
        if rng.random() < 0.5:
            img = ndimage.binary_opening(img) | ndimage.binary_closing(img)
        if rng.random() < 0.3:  # a solid block: interior pixels that wait for the border
            r, c = (int(v) for v in rng.integers(0, 30, size=2))
            img[r : r + 25, c : c + 25] = True
        assert np.array_equal(thin(img), skeletonize(img))


def _recorded(monkeypatch, module, name: str) -> list:
    """Replace ``module.name`` by a wrapper that records what each call returns."""
    results = []
    original = getattr(module, name)

    def recorded(*args):
        results.append(original(*args))
        return results[-1]

    monkeypatch.setattr(module, name, recorded)
    return results


@pytest.mark.parametrize("budget", [thinning.LOOK_BUDGET, 10**6, 0])
def test_thinning_replayed_from_kept_runs_is_skeletonize(monkeypatch, budget):
    """Maps changed as scans change them (walls appear, blocks open, frontiers close and
    reopen), thinned in turn, with maps of another kind in between: each skeleton is
    scikit-image's, pixel for pixel, whether the replay runs to its end (budget 10**6),
    gives up at once (0) or where a fresh run is cheaper (the module's budget)."""
    monkeypatch.setattr(thinning, "LOOK_BUDGET", budget)
    runs = thinning.ThinningRuns()
    replays = _recorded(monkeypatch, thinning, "_replay")
    rng = np.random.default_rng(5)
    space = np.ones((70, 90), bool)
    space[rng.random(space.shape) < 0.01] = False
    other = np.ones((70, 90), bool)
    other[20:50, 10:80] = False
    for step in range(50):
        r, c = (int(v) for v in rng.integers(0, 60, size=2))
        space[r : r + rng.integers(1, 10), c] = False  # a wall seen
        if step % 5 == 0:
            space[r : r + 8, c : c + 8] = rng.random((8, 8)) < 0.7  # a block revealed
        image = other if step % 9 == 8 else space  # a V_I label's revealed map
        assert np.array_equal(thin(image, runs), skeletonize(image))
    done = [n for n in replays if n >= 0]  # the replays that ran to the end
    assert len(replays) >= 40
    if budget == 10**6:
        assert len(done) == len(replays)
    elif budget == 0:  # only an input equal to a kept one replays with no look
        assert len(done) < len(replays) / 2
    else:
        assert len(done) > len(replays) / 2


@pytest.mark.parametrize("cap", [16384, 256, 64])
def test_resumed_fields_are_the_fields_of_the_changed_grid(monkeypatch, cap):
    """A field resumed from the one a cache keeps for the same start (cells blocked and
    unblocked, beside the start or in blocks, with ends asked for or not) is the whole
    fresh field, cell for cell: repaired, or searched afresh when the repair would pop
    more than ``cap`` cells (or more than ``cap / 32`` changed)."""
    monkeypatch.setattr(fields, "_REPAIR_CAP", cap)
    outcomes = _recorded(monkeypatch, fields, "_repair")
    rng = np.random.default_rng(4)
    trav = rng.random((45, 50)) < 0.8
    start = [(22, 25)]
    cache = fields.FieldCache()
    for step in range(120):
        flip = rng.random(trav.shape) < rng.choice([0.0, 0.002, 0.02])
        if step % 7 == 0:  # a change beside the start
            flip[21:24, 24:27] = rng.random((3, 3)) < 0.5
            flip[22, 25] = False
        if rng.random() < 0.3:  # a block of change, like a scan
            r, c = rng.integers(0, 40, size=2)
            flip[r : r + 5, c : c + 5] = rng.random((5, 5)) < 0.5
        trav ^= flip
        ends = groups = None
        if step % 3:
            ends = np.argwhere(trav)[rng.choice(int(trav.sum()), size=3)]
            groups = np.array([1, 2, 2]) if step % 2 else None
        got = field_cells(trav, start, ends, groups, cache=cache)
        assert np.array_equal(got, distance_field_cells(trav, np.array(start)))
    assert any(outcomes) and (cap == 16384 or not all(outcomes))


def _shortcut_reference(path_rc: np.ndarray, traversable: np.ndarray) -> np.ndarray:
    """The numpy form of :func:`simplify_path_cells` (40 cells ahead, 4 samples a cell)."""
    pts = np.asarray(path_rc, dtype=float)
    keep, i = [0], 0
    while i < len(pts) - 1:
        delta = pts[i + 1 : i + 41] - pts[i]
        samples = int(np.ceil(np.linalg.norm(delta, axis=1).max() * 4)) + 2
        t = np.linspace(0.0, 1.0, samples)
        cells = np.rint(pts[i] + t[None, :, None] * delta[:, None, :]).astype(np.int64)
        visible = traversable[cells[..., 0], cells[..., 1]].all(axis=1)
        i += max(len(visible) if visible.all() else int(np.argmin(visible)), 1)
        keep.append(i)
    return pts[keep].astype(np.int64)


def test_compiled_shortcutting_keeps_the_same_cells():
    from lsp_aig_mj.planning.base import grid_path_cells, simplify_path_cells

    rng = np.random.default_rng(5)
    for _ in range(40):
        trav = ndimage.binary_opening(rng.random((60, 70)) < 0.75)
        free = np.argwhere(trav)
        a, b = (tuple(free[rng.integers(len(free))]) for _ in range(2))
        path, _ = grid_path_cells(trav, trav, a, b)
        if len(path) > 2:
            assert np.array_equal(simplify_path_cells(path, trav), _shortcut_reference(path, trav))


def test_bench_field_floor_times_three_kernels_that_agree():
    """``bench planner``'s ``field_ms``: one field over Parallel-Hallway's 42,000 cells by
    scikit-image, the compiled heap and the buckets (it refuses kernels that disagree)."""
    from pathlib import Path

    from lsp_aig_mj.bench.planner_bench import field_floor_ms
    from lsp_aig_mj.config import load_scenario

    sc = load_scenario(Path(__file__).resolve().parents[1] / "scenarios" / "parallel.yaml")
    ms = field_floor_ms(sc, 0, repeats=2)
    assert ms["cells"] == 200 * 210
    assert set(ms) == {"cells", "mcp_scikit_image", "compiled_heap", "buckets"}
    assert all(ms[k] > 0 for k in ("mcp_scikit_image", "compiled_heap", "buckets"))
