"""How a trial ends: the named termination conditions, and the stop request a caller hands in.

A trial ends at the first of, checked by :func:`lsp_aig_mj.trial.loop.step` in this order
each control tick: a stop request (:attr:`Termination.INTERRUPTED`), the goal within
``goal_tolerance_m`` (:attr:`~Termination.GOAL_REACHED`), recoveries giving up while
moving (:attr:`~Termination.STUCK`); a trial that runs out of ticks (``max_sim_time_s``)
ends as :attr:`~Termination.TIMEOUT`, and one that raises is recorded as
:attr:`~Termination.CRASHED`. The values are the ``termination`` of ``summary.json``.
"""

from __future__ import annotations

import threading
from enum import StrEnum


class Termination(StrEnum):
    """Why a trial ended (its ``summary.json`` ``termination``)."""

    GOAL_REACHED = "goal_reached"
    """The robot came within the controller's ``goal_tolerance_m`` of the goal."""
    INTERRUPTED = "interrupted"
    """The trial's :class:`StopRequest` was set (SIGINT/SIGTERM in ``run`` and ``eval``)."""
    STUCK = "stuck"
    """The mover gave up: recoveries exhausted."""
    TIMEOUT = "timeout"
    """``max_sim_time_s`` passed (the default until another condition is met)."""
    CRASHED = "crashed"
    """The trial raised (its observers are closed with this outcome)."""


class StopRequest:
    """A request to end trials early, created by whoever runs them (``run``, ``eval`` and
    its workers) and handed to :func:`~lsp_aig_mj.trial.loop.run_trial`: a signal handler
    or another thread sets it, and a running trial reads it once per control tick and ends
    as ``interrupted`` with its log finished. Safe to set from a signal handler."""

    def __init__(self) -> None:
        self._event = threading.Event()

    def set(self) -> None:
        """Ask every trial that holds this request to stop at its next tick."""
        self._event.set()

    def is_set(self) -> bool:
        return self._event.is_set()

    def __repr__(self) -> str:
        return f"StopRequest({'set' if self.is_set() else 'not set'})"
