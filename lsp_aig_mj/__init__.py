"""lsp_aig_mj: MuJoCo simulation and planners for long-horizon navigation under uncertainty.

Layers, with arrows pointing one way (see README): config, worlds -> sim ->
mapping -> planning / learning -> control -> logging / render, plus the entry
points (run, inspect, worlds, datagen, train, eval, bench).
"""

__version__ = "0.1.0"
