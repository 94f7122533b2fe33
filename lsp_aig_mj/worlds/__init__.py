"""Procedural office layouts as grids (no MuJoCo, no planning).

``generate(env, seed, **params)`` is the one entry point: a pure function of its
arguments returning a checked :class:`World`. Environments come from one
registry (:data:`WORLDS`, :func:`register_world`); the built-in ones are
``jint`` (J-Intersection), ``ring`` (Ring-Office) and ``parallel``
(Parallel-Hallway), each module's docstring describing its layout, and ``map_file``
(a ROS map_server / Nav2 map file).
"""

from __future__ import annotations

from lsp_aig_mj.worlds import jint, map_file, parallel, ring
from lsp_aig_mj.worlds.registry import (
    COMMON_PARAMS,
    WORLDS,
    PathParam,
    WorldKind,
    WorldParams,
    check_params,
    generate,
    known_world,
    register_world,
)
from lsp_aig_mj.worlds.world import (
    DEFAULT_INFLATION_M,
    ROOM_KINDS,
    Room,
    World,
    WorldGenerationError,
)

register_world("jint", jint.generate)
register_world("ring", ring.generate)
register_world(
    "parallel",
    parallel.generate,
    # start: "any", "near_goal" or "any_hallway"; block_margin_cells: the free ring round each red
    # room's view block (10 leaves no block).
    params=("start", "block_margin_cells"),
    check_params=parallel.check_params,
)

register_world(
    "map_file",
    map_file.generate,
    params_model=map_file.MapFileParams,
    check_params=map_file.check_params,
)

ENVIRONMENTS = tuple(WORLDS)
"""The built-in environments."""

__all__ = [
    "COMMON_PARAMS",
    "DEFAULT_INFLATION_M",
    "ENVIRONMENTS",
    "ROOM_KINDS",
    "WORLDS",
    "Room",
    "World",
    "WorldGenerationError",
    "WorldKind",
    "WorldParams",
    "PathParam",
    "check_params",
    "generate",
    "known_world",
    "register_world",
]
