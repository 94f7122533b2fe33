"""World generators: invariants over many seeds, determinism, the ``worlds`` CLI."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import grid_reference
import numpy as np
import pytest
from scipy import ndimage

from lsp_aig_mj import grid
from lsp_aig_mj.worlds import (
    DEFAULT_INFLATION_M,
    ENVIRONMENTS,
    ROOM_KINDS,
    WORLDS,
    World,
    WorldGenerationError,
    generate,
)
from lsp_aig_mj.worlds.checks import LIDAR_RANGE_M, visible

SEEDS = range(50)
"""The property sweeps generate 50 worlds per environment: marked e2e with the CLI runs."""
GENERATED = tuple(name for name, kind in WORLDS.items() if not kind.required_params)
"""The procedural worlds (built from a seed alone): every property sweep below runs on each."""
SHAPES = {"jint": (100, 110), "ring": (190, 256), "parallel": (200, 210)}
"""The sizes the paper gives (a world not named here only keeps one size over its seeds)."""
REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def worlds() -> dict[str, list[World]]:
    return {env: [generate(env, s) for s in SEEDS] for env in GENERATED}


def _trav(world: World) -> np.ndarray:
    return ~grid_reference.inflate(world.occupancy, DEFAULT_INFLATION_M)


def _connected(mask: np.ndarray, a, b) -> bool:
    labels, _ = ndimage.label(mask, structure=np.ones((3, 3), bool))
    return bool(labels[tuple(a)] != 0 and labels[tuple(a)] == labels[tuple(b)])


def _cue_seen(world: World) -> bool:
    cells = np.argwhere(world.cue_region.mask(world.shape_cells) & ~world.occupancy)
    range_cells = LIDAR_RANGE_M / world.resolution_m
    return bool(visible(world.occupancy, world.start_rc, cells, range_cells).any())


# --- every environment ---------------------------------------------------------------


def test_registry() -> None:
    assert ENVIRONMENTS == tuple(WORLDS)
    assert set(ENVIRONMENTS) >= {"jint", "ring", "parallel", "map_file"}
    assert set(GENERATED) >= {"jint", "ring", "parallel"} and "map_file" not in GENERATED
    with pytest.raises(ValueError, match="unknown environment"):
        generate("maze", 0)
    for bad in (-1, 1.5, True, "3"):
        with pytest.raises(ValueError, match="seed"):
            generate("jint", bad)
    with pytest.raises(ValueError, match="parameter"):
        generate("ring", 0, hallway_width=3)


def test_impossible_parameters_raise_generation_error() -> None:
    with pytest.raises(WorldGenerationError, match="parallel seed 0"):
        generate("parallel", 0, inflation_m=2.5, max_attempts=2)


@pytest.mark.e2e
@pytest.mark.parametrize("env", GENERATED)
def test_grids_are_walled_and_classes_consistent(worlds, env) -> None:
    for w in worlds[env]:
        shape = SHAPES.get(env, worlds[env][0].shape_cells)
        assert w.env == env and w.shape_cells == shape and w.resolution_m == 0.4
        assert w.occupancy.dtype == bool and w.semantic.dtype == np.uint8
        occ = w.occupancy
        assert occ[0].all() and occ[-1].all() and occ[:, 0].all() and occ[:, -1].all()
        assert set(np.unique(w.semantic)) <= {grid.WALL, grid.HALLWAY, grid.RED, grid.BLUE}
        assert np.array_equal(w.semantic == grid.WALL, occ)


@pytest.mark.e2e
@pytest.mark.parametrize("env", GENERATED)
def test_rooms_are_floor_of_their_class_and_reachable(worlds, env) -> None:
    for w in worlds[env]:
        reach = np.isfinite(grid_reference.distance_field_cells(_trav(w), np.array([w.start_rc])))
        for room in w.rooms:
            assert room.kind in ROOM_KINDS
            cells = w.semantic[room.row0 : room.row1, room.col0 : room.col1]
            free = ~w.occupancy[room.row0 : room.row1, room.col0 : room.col1]
            assert (cells[free] == room.semantic).all(), room
            # Inside a room stand only the view blocks of the Parallel-Hallway's red
            # rooms and of the Ring-Office's dead ends (the middle of the room).
            if env in ("parallel", "ring") and room.kind in ("dead_end", "passage"):
                assert 0.5 < free.mean() < 0.9, room
            else:
                assert free.mean() > 0.85 if room.kind == "dead_end" else free.all(), room
            assert reach[room.row0 : room.row1, room.col0 : room.col1].any(), room


@pytest.mark.e2e
@pytest.mark.parametrize("env", GENERATED)
def test_start_and_goal_free_and_reachable(worlds, env) -> None:
    for w in worlds[env]:
        trav = _trav(w)
        for xy in (w.start_xy_m, w.goal_xy_m):
            rc = tuple(grid.xy_to_cell(xy))
            assert np.allclose(grid.cell_to_xy(rc), xy), "not at a cell centre"
            assert not w.occupancy[rc] and trav[rc]
        path = grid_reference.shortest_path_cells(trav, w.start_rc, w.goal_rc)
        assert len(path) > 0
        length = grid.path_length_cells(path)
        assert w.info["shortest_path_cells"] == pytest.approx(length, abs=0.01)
        assert w.info["shortest_path_m"] == pytest.approx(length * 0.4, abs=0.01)
        assert -np.pi <= w.start_yaw_rad <= np.pi


@pytest.mark.e2e
@pytest.mark.parametrize("env", GENERATED)
def test_deterministic_per_seed_and_varied_across_seeds(worlds, env) -> None:
    for seed in (0, 7, 49):
        a, b = worlds[env][seed], generate(env, seed)
        assert np.array_equal(a.occupancy, b.occupancy)
        assert np.array_equal(a.semantic, b.semantic)
        assert (a.start_xy_m, a.start_yaw_rad, a.goal_xy_m) == (
            b.start_xy_m,
            b.start_yaw_rad,
            b.goal_xy_m,
        )
        assert a.rooms == b.rooms and a.info == b.info
    layouts = {(w.semantic.tobytes(), w.start_xy_m, w.goal_xy_m) for w in worlds[env]}
    assert len(layouts) >= 0.9 * len(SEEDS)


@pytest.mark.e2e
@pytest.mark.parametrize("env", GENERATED)
def test_doors_are_open_and_robot_wide(worlds, env) -> None:
    for w in worlds[env]:
        for r0, c0, r1, c1 in w.info["doors"]:
            assert sorted((r1 - r0, c1 - c0)) == [1, 6]
            assert not w.occupancy[r0:r1, c0:c1].any()


def test_visible_ray_cast() -> None:
    occ = np.zeros((20, 20), bool)
    occ[:, 10] = True
    assert visible(occ, (5, 2), np.array([[5, 8], [15, 2]]), 30).all()
    assert not visible(occ, (5, 2), np.array([[5, 12]]), 30).any()
    assert not visible(occ, (5, 2), np.array([[5, 8]]), 3).any()


# --- J-Intersection --------------------------------------------------------------------


@pytest.mark.e2e
def test_jint_cue_shows_goal_branch_colour_out_of_view(worlds) -> None:
    sides = []
    for w in worlds["jint"]:
        goal_class = w.info["goal_class"]
        other = grid.BLUE if goal_class == grid.RED else grid.RED
        assert w.cue_region.kind == "cue_region" and w.cue_region.semantic == goal_class
        assert w.semantic[w.goal_rc] == goal_class
        assert w.info["branch_classes"][w.info["goal_side"]] == goal_class
        assert not _cue_seen(w)
        trav = _trav(w)
        assert _connected(trav & (w.semantic != other), w.start_rc, w.goal_rc)
        above_start = np.arange(w.shape_cells[0])[:, None] > w.start_rc[0]
        cut = trav & ~((w.semantic == goal_class) & above_start)
        assert not _connected(cut, w.start_rc, w.goal_rc), "the wrong branch reaches the goal"
        sides.append(w.info["goal_side"])
    assert 15 <= sides.count("left") <= 35


# --- Parallel-Hallway ------------------------------------------------------------------


def _free_on_border(w: World, room) -> int:
    ring = np.zeros(w.shape_cells, bool)
    ring[room.row0 - 1 : room.row1 + 1, room.col0 - 1 : room.col1 + 1] = True
    ring[room.row0 : room.row1, room.col0 : room.col1] = False
    return int((ring & ~w.occupancy).sum())


@pytest.mark.e2e
def test_parallel_map_room_passages_and_task(worlds) -> None:
    ends = []
    for w in worlds["parallel"]:
        halls = sorted(w.rooms_of("hallway"), key=lambda h: h.row0)
        assert len(halls) == 3 and all(h.row1 - h.row0 == 11 for h in halls)
        top, maps = halls[-1], w.rooms_of("map_room")
        assert len(maps) == 1 and w.map_room == maps[0] and w.map_room.semantic == grid.BLUE
        m = w.map_room
        assert m.row0 < top.row1 and top.row0 < m.row1
        assert m.col1 == top.col0 - 1 or m.col0 == top.col1 + 1
        ends.append("left" if m.col1 == top.col0 - 1 else "right")
        assert not m.contains_cell(w.goal_rc) and not m.contains_cell(w.start_rc)
        # The lab's task: start in the map room's hallway, goal in the far outer one.
        assert top.contains_cell(w.start_rc) and halls[0].contains_cell(w.goal_rc)
        assert w.info["shortest_path_cells"] >= 220
        for lower, upper in zip(halls[:-1], halls[1:], strict=True):
            between = [
                p
                for p in w.rooms_of("passage")
                if (p.row0, p.row1) == (lower.row1 + 1, upper.row0 - 1)
            ]
            assert len(between) == 1
        assert len(w.rooms_of("passage")) == 2
        for room in w.rooms_of("dead_end") + w.rooms_of("passage") + maps:
            size = sorted((room.row1 - room.row0, room.col1 - room.col0))
            assert size == [20, 28] or room.kind == "passage"
            assert room.semantic == (grid.BLUE if room.kind == "map_room" else grid.RED)
            doors = 2 if room.kind == "passage" else 1
            assert _free_on_border(w, room) == 6 * doors, room
    assert 15 <= ends.count("left") <= 35


@pytest.mark.e2e
def test_parallel_rooms_hide_their_far_side_behind_a_block(worlds) -> None:
    """The lab's add_blocks: a red room is a 7-cell ring round a solid block, so its
    doorway does not show the room's far wall; rooms hang below their hallway only."""
    for w in worlds["parallel"][:4]:
        halls = sorted(w.rooms_of("hallway"), key=lambda h: h.row0)
        for room in w.rooms_of("dead_end") + w.rooms_of("passage"):
            inside = w.occupancy[room.row0 : room.row1, room.col0 : room.col1]
            core = inside[7:-7, 7:-7]
            assert core.all() and core.size > 0, room
            ring = inside.copy()
            ring[7:-7, 7:-7] = True
            assert not ring.all() and (~inside).sum() == inside.size - core.size
            if room.kind == "passage" or room.row1 - room.row0 != 20:
                continue  # hallway-end rooms open sideways
            # One doorway cell in the room's hallway wall; the block hides the far half.
            door = [d for d in w.info["doors"] if _door_of(d, room)][0]
            origin = (door[0], (door[1] + door[3]) // 2)
            free = np.argwhere(~w.occupancy[room.row0 : room.row1, room.col0 : room.col1])
            seen = visible(w.occupancy, origin, free + [room.row0, room.col0], 30.0)
            assert 0.2 < seen.mean() < 0.8, (room, seen.mean())
            # Rooms hang below their hallway (y grows with the row): none sits on top of one.
            assert all(room.row0 != h.row1 + 1 for h in halls)


def test_parallel_block_margin_parameter() -> None:
    """``block_margin_cells`` sets the free ring; 10 leaves no block, so a doorway shows
    most of a dead end; the layout (rooms, doors, start, goal) does not change."""
    base = generate("parallel", 3)
    for margin, core_cells in ((9, 2 * 10), (10, 0)):
        w = generate("parallel", 3, block_margin_cells=margin)
        assert (w.start_rc, w.goal_rc, w.info["doors"]) == (
            base.start_rc,
            base.goal_rc,
            base.info["doors"],
        )
        for room in w.rooms_of("dead_end"):
            if room.row1 - room.row0 != 20:
                continue  # hallway-end rooms lie across the hallway
            inside = w.occupancy[room.row0 : room.row1, room.col0 : room.col1]
            assert inside.sum() == core_cells, (margin, room)
            assert inside.sum() < base.occupancy[room.row0 : room.row1, room.col0 : room.col1].sum()
            if margin == 10:  # from the middle of its door a dead end is all but seen whole
                door = [d for d in w.info["doors"] if _door_of(d, room)][0]
                origin = (door[0], (door[1] + door[3]) // 2)
                free = np.argwhere(~inside) + [room.row0, room.col0]
                assert visible(w.occupancy, origin, free, 30.0).mean() > 0.85, room
    with pytest.raises(ValueError, match="block_margin_cells"):
        generate("parallel", 3, block_margin_cells=0)
    with pytest.raises(ValueError, match="block_margin_cells"):
        generate("parallel", 3, block_margin_cells=7.5)


def _door_of(door, room) -> bool:
    r0, c0, r1, c1 = door
    return (r0 == room.row0 - 1 or r0 == room.row1) and room.col0 <= c0 and c1 <= room.col1


@pytest.mark.e2e
def test_parallel_start_and_goal_are_in_the_two_outer_hallways(worlds) -> None:
    for w in worlds["parallel"]:
        mids = [(h.row0 + h.row1) / 2 for h in w.rooms_of("hallway")]
        nearest = [int(np.argmin([abs(rc[0] - m) for m in mids])) for rc in (w.start_rc, w.goal_rc)]
        top = int(np.argmax(mids))
        assert nearest[0] == top and nearest[1] == int(np.argmin(mids))


# --- Ring-Office -----------------------------------------------------------------------


def _free_run(occ: np.ndarray, rc, step) -> int:
    r, c, n = rc[0], rc[1], 0
    while not occ[r + step[0], c + step[1]]:
        r, c, n = r + step[0], c + step[1], n + 1
    return n


@pytest.mark.e2e
def test_ring_three_way_start_and_cue(worlds) -> None:
    sides = []
    for w in worlds["ring"]:
        runs = sorted(
            _free_run(w.occupancy, w.start_rc, s) for s in ((1, 0), (-1, 0), (0, 1), (0, -1))
        )
        assert runs[0] <= 5 and runs[1] >= 11, runs
        goal_side, classes = w.info["goal_side"], w.info["hallway_classes"]
        assert {classes["left"], classes["right"]} == {grid.RED, grid.BLUE}
        assert w.cue_region.semantic == classes[goal_side] == w.info["goal_class"]
        assert not _cue_seen(w)
        trav = _trav(w)
        r, c = w.start_rc
        for side, sign in (("left", -1), ("right", +1)):
            block = np.zeros_like(trav)
            cols = sorted((c + sign * 8, c + sign * 12))
            block[r - 6 : r + 7, cols[0] : cols[1]] = True
            reachable = _connected(trav & ~block, w.start_rc, w.goal_rc)
            assert reachable == (side != goal_side), "only the goal-side hallway may lead there"
        assert len(w.rooms_of("dead_end")) >= 20
        sides.append(goal_side)
    assert 15 <= sides.count("left") <= 35


@pytest.mark.e2e
def test_ring_rooms_are_blocked_from_the_hallways(worlds) -> None:
    """Walking the hallways' centre lines shows no more than part of each dead-end room:
    the view block hides the rest, which is what lures an optimistic planner inside."""
    range_cells = LIDAR_RANGE_M / grid.RESOLUTION_M
    for w in worlds["ring"][:2]:
        origins = []
        for hall in w.rooms_of("hallway"):
            mid_r, mid_c = (hall.row0 + hall.row1) // 2, (hall.col0 + hall.col1) // 2
            if hall.row1 - hall.row0 > hall.col1 - hall.col0:
                origins += [(r, mid_c) for r in range(hall.row0, hall.row1, 4)]
            else:
                origins += [(mid_r, c) for c in range(hall.col0, hall.col1, 4)]
        goal_room = [r for r in w.rooms_of("dead_end") if r.contains_cell(w.goal_rc)]
        hidden_fractions = []
        for room in w.rooms_of("dead_end"):
            if room in goal_room:
                continue
            cells = np.argwhere(room.mask(w.shape_cells) & ~w.occupancy)
            seen = np.zeros(len(cells), bool)
            for o in origins:
                seen |= visible(w.occupancy, o, cells, range_cells)
            hidden_fractions.append(1.0 - seen.mean())
        assert min(hidden_fractions) >= 0.2, hidden_fractions


# --- CLI -------------------------------------------------------------------------------


def _cli(*args: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(REPO), MPLBACKEND="Agg")
    cmd = [sys.executable, "-m", "lsp_aig_mj.worlds", *args]
    return subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=REPO, timeout=60)


@pytest.mark.e2e
def test_cli_help_and_summary() -> None:
    out = _cli("--help")
    assert out.returncode == 0 and "--seed" in out.stdout
    out = _cli("ring", "--seed", "3")
    assert out.returncode == 0 and out.stdout.startswith("ring seed 3:")


@pytest.mark.e2e
def test_cli_json() -> None:
    pytest.importorskip("lsp_aig_mj.sim.arena")
    out = _cli("parallel", "--seed", "4", "--json")
    assert out.returncode == 0, out.stderr
    stats = json.loads(out.stdout.strip().splitlines()[-1])
    world = generate("parallel", 4)
    assert stats["env"] == "parallel" and stats["seed"] == 4 and stats["resolution_m"] == 0.4
    assert stats["shape_cells"] == [200, 210]
    assert stats["start_xy_m"] == list(world.start_xy_m)
    assert stats["goal_xy_m"] == list(world.goal_xy_m)
    assert stats["shortest_path_m"] == world.info["shortest_path_m"] >= 220 * 0.4
    assert stats["rooms"] == world.room_counts() and stats["rooms"]["map_room"] == 1
    assert stats["geoms"]["total"] > 0


@pytest.mark.e2e
def test_cli_png_and_mjcf(tmp_path) -> None:
    png = tmp_path / "map.png"
    out = _cli("jint", "--seed", "2", "--png", str(png))
    assert out.returncode == 0, out.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["map.png"], "temporary file left"
    pytest.importorskip("lsp_aig_mj.sim.arena")
    xml = tmp_path / "arena.xml"
    out = _cli("ring", "--seed", "1", "--mjcf", str(xml))
    assert out.returncode == 0, out.stderr
    assert xml.read_text().lstrip().startswith("<mujoco")


@pytest.mark.e2e
def test_cli_makes_the_folder_of_its_outputs(tmp_path) -> None:
    """``--png logs/x.png`` from a directory with no ``logs/`` yet: the folder is made."""
    png, xml = tmp_path / "new" / "map.png", tmp_path / "other" / "deep" / "arena.xml"
    out = _cli("jint", "--seed", "2", "--png", str(png), "--mjcf", str(xml))
    assert out.returncode == 0, out.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and xml.read_text().startswith("<")


@pytest.mark.e2e
@pytest.mark.parametrize(
    ("args", "names"),
    [
        (["maze", "--seed", "1"], "env"),
        (["jint", "--seed", "-1"], "--seed"),
        (["jint", "--seed", "1.5"], "--seed"),
        (["jint", "--png", "/proc/missing/x.png"], "--png"),  # a folder that cannot be made
        (["jint", "--png", "/proc/x.png"], "--png"),
        (["jint", "--png", "{tmp}"], "--png"),
        (["ring", "--png", "{tmp}/keep.png", "--mjcf", "{tmp}/keep.png/x.xml"], "--mjcf"),
    ],
)
def test_cli_bad_input(tmp_path, args, names) -> None:
    keep = tmp_path / "keep.png"
    keep.write_bytes(b"old")
    out = _cli(*(a.format(tmp=tmp_path) for a in args))
    lines = out.stderr.strip().splitlines()
    assert out.returncode == 2 and len(lines) == 1, out.stderr
    assert lines[0].startswith("error:") and names in lines[0]
    assert "Traceback" not in out.stderr and out.stdout == ""
    assert keep.read_bytes() == b"old" and sorted(p.name for p in tmp_path.iterdir()) == [
        "keep.png"
    ]


def test_parallel_any_hallway_start_takes_the_labs_columns_in_any_hallway() -> None:
    """``start="any_hallway"``: start at column <= 50 in one hallway, goal at column >= 140
    in another, >= 220 cells apart; over seeds every hallway holds starts, the top one
    (the map room's) about half of them."""
    starts = []
    for seed in range(40):
        w = generate("parallel", seed, start="any_hallway")
        rows = w.info["hallway_rows"]
        hall = [i for i, (r0, r1) in enumerate(rows) if r0 <= w.start_rc[0] < r1]
        goal = [i for i, (r0, r1) in enumerate(rows) if r0 <= w.goal_rc[0] < r1]
        assert len(hall) == 1 and len(goal) == 1 and hall != goal
        assert w.start_rc[1] <= 50 and w.goal_rc[1] >= 140
        assert w.info["shortest_path_cells"] >= 220
        assert not w.map_room.contains_cell(w.start_rc)
        starts.append(hall[0])
    assert set(starts) == {0, 1, 2}
    assert 0.4 <= starts.count(2) / len(starts) <= 0.75


def test_parallel_near_goal_starts_in_the_hallway_next_to_the_goal() -> None:
    for seed in range(10):
        w = generate("parallel", seed, start="near_goal")
        rows = w.info["hallway_rows"]  # by increasing y; the last is the top one
        hall_of = [i for i, (r0, r1) in enumerate(rows) if r0 <= w.start_rc[0] < r1]
        assert hall_of and hall_of[0] in (0, 1), "start in the bottom or middle hallway"
        goal_hall = 1 - hall_of[0]
        g0, g1 = rows[goal_hall]
        # The goal is in the other of the two, or in a room opening onto it.
        assert g0 - 21 <= w.goal_rc[0] < g1 + 21
        assert w.start_rc[1] <= 50 and w.goal_rc[1] >= 140
        assert w.info["shortest_path_cells"] >= 220
    with pytest.raises(ValueError, match="start"):
        generate("parallel", 0, start="far")
    with pytest.raises(ValueError, match="unknown jint parameter"):
        generate("jint", 0, start="near_goal")
