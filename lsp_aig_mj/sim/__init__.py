"""MuJoCo side: World -> MJCF arena, the differential-drive robot, the semantic lidar."""

from lsp_aig_mj.sim.arena import arena_geom_counts, build_arena, world_to_mjcf_xml
from lsp_aig_mj.sim.sim import Pose2D, Sim

__all__ = ["Pose2D", "Sim", "arena_geom_counts", "build_arena", "world_to_mjcf_xml"]
