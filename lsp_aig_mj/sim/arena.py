"""World -> MJCF arena with ``mujoco.MjSpec``: merged wall boxes, coloured floor patches.

Geom groups (ray casts select by group):

=====  ===================================================================
group  geoms
=====  ===================================================================
0      ground plane (physics contact only; rays never select it)
1      walls (collide with the robot; hit by every lidar ray)
2      floor patches, one colour per semantic class (no contacts; hit by
       the downward lidar rings); with ``World.floor_under_walls`` they may
       run under walls (one patch for a floor of one class)
3      robot (never hit by its own lidar)
=====  ===================================================================
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from lsp_aig_mj.config import OFFSCREEN_FRAMEBUFFER_PX
from lsp_aig_mj.grid import CLASS_RGBA, WALL
from lsp_aig_mj.worlds import World

GROUND_GROUP, WALL_GROUP, FLOOR_GROUP, ROBOT_GROUP = 0, 1, 2, 3
WALL_HEIGHT_M = 1.0
FLOOR_PATCH_HALF_Z_M = 0.001


def merge_rectangles(
    mask: np.ndarray, spare: np.ndarray | None = None
) -> list[tuple[int, int, int, int]]:
    """Cover ``mask`` with few axis-aligned rectangles ``(row0, col0, row1, col1)``.

    Greedy: take runs along each row, then grow every run down while the rows
    below hold the same run. Every cell of ``mask`` is covered exactly once, no other
    cell is covered, except cells of ``spare``: those may be covered, any number of
    times, where that makes the rectangles bigger and fewer (a floor patch may run
    under a wall). Without ``spare`` the rectangles are those of ``mask`` alone.
    """
    todo = mask.astype(bool).copy()
    spare = np.zeros_like(todo) if spare is None else spare.astype(bool) & ~todo
    rects = []
    rows, cols = todo.shape
    for r in range(rows):
        if not todo[r].any():
            continue
        padded = np.concatenate([[False], todo[r] | spare[r], [False]])
        edges = np.flatnonzero(padded[1:] != padded[:-1])
        for c0, c1 in zip(edges[::2], edges[1::2], strict=True):
            if not todo[r, c0:c1].any():
                continue  # spare cells only
            r1 = r + 1
            while r1 < rows and _holds_run(todo[r1] | spare[r1], c0, c1):
                r1 += 1
            todo[r:r1, c0:c1] = False
            rects.append((r, int(c0), r1, int(c1)))
    return rects


def _holds_run(row: np.ndarray, c0: int, c1: int) -> bool:
    """Whether ``row`` holds the run ``[c0, c1)`` and no longer one (then grow into it)."""
    return bool(row[c0:c1].all()) and not _run_extends(row, c0, c1)


def _run_extends(row: np.ndarray, c0: int, c1: int) -> bool:
    """Whether the run ``[c0, c1)`` in ``row`` is part of a longer run (then stop growing)."""
    return (c0 > 0 and row[c0 - 1]) or (c1 < len(row) and row[c1])


@dataclass
class Arena:
    """The compiled-ready spec of a world plus the tables the lidar needs."""

    spec: mujoco.MjSpec
    wall_rects: list[tuple[int, int, int, int]]
    floor_rects: dict[int, list[tuple[int, int, int, int]]]


def _add_box(body, name, rect, res, z0, z1, group, rgba, collide) -> None:
    r0, c0, r1, c1 = rect
    g = body.add_geom()
    g.name = name
    g.type = mujoco.mjtGeom.mjGEOM_BOX
    g.size = [(c1 - c0) * res / 2, (r1 - r0) * res / 2, (z1 - z0) / 2]
    g.pos = [(c0 + c1) * res / 2, (r0 + r1) * res / 2, (z0 + z1) / 2]
    g.group = group
    g.rgba = rgba
    if not collide:
        g.contype = 0
        g.conaffinity = 0


def build_arena(world: World) -> Arena:
    """The arena of ``world`` as an ``MjSpec`` (no robot yet)."""
    spec = mujoco.MjSpec()
    spec.modelname = f"{world.env}_seed{world.seed}"
    spec.option.timestep = 0.002
    spec.visual.global_.offwidth = OFFSCREEN_FRAMEBUFFER_PX
    spec.visual.global_.offheight = OFFSCREEN_FRAMEBUFFER_PX
    res = world.resolution_m
    width_m, height_m = world.size_m
    wb = spec.worldbody

    ground = wb.add_geom()
    ground.name = "ground"
    ground.type = mujoco.mjtGeom.mjGEOM_PLANE
    ground.size = [width_m / 2, height_m / 2, 0.1]
    ground.pos = [width_m / 2, height_m / 2, 0.0]
    ground.rgba = [0.5, 0.5, 0.5, 1.0]
    ground.group = GROUND_GROUP

    wall_rects = merge_rectangles(world.occupancy)
    for i, rect in enumerate(wall_rects):
        _add_box(wb, f"wall_{i}", rect, res, 0.0, WALL_HEIGHT_M, WALL_GROUP, CLASS_RGBA[WALL], True)

    floor_rects: dict[int, list] = {}
    free = ~world.occupancy
    under_walls = world.occupancy if world.floor_under_walls else None
    for cls in np.unique(world.semantic[free]):
        rects = merge_rectangles(free & (world.semantic == cls), under_walls)
        floor_rects[int(cls)] = rects
        for i, rect in enumerate(rects):
            _add_box(
                wb,
                f"floor_{int(cls)}_{i}",
                rect,
                res,
                0.0,
                2 * FLOOR_PATCH_HALF_Z_M,
                FLOOR_GROUP,
                CLASS_RGBA[int(cls)],
                False,
            )

    light = wb.add_light()
    light.pos = [width_m / 2, height_m / 2, 30.0]
    light.dir = [0, 0, -1]
    light.type = mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    light.castshadow = False
    light.diffuse = [0.45, 0.45, 0.45]
    spec.visual.headlight.diffuse = [0.35, 0.35, 0.35]
    spec.visual.headlight.ambient = [0.25, 0.25, 0.25]
    cam = wb.add_camera()
    cam.name = "topdown"
    cam.pos = [width_m / 2, height_m / 2, 20.0]
    # Orthographic top-down view covering the whole map (fovy is then an extent in metres).
    cam.proj = mujoco.mjtProjection.mjPROJ_ORTHOGRAPHIC
    cam.fovy = max(width_m, height_m) * 1.02
    return Arena(spec=spec, wall_rects=wall_rects, floor_rects=floor_rects)


def arena_geom_counts(world: World) -> dict[str, int]:
    """How many geoms the arena uses: walls (merged boxes), floor patches, total."""
    arena = build_arena(world)
    floor = sum(len(v) for v in arena.floor_rects.values())
    return {"walls": len(arena.wall_rects), "floor_patches": floor, "total": len(arena.spec.geoms)}


def world_to_mjcf_xml(world: World) -> str:
    """The arena as MJCF text (round-trips through ``MjSpec.from_string``)."""
    spec = build_arena(world).spec
    spec.compile()
    return spec.to_xml()
