"""Learning for LSP / LSP-AIG: training labels, the GNN input graph, models, training.

Importing this package is light: it loads :mod:`~lsp_aig_mj.learning.labels`
and :mod:`~lsp_aig_mj.learning.graph` (numpy / scipy / scikit-image only);
torch is imported only by the functions and modules that need it
(:func:`~lsp_aig_mj.learning.graph.to_pyg`, the model and training modules).
"""

from lsp_aig_mj.learning.graph import PartialMapGraph, build_graph, node_targets, to_pyg
from lsp_aig_mj.learning.labels import (
    FrontierLabels,
    FrontierRegions,
    frontier_regions,
    known_planning_grid,
    label_frontiers,
    label_frontiers_and_regions,
    region_reveal_mask,
)

__all__ = [
    "FrontierLabels",
    "FrontierRegions",
    "PartialMapGraph",
    "build_graph",
    "frontier_regions",
    "known_planning_grid",
    "label_frontiers",
    "label_frontiers_and_regions",
    "node_targets",
    "region_reveal_mask",
    "to_pyg",
]
