"""Observers for a person watching a trial: a progress bar, and pacing to wall time."""

from __future__ import annotations

import sys
import time

from lsp_aig_mj.mapping import Scan
from lsp_aig_mj.sim import Pose2D
from lsp_aig_mj.trial.observers import TrialObserver, TrialState


class ProgressBar(TrialObserver):
    """A tqdm counter on stderr of simulated time, with the cost so far and replans.

    It counts up with no total: how long a trial takes is not known until the robot is
    at the goal, and the time limit is no estimate of it. Silent unless stderr is a
    terminal (or ``enabled`` says otherwise), so logs and pipes stay clean."""

    UPDATE_EVERY_S = 1.0
    """Sim seconds between bar updates."""

    def __init__(self, label: str, enabled: bool | None = None):
        from tqdm import tqdm

        show = sys.stderr.isatty() if enabled is None else enabled
        self.bar = tqdm(desc=label, unit="sim s", disable=not show, leave=False, file=sys.stderr)
        self._shown_s = 0

    def on_tick(self, state: TrialState, pose: Pose2D, velocity: tuple[float, float]) -> None:
        now = int(state.sim.time_s / self.UPDATE_EVERY_S) * self.UPDATE_EVERY_S
        if now > self._shown_s:
            self.bar.update(now - self._shown_s)
            self._shown_s = now
            self.bar.set_postfix(cost_m=f"{state.cost_m:.1f}", replans=state.replans)

    def close(self, outcome: dict) -> None:
        self.bar.close()


class RealtimePacer(TrialObserver):
    """Sleeps so that simulated time runs no faster than wall time."""

    def __init__(self) -> None:
        self._start: tuple[float, float] | None = None  # (wall s, sim s)

    def on_scan(self, state: TrialState, time_s: float, pose: Pose2D, scan: Scan) -> None:
        if self._start is None:
            self._start = (time.perf_counter(), time_s)

    def on_tick(self, state: TrialState, pose: Pose2D, velocity: tuple[float, float]) -> None:
        if self._start is None:
            return
        wall0, sim0 = self._start
        ahead_s = (state.sim.time_s - sim0) - (time.perf_counter() - wall0)
        if ahead_s > 0:
            time.sleep(ahead_s)
