"""Partial semantic occupancy map built from the robot's scans (no MuJoCo)."""

from lsp_aig_mj.mapping.partial_map import UNKNOWN_CLASS, PartialMap, Scan

__all__ = ["UNKNOWN_CLASS", "PartialMap", "Scan"]
