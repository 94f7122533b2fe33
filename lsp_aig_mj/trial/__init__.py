"""One trial: (scenario, planner, seed) -> ``summary.json`` + ``run.mcap``, in simulation time.

The loop (:mod:`~lsp_aig_mj.trial.loop`) is a short driver over small parts:
a setup (world -> sim -> planner -> mover -> observers), a step per control
tick, a mover that follows the plan with physics or kinematically
(:mod:`~lsp_aig_mj.trial.movers`), observers with typed hooks for the log, the
world events and data generation's labelling
(:mod:`~lsp_aig_mj.trial.observers`), the named ways a trial ends and the caller's
stop request (:mod:`~lsp_aig_mj.trial.termination`), and a summary built once.
"""

from lsp_aig_mj.trial.loop import TrialSpec, build_summary, run_trial, setup, step, trial_dir
from lsp_aig_mj.trial.movers import MOVERS, KinematicMover, Mover, PhysicsMover
from lsp_aig_mj.trial.observers import TrialClock, TrialObserver, TrialState, WorldEvents
from lsp_aig_mj.trial.termination import StopRequest, Termination

__all__ = [
    "MOVERS",
    "KinematicMover",
    "Mover",
    "PhysicsMover",
    "StopRequest",
    "Termination",
    "TrialClock",
    "TrialObserver",
    "TrialSpec",
    "TrialState",
    "WorldEvents",
    "build_summary",
    "run_trial",
    "setup",
    "step",
    "trial_dir",
]
