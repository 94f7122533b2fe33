"""Procedural office layouts as grids (no MuJoCo, no planning)."""

from lsp_aig_mj.worlds.world import (
    DEFAULT_INFLATION_M,
    ROOM_KINDS,
    Room,
    World,
    WorldGenerationError,
)

__all__ = ["DEFAULT_INFLATION_M", "ROOM_KINDS", "Room", "World", "WorldGenerationError"]
