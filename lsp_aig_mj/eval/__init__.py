"""Evaluation: planners x seeds, resumable, on a process pool or Ray; results table and plots.

* :mod:`lsp_aig_mj.eval.runner`: :class:`TrialJob`, :func:`run_batch` (the backends).
* :mod:`lsp_aig_mj.eval.report`: ``results.csv``, ``table.md``, scatter plots,
  :func:`write_report` (usable on its own from a ``results.csv``).
* ``python -m lsp_aig_mj.eval``: the command (see its ``--help``).
"""

from lsp_aig_mj.eval.report import write_report
from lsp_aig_mj.eval.runner import TrialJob, run_batch

__all__ = ["TrialJob", "run_batch", "write_report"]
