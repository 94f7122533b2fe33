"""The ``map_file`` world: map_server's rules, resampling, messy maps, bad input, a trial."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from test_config import assert_bad_input, run_cli

from lsp_aig_mj import grid
from lsp_aig_mj.config import ConfigError, load_scenario
from lsp_aig_mj.sim import Pose2D, Sim, build_arena
from lsp_aig_mj.sim.arena import merge_rectangles
from lsp_aig_mj.worlds import generate
from lsp_aig_mj.worlds.map_grid import block_counts, cell_pixel_ranges, remove_specks
from lsp_aig_mj.worlds.map_io import MapFileError, occupancy_values, read_map, read_map_yaml
from lsp_aig_mj.worlds.office_map import draw_office

ROOT = Path(__file__).resolve().parents[1]
OFFICE = ROOT / "scenarios" / "maps" / "office.yaml"
SCENARIO = ROOT / "scenarios" / "map_file.yaml"
HEADER = "resolution: 0.05\norigin: [0.0, 0.0, 0.0]\noccupied_thresh: 0.65\nfree_thresh: 0.25\n"


def room_map(folder: Path, size_px: tuple[int, int] = (120, 200), **yaml_keys) -> Path:
    """A walled 6 m x 10 m room (0.05 m pixels) as ``room.yaml`` + ``room.pgm``."""
    grey = np.full(size_px, 254, np.uint8)
    grey[:4], grey[-4:], grey[:, :4], grey[:, -4:] = 0, 0, 0, 0
    Image.fromarray(grey).save(folder / "room.pgm")
    keys = {"image": "room.pgm", **yaml_keys}
    text = HEADER + "".join(f"{k}: {v}\n" for k, v in keys.items())
    (folder / "room.yaml").write_text(text)
    return folder / "room.yaml"


def meta(mode="trinary", negate=False, occ=0.65, free=0.25):
    from lsp_aig_mj.worlds.map_io import MapMeta

    return MapMeta(Path("m.yaml"), Path("m.pgm"), 0.05, (0, 0), 0.0, occ, free, negate, mode)


# --------------------------------------------------------------------------- map_server rules


def test_trinary_and_negate_against_hand_computed_pixels():
    grey = np.array([[0, 89, 90, 191, 192, 254, 255]], np.uint8)
    # p = 1 - g/255: 1.0, 0.651, 0.647, 0.251, 0.247, 0.004, 0.0
    assert occupancy_values(grey, None, meta()).tolist() == [[100, 100, -1, -1, 0, 0, 0]]
    # negated, p = g/255: 0.0, 0.349, 0.353, 0.749, 0.753, 0.996, 1.0
    assert occupancy_values(grey, None, meta(negate=True)).tolist() == [
        [0, -1, -1, 100, 100, 100, 100]
    ]


def test_free_thresh_compares_in_float32_as_nav2():
    # 205 (map_saver's unknown): p = 1 - 205/255 = 0.19607843 in float32, above 0.196.
    grey = np.array([[205]], np.uint8)
    assert occupancy_values(grey, None, meta(free=0.196)).item() == -1
    assert occupancy_values(grey, None, meta(free=0.25)).item() == 0


def test_scale_mode_and_alpha():
    grey = np.array([[0, 128, 160, 254]], np.uint8)
    # p(128) = 0.498 -> round(100 (0.498 - 0.25) / 0.4) = 62; p(160) = 0.3725 -> 31
    values = occupancy_values(grey, None, meta(mode="scale"))
    assert values.tolist() == [[100, 62, 31, 0]]
    alpha = np.array([[255, 255, 254, 0]], np.uint8)
    assert occupancy_values(grey, alpha, meta(mode="scale")).tolist() == [[100, 62, -1, -1]]
    assert occupancy_values(grey, None, meta()).tolist() == [[100, -1, -1, 0]]


def test_raw_mode_keeps_values_and_unknowns_the_rest():
    grey = np.array([[0, 50, 100, 101, 255]], np.uint8)
    assert occupancy_values(grey, None, meta(mode="raw")).tolist() == [[0, 50, 100, -1, -1]]


def test_image_rows_are_flipped_so_row_zero_is_the_origin(tmp_path):
    path = room_map(tmp_path)
    grey = np.asarray(Image.open(tmp_path / "room.pgm")).copy()
    grey[4:10, 4:10] = 0  # a block at the image's top-left corner
    Image.fromarray(grey).save(tmp_path / "room.pgm")
    values = read_map(path).values
    assert (values[-10:-4, 4:10] == 100).all() and (values[4:10, 4:10] == 0).all()


# --------------------------------------------------------------------------- resampling


def test_conservative_resampling_any_ratio():
    rng = np.random.default_rng(0)
    for px_m, cell_m in ((0.05, 0.4), (0.03, 0.4), (0.5, 0.4), (0.07, 0.2)):
        walls = rng.random((37, 53)) < 0.02
        rows, rows_out, n_rows = cell_pixel_ranges(walls.shape[0], px_m, cell_m)
        cols, cols_out, n_cols = cell_pixel_ranges(walls.shape[1], px_m, cell_m)
        got = block_counts(walls, rows, cols) > 0
        want = np.zeros((n_rows, n_cols), bool)  # the plain version: each pixel's cells
        for r, c in np.argwhere(walls):
            y0, y1 = r * px_m / cell_m + 1, (r + 1) * px_m / cell_m + 1  # +1: the pad ring
            x0, x1 = c * px_m / cell_m + 1, (c + 1) * px_m / cell_m + 1
            want[int(np.floor(y0 + 1e-9)) : int(np.ceil(y1 - 1e-9)),
                 int(np.floor(x0 + 1e-9)) : int(np.ceil(x1 - 1e-9))] = True
        assert np.array_equal(got, want), (px_m, cell_m)
        assert rows_out[0] and rows_out[-1] and not rows_out[1:-2].any()


def test_one_wall_pixel_walls_its_cell_and_straddling_pixels_both(tmp_path):
    path = room_map(tmp_path)
    grey = np.asarray(Image.open(tmp_path / "room.pgm")).copy()
    grey[-61, 40] = grey[-61, 41] = grey[-62, 40] = grey[-62, 41] = 0  # 4 px at x=2.0 m
    Image.fromarray(grey).save(tmp_path / "room.pgm")
    w = generate("map_file", 0, map=str(path), speck_max_area_m2=0, min_separation_m=1)
    # pixels 40, 41 span x 2.00-2.10 m: cell columns 5 (2.0-2.4) + the pad ring -> 6
    assert w.occupancy[1 + 60 // 8, 1 + 40 // 8]
    assert w.occupancy[1 + 60 // 8 - 1, 6] or w.occupancy[1 + 60 // 8, 6]


def test_specks_become_floor_and_big_blobs_stay():
    walls = np.zeros((30, 30), bool)
    walls[5, 5] = True
    walls[10:12, 10:12] = True
    walls[20:26, 20:26] = True
    out = remove_specks(walls, 4)
    assert not out[5, 5] and not out[10:12, 10:12].any() and out[20:26, 20:26].all()


# --------------------------------------------------------------------------- box merging


def test_merged_boxes_cover_exactly_the_occupied_cells():
    rng = np.random.default_rng(1)
    for trial in range(40):
        mask = rng.random((int(rng.integers(1, 30)), int(rng.integers(1, 30)))) < rng.random()
        cover = np.zeros(mask.shape, int)
        rects = merge_rectangles(mask)
        for r0, c0, r1, c1 in rects:
            cover[r0:r1, c0:c1] += 1
        assert np.array_equal(cover, mask.astype(int)), trial
        assert len(rects) <= mask.sum()


def test_merged_boxes_may_run_over_spare_cells_only():
    rng = np.random.default_rng(2)
    for trial in range(40):
        shape = (int(rng.integers(1, 30)), int(rng.integers(1, 30)))
        mask = rng.random(shape) < rng.random()
        spare = ~mask & (rng.random(shape) < rng.random())
        cover = np.zeros(shape, int)
        rects = merge_rectangles(mask, spare)
        for r0, c0, r1, c1 in rects:
            cover[r0:r1, c0:c1] += 1
        assert np.array_equal(cover[mask], np.ones(mask.sum(), int)), trial  # once each
        assert not cover[~mask & ~spare].any(), trial  # nothing else but spare cells
        assert len(rects) <= len(merge_rectangles(mask)), trial
    ring = np.ones((20, 30), bool)
    ring[1:-1, 1:-1] = False
    assert merge_rectangles(~ring, ring) == [(1, 0, 20, 30)]  # a walled floor: one box


def office_without_labels(folder: Path) -> Path:
    """The office map with its grey image only: every floor cell a hallway."""
    text = OFFICE.read_text().replace("labels: office_labels.png\n", "")
    path = folder / "office.yaml"
    path.write_text(text.replace("image: office.pgm", f"image: {OFFICE.parent / 'office.pgm'}"))
    return path


def scans_at(world, poses) -> list:
    sim = Sim(world)
    out = []
    for pose in poses:
        sim.teleport(pose)
        out.append(sim.scan())
    return out


@pytest.mark.parametrize("labelled", [True, False])
def test_arena_boxes_cover_the_map_and_scans_match_the_cell_by_cell_floor(tmp_path, labelled):
    path = OFFICE if labelled else office_without_labels(tmp_path)
    world = generate("map_file", 0, map=str(path))
    arena = build_arena(world)
    cover = np.zeros(world.shape_cells, int)
    for r0, c0, r1, c1 in arena.wall_rects:
        cover[r0:r1, c0:c1] += 1
    assert np.array_equal(cover, world.occupancy.astype(int))  # walls: the occupied cells
    for cls, rects in arena.floor_rects.items():
        cover = np.zeros(world.shape_cells, int)
        for r0, c0, r1, c1 in rects:
            cover[r0:r1, c0:c1] += 1
        own = ~world.occupancy & (world.semantic == cls)
        assert (cover[own] == 1).all() and not cover[~own & ~world.occupancy].any()
    if not labelled:
        assert len(arena.floor_rects[grid.HALLWAY]) == 1
    # The floor run under the walls scans as the old floor of one patch per free run.
    reference = dataclasses.replace(world, floor_under_walls=False)
    assert len(build_arena(reference).spec.geoms) > len(arena.spec.geoms)
    rng = np.random.default_rng(0)
    free = np.argwhere(~world.occupancy)
    poses = [Pose2D(*(world.cell_centre_xy(free[i]) + rng.uniform(-0.2, 0.2, 2)),
                    rng.uniform(-np.pi, np.pi)) for i in rng.choice(len(free), 30)]
    for new, old in zip(scans_at(world, poses), scans_at(reference, poses), strict=True):
        assert np.array_equal(new.ranges_m, old.ranges_m)
        assert np.array_equal(new.hit_class, old.hit_class)
        assert np.array_equal(new.floor_class, old.floor_class)
        assert np.array_equal(new.floor_xy_m, old.floor_xy_m)


# --------------------------------------------------------------------------- the world


def test_office_map_files_are_what_the_function_draws():
    grey, labels = draw_office()
    assert np.array_equal(np.asarray(Image.open(OFFICE.parent / "office.pgm")), grey)
    assert np.array_equal(np.asarray(Image.open(OFFICE.parent / "office_labels.png")), labels)


def test_office_world_is_checked_and_deterministic():
    a = generate("map_file", 3, map=str(OFFICE))
    b = generate("map_file", 3, map=str(OFFICE))
    assert np.array_equal(a.occupancy, b.occupancy)
    assert (a.start_xy_m, a.start_yaw_rad, a.goal_xy_m) == (b.start_xy_m, b.start_yaw_rad,
                                                             b.goal_xy_m)
    assert a.info["shortest_path_m"] >= 20.0  # min_separation_m's default
    assert a.info["dropped_floor_cells"] > 0  # the closet
    assert {grid.RED, grid.BLUE} <= set(np.unique(a.semantic))
    assert a.rooms == [] and a.shape_cells == (42, 62)
    c = generate("map_file", 4, map=str(OFFICE))
    assert (c.start_xy_m, c.goal_xy_m) != (a.start_xy_m, a.goal_xy_m)


def test_given_start_and_goal_in_the_map_frame_with_origin_and_yaw(tmp_path):
    path = room_map(tmp_path, origin="[10.0, -5.0, 0.0]")
    w = generate("map_file", 0, map=str(path), start_xy_m=[11.5, -3.5], goal_xy_m=[18.5, -1.1])
    # (1.5, 1.5) m into the image, 0.4 m of wall ring round it: cell (4, 4), centre 1.8 m
    assert w.start_xy_m == (1.8, 1.8) and w.goal_xy_m == (9.0, 4.2)
    assert w.info["map_start_xy_m"] == [11.4, -3.6] and w.info["map_goal_xy_m"] == [18.6, -1.2]
    rot = room_map(tmp_path, origin=f"[1.0, 2.0, {np.pi / 2}]")
    w = generate("map_file", 0, map=str(rot), start_xy_m=[-0.5, 3.5], start_yaw_rad=np.pi / 2,
                 min_separation_m=3)
    # the image's x axis points along the map's y: (-0.5, 3.5) is 1.5 m along both image axes
    assert w.start_xy_m == (1.8, 1.8)
    assert w.start_yaw_rad == pytest.approx(0.0)


def test_a_folder_of_maps_gives_one_map_per_seed(tmp_path):
    for name, size in (("a", (120, 200)), ("b", (160, 160))):
        (tmp_path / name).mkdir()
        room_map(tmp_path / name, size)
        (tmp_path / name / "room.yaml").rename(tmp_path / f"{name}.yaml")
        text = (tmp_path / f"{name}.yaml").read_text().replace("room.pgm", f"{name}/room.pgm")
        (tmp_path / f"{name}.yaml").write_text(text)
    shapes = [generate("map_file", s, map=str(tmp_path), min_separation_m=2).shape_cells
              for s in range(4)]
    assert shapes[0] == shapes[2] != shapes[1] == shapes[3]


# --------------------------------------------------------------------------- bad input


BAD = {
    "missing image": ({"image": "nowhere.pgm"}, "image: no such file"),
    "unknown mode": ({"mode": "fancy"}, "mode: 'fancy' is not one of trinary, scale, raw"),
    "thresholds out of order": ({"free_thresh": 0.7}, "expected 0 <= free_thresh < occupied"),
    "absolute image of another machine": ({"image": "/home/someone/maps/room.pgm"},
                                          "exists: write 'image: room.pgm'"),
    "origin": ({"origin": "[1, 2]"}, "origin: expected [x, y, yaw]"),
    "not a map": ({"image": "room.yaml"}, "not an image PIL can read"),
}


def _scenario_with(tmp_path: Path, params: str) -> Path:
    text = SCENARIO.read_text().replace("    map: maps/office.yaml", params)
    (tmp_path / "sc.yaml").write_text(text)
    return tmp_path / "sc.yaml"


@pytest.mark.parametrize("case", list(BAD))
def test_malformed_map_file_is_one_line_exit_2(tmp_path, case):
    room_map(tmp_path)
    keys, message = BAD[case]
    text = (tmp_path / "room.yaml").read_text()
    for k, v in keys.items():
        text = "\n".join(ln for ln in text.splitlines() if not ln.startswith(f"{k}:"))
        text += f"\n{k}: {v}\n"
    (tmp_path / "bad.yaml").write_text(text)
    out = tmp_path / "out"
    sc = _scenario_with(tmp_path, "    map: bad.yaml")
    res = run_cli(sc, "--out", out)
    line = assert_bad_input(res, out, str(sc), "environment", "params")
    assert message in line and "bad.yaml" in line


@pytest.mark.parametrize(
    "params, message",
    [("    map: empty.yaml", "no free space"),
     ("    map: room.yaml\n    start_xy_m: [0.05, 3.0]", "start_xy_m [0.05, 3.0] is in a wall"),
     ("    map: room.yaml\n    goal_xy_m: [50.0, 3.0]", "goal_xy_m [50.0, 3.0] lies off the map"),
     ("    map: room.yaml\n    speckles: 3", "unknown map_file parameter(s) ['speckles']"),
     ("    map: room.yaml\n    unknown: maybe", "unknown: Input should be 'wall' or 'free'"),
     ("    map: nowhere/", "no such map YAML or folder")],
)
def test_bad_map_world_parameters_are_one_line_exit_2(tmp_path, params, message):
    room_map(tmp_path)
    Image.fromarray(np.zeros((50, 50), np.uint8)).save(tmp_path / "empty.pgm")
    (tmp_path / "empty.yaml").write_text(HEADER + "image: empty.pgm\n")
    out = tmp_path / "out"
    sc = _scenario_with(tmp_path, params)
    res = run_cli(sc, "--out", out)
    line = assert_bad_input(res, out, str(sc), "environment", "params")
    assert message in line


def test_map_path_resolves_from_the_scenario_file_or_the_working_directory(tmp_path,
                                                                          monkeypatch):
    sc = load_scenario(SCENARIO)
    assert Path(sc.environment.params["map"]) == SCENARIO.parent / "maps" / "office.yaml"
    monkeypatch.chdir(ROOT / "scenarios")
    sc = load_scenario(SCENARIO, ["environment.params.map=maps/office.yaml"])
    assert sc.environment.params["map"] == "maps/office.yaml"
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError, match="maps/office.yaml: map: no such map YAML"):
        load_scenario(SCENARIO, ["environment.params.map=maps/office.yaml"])


def test_the_worlds_cli_takes_map_parameters(tmp_path):
    cmd = [sys.executable, "-m", "lsp_aig_mj.worlds", "map_file", "--param", f"map={OFFICE}",
           "--json", "--png", tmp_path / "o.png", "--mjcf", tmp_path / "o.xml"]
    res = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert res.returncode == 0, res.stderr
    assert '"env": "map_file"' in res.stdout and (tmp_path / "o.png").stat().st_size > 0
    res = subprocess.run(cmd[:4], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert res.returncode == 2 and res.stderr.strip() == (
        "error: argument --param: map: required (see the map_file world's parameters)"
    )


def test_read_map_yaml_reads_nav2_fields(tmp_path):
    path = room_map(tmp_path, negate="true", mode="scale")
    m = read_map_yaml(path)
    assert m.negate and m.mode == "scale" and m.image_path == tmp_path / "room.pgm"
    room_map(tmp_path, labels="other.png")
    with pytest.raises(MapFileError, match="labels: no such file .*other.png"):
        read_map(path)


# --------------------------------------------------------------------------- a trial


@pytest.mark.e2e
def test_physics_trial_on_the_office_reaches_the_goal(tmp_path):
    from lsp_aig_mj.trial import TrialSpec, run_trial

    sc = load_scenario(SCENARIO, ["planner.name=naive", "logging.enabled=false"])
    summary = run_trial(TrialSpec(sc, "naive", 0, tmp_path))
    assert summary["success"] and summary["environment"] == "map_file"
