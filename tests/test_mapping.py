"""PartialMap from real MuJoCo scans, against the known map."""

from __future__ import annotations

import numpy as np

from lsp_aig_mj.grid import FREE, OCCUPIED, UNKNOWN, WALL, in_bounds, xy_to_cell
from lsp_aig_mj.mapping import UNKNOWN_CLASS, PartialMap, Scan
from lsp_aig_mj.sim import Pose2D, Sim


def grid_visible_cells(
    occ: np.ndarray, origin_xy_m, range_m: float, res: float = 0.4
) -> np.ndarray:
    """Reference visibility: march 3600 rays in 1 cm steps until the first wall cell."""
    angles = np.linspace(-np.pi, np.pi, 3600, endpoint=False)
    steps = np.arange(0.0, range_m, 0.01)
    pts = (
        np.asarray(origin_xy_m)[None, None]
        + steps[None, :, None] * np.stack([np.cos(angles), np.sin(angles)], -1)[:, None]
    )
    cells = xy_to_cell(pts, res)
    inside = in_bounds(cells, occ.shape)
    cells = np.where(inside[..., None], cells, 0)
    blocked = occ[cells[..., 0], cells[..., 1]] | ~inside
    before = np.cumsum(blocked, axis=1) == 0
    visible = np.zeros(occ.shape, bool)
    vc = cells[before]
    visible[vc[:, 0], vc[:, 1]] = True
    return visible


def test_scan_free_space_never_crosses_walls_and_covers_visible(box_world) -> None:
    sim = Sim(box_world)
    for pose in [Pose2D(4.2, 8.2, 0.0), Pose2D(14.0, 3.0, 1.0), Pose2D(11.0, 7.9, -2.0)]:
        sim.teleport(pose)
        pmap = PartialMap(box_world.shape_cells)
        assert pmap.update(sim.scan())
        free = pmap.occupancy == FREE
        assert not np.any(free & box_world.occupancy), "free space through a wall"
        assert np.all(box_world.occupancy[pmap.occupancy == OCCUPIED])
        visible = grid_visible_cells(box_world.occupancy, pose.xy, sim.lidar_cfg.range_m)
        coverage = (free & visible).sum() / visible.sum()
        assert coverage >= 0.95, coverage


def test_classes_land_where_the_known_map_has_them(box_world) -> None:
    sim = Sim(box_world)
    pmap = PartialMap(box_world.shape_cells)
    for x in (4.2, 8.0, 14.0, 18.0):
        sim.teleport(Pose2D(x, 8.2, 0.0))
        pmap.update(sim.scan())
    seen = pmap.semantic != UNKNOWN_CLASS
    assert seen.sum() > 200
    assert np.mean(pmap.semantic[seen] == box_world.semantic[seen]) > 0.99
    assert np.all(pmap.semantic[pmap.occupancy == OCCUPIED] == WALL)
    # The blue patch (rows 5-10, cols 45-50) was seen through the sensor.
    assert np.any(pmap.semantic[5:11, 45:51] == 3)


def test_update_is_idempotent_and_versioned(box_world) -> None:
    sim = Sim(box_world)
    pmap = PartialMap(box_world.shape_cells)
    scan = sim.scan()
    assert pmap.update(scan) and pmap.version == 1
    assert not pmap.update(scan) and pmap.version == 1


def test_hand_computed_single_beam() -> None:
    pmap = PartialMap((5, 10), resolution_m=1.0)
    scan = Scan(
        time_s=0.0,
        origin_xy_m=np.array([0.5, 2.5]),
        angles_rad=np.array([0.0]),
        ranges_m=np.array([3.5]),
        hit_class=np.array([WALL], np.int8),
        max_range_m=12.0,
        floor_xy_m=np.array([[1.5, 2.5]]),
        floor_class=np.array([2], np.int8),
    )
    pmap.update(scan)
    row = pmap.occupancy[2]
    assert list(row[:5]) == [FREE, FREE, FREE, FREE, OCCUPIED]
    assert np.all(row[5:] == UNKNOWN) and np.all(pmap.occupancy[[0, 1, 3, 4]] == UNKNOWN)
    assert pmap.semantic[2, 1] == 2 and pmap.semantic[2, 4] == WALL


def test_reveal_merges_known_region(box_world) -> None:
    pmap = PartialMap(box_world.shape_cells)
    mask = np.zeros(box_world.shape_cells, bool)
    mask[:, 31:] = True
    assert pmap.reveal(mask, box_world.occupancy, box_world.semantic)
    assert np.all(pmap.occupancy[:, :31] == UNKNOWN)
    right = pmap.occupancy[:, 31:]
    assert np.array_equal(right == OCCUPIED, box_world.occupancy[:, 31:])
    assert np.array_equal(pmap.semantic[:, 31:], box_world.semantic[:, 31:])
    assert not pmap.reveal(mask, box_world.occupancy, box_world.semantic)
