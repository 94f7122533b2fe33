"""``python -m lsp_aig_mj.datagen SCENARIO.yaml --seeds A:B``: labelled graphs from trials.

Each seed is one trial whose robot switches between the known-map planner and
the naive planner (the paper's data generation: it diversifies the partial maps), with the same
MuJoCo lidar and mapping as ``run``. At every replan the partial map becomes a
graph (:mod:`lsp_aig_mj.learning.graph`) whose subgoal nodes carry P_S, R_S,
R_E labels from the known map (:mod:`lsp_aig_mj.learning.labels`). The fast
kinematic mode (robot moved along the plan without dynamics) is the default;
``--set datagen.mode=physics`` runs the full dynamics.

``--labels voi --model LSP_GNN.pt`` makes LSP-AIG data instead: the robot
follows the base LSP-GNN policy (kinematic mode) and every replan whose goal is
not yet in known space (every k-th with ``--voi-every k``) also gets a V_I label
per subgoal node, key ``vi`` (:mod:`lsp_aig_mj.learning.voi`; default folder
``data/<scenario>/voi``).

Output: ``OUT/graphs/seed_<N>.pt`` per finished seed and ``OUT/manifest.json``.
Finished seeds are skipped, so a killed run resumes. Workers are spawned
processes with one BLAS/torch thread each.

* :mod:`lsp_aig_mj.datagen.samples`: one seed's trial and its labelled graphs
  (:func:`generate_seed`).
* :mod:`lsp_aig_mj.datagen.batch`: every unfinished seed of a range on a spawn
  pool or Ray, and the folder's manifest (:func:`run_datagen`).
* ``python -m lsp_aig_mj.datagen``: the command (see its ``--help``).
"""

from lsp_aig_mj.datagen.batch import crash_file, run_datagen
from lsp_aig_mj.datagen.samples import datagen_scenario, generate_seed, mixed_planner, sample_from

__all__ = [
    "crash_file", "datagen_scenario", "generate_seed", "mixed_planner", "run_datagen",
    "sample_from",
]
