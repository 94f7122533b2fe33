"""The trial loop's order of work and hooks per control tick, its named terminations, and
the stop request its caller hands in (dm_control's ``environment_hooks_test`` in spirit)."""

from __future__ import annotations

import json
import re

import pytest

from lsp_aig_mj.config import load_scenario
from lsp_aig_mj.trial import StopRequest, Termination, TrialObserver, TrialSpec, run_trial
from lsp_aig_mj.trial.loop import setup, step


class Hooks(TrialObserver):
    """Writes each hook's name into ``calls``."""

    def __init__(self, calls: list[str]) -> None:
        self.calls = calls
        self.outcome: dict | None = None

    def on_scan(self, state, time_s, pose, scan) -> None:
        self.calls.append("on_scan")

    def on_plan(self, state, time_s, pose, plan, replan_ms) -> None:
        assert state.plan is plan
        self.calls.append("on_plan")

    def on_tick(self, state, pose, velocity) -> None:
        self.calls.append("on_tick")

    def close(self, outcome: dict) -> None:
        self.outcome = outcome


def _spec(tmp_path, seed: int = 0) -> TrialSpec:
    sc = load_scenario("scenarios/jint.yaml", ["logging.enabled=false"])
    return TrialSpec(sc, "naive", seed, tmp_path / "trial", mode="kinematic")


def _recording(calls: list[str], obj, name: str, label: str) -> None:
    """Make ``obj.name`` write ``label`` into ``calls`` before it runs."""
    original = getattr(obj, name)

    def recorded(*args, **kwargs):
        calls.append(label)
        return original(*args, **kwargs)

    setattr(obj, name, recorded)


def test_each_tick_scans_replans_and_moves_with_their_hooks_in_that_order(tmp_path):
    """Per tick: scan -> on_scan (every ``ticks_per_scan`` ticks), replan -> on_plan (at
    ``replan_hz`` and on events), move -> on_tick (every tick), in that order only."""
    calls: list[str] = []
    state, mover = setup(_spec(tmp_path), extra=[Hooks(calls)])
    _recording(calls, state.sim, "scan", "scan")
    _recording(calls, state.planner, "plan", "replan")
    _recording(calls, mover, "move", "move")
    clock = state.clock
    ticks = 4 * max(clock.ticks_per_replan, clock.ticks_per_scan) + 1
    per_tick = []
    for tick in range(ticks):
        calls.clear()
        assert step(state, mover, tick)
        per_tick.append(" ".join(calls))
    order = re.compile(r"^(scan on_scan )?(replan on_plan )?move on_tick$")
    for tick, seen in enumerate(per_tick):
        assert order.match(seen), (tick, seen)
        assert seen.startswith("scan") == (tick % clock.ticks_per_scan == 0), (tick, seen)
        if tick % clock.ticks_per_replan == 0:
            assert "replan" in seen, (tick, seen)
    assert per_tick[0] == "scan on_scan replan on_plan move on_tick"
    assert state.replans == sum("replan" in s for s in per_tick)


def test_a_stop_request_ends_the_trial_as_interrupted_with_its_log_closed(tmp_path):
    """A stop request set while the trial runs (as a signal handler would) ends it at the
    next tick, before any work: ``interrupted``, summary written, observers closed once."""
    stop = StopRequest()
    calls: list[str] = []

    class StopAfter(Hooks):
        def on_tick(self, state, pose, velocity) -> None:
            super().on_tick(state, pose, velocity)
            if calls.count("on_tick") == 25:
                stop.set()

    hooks = StopAfter(calls)
    summary = run_trial(_spec(tmp_path), observers=[hooks], stop=stop)
    assert summary["termination"] == Termination.INTERRUPTED == "interrupted"
    assert type(summary["termination"]) is str and summary["success"] is False
    assert calls.count("on_tick") == 25 and calls[-1] == "on_tick"
    assert hooks.outcome == summary
    on_disk = json.loads((tmp_path / "trial" / "summary.json").read_text())
    assert on_disk == summary


def test_trials_hold_their_own_stop_request(tmp_path):
    """A set request stops only the trials it was handed; a trial without one never stops
    early (the loop keeps no stop state of its own)."""
    stopped = StopRequest()
    stopped.set()
    state, mover = setup(_spec(tmp_path), stop=stopped)
    assert state.stop is stopped and not step(state, mover, 0)
    assert state.termination == Termination.INTERRUPTED and state.replans == 0
    other, other_mover = setup(_spec(tmp_path, 1))
    assert not other.stop.is_set() and other.stop is not stopped
    assert step(other, other_mover, 0) and other.termination == Termination.TIMEOUT


@pytest.mark.parametrize("name", ["goal_reached", "interrupted", "stuck", "timeout", "crashed"])
def test_terminations_are_named_once_with_their_summary_values(name):
    assert Termination(name).value == name and str(Termination(name)) == name
