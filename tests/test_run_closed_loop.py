"""The closed-loop executor's logic, against a symbolic stand-in for the simulator.

The stand-in applies the task's transition model and fails actions on a script, so
that retries, replans and the bounds can be checked in milliseconds; the same loop
on the real physics is covered by ``test_run_end_to_end.py``.
"""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from tasks.task import ACTION_BIT, BIT_INDEX, EMPTY_CUP, TEA_MADE, transition
from teabot.run.closed_loop import HOT_WATER_C, TEA_MADE_REASON, ClosedLoopExecutor, Policy
from teabot.primitives.outcome import Outcome

CORRECT_ORDER = ("switch_kettle", "add_teabag", "add_water", "add_milk", "add_sugar", "stir")


def first_missing(order: tuple[str, ...]) -> Policy:
    """A policy: the first action of ``order`` whose bit is not set yet."""

    def policy(state: tuple[int, ...]) -> str:
        return next((a for a in order if not state[ACTION_BIT[a]]), "do_nothing")

    return policy


scripted_policy = first_missing(CORRECT_ORDER)


@dataclass
class SymbolicEnv:
    """Applies ``transition`` unless the action is scheduled to fail (``failures[action]`` times)."""

    failures: dict[str, int]
    partial: dict[str, tuple[int, ...]] | None = None  # action -> state it leaves when it fails
    current: tuple[int, ...] = EMPTY_CUP
    executed: int = 0
    temperature: float = 85.0  # of the water once it is in the cup


    def state(self) -> tuple[int, ...]:
        return self.current

    def water_temperature(self) -> float | None:
        return self.temperature if self.current[BIT_INDEX["cup_water"]] else None

    def execute(self, action: str, noise: object = None) -> Outcome:
        self.executed += 1
        before = self.current
        if self.failures.get(action, 0) > 0:
            self.failures[action] -= 1
            self.current = (self.partial or {}).get(action, before)
            return Outcome(False, "grasp_failed", before, self.current, 1.0)
        self.current = transition(before, action)
        return Outcome(True, None, before, self.current, 1.0)


class Listener:
    def __init__(self) -> None:
        self.events: list[tuple[str, str, int | bool]] = []

    def action_started(self, action: str, attempt: int = 1) -> None:
        self.events.append(("start", action, attempt))

    def action_finished(self, action: str, outcome: Outcome) -> None:
        self.events.append(("end", action, outcome.ok))


def test_no_failure_makes_tea_in_six_actions() -> None:
    episode = ClosedLoopExecutor(scripted_policy).run(SymbolicEnv({}))
    assert episode.success and episode.stop_reason == TEA_MADE_REASON
    assert [s.action for s in episode.steps] == list(CORRECT_ORDER)
    assert episode.final_state == TEA_MADE and episode.retries == 0


def test_an_action_that_fails_once_is_retried_and_the_tea_is_made() -> None:
    listener = Listener()
    episode = ClosedLoopExecutor(scripted_policy).run(SymbolicEnv({"add_teabag": 1}), listener=listener)
    assert episode.success
    teabag = [(s.attempt, s.outcome.ok) for s in episode.steps if s.action == "add_teabag"]
    assert teabag == [(1, False), (2, True)]
    assert ("start", "add_teabag", 2) in listener.events
    assert len(listener.events) == 2 * len(episode.steps)


def test_a_partial_failure_is_replanned_from_the_state_the_physics_reports() -> None:
    # add_milk reports a failure (say it spilled) but some milk did reach the cup: asked
    # again in the state the physics reports, the policy moves on instead of pouring twice.
    partial = {"add_milk": (1, 1, 1, 0, 0, 0)}
    env = SymbolicEnv({"add_milk": 1}, partial=partial)
    milk_first = first_missing(("switch_kettle", "add_water", "add_milk", "add_sugar", "add_teabag", "stir"))

    episode = ClosedLoopExecutor(milk_first).run(env)
    assert episode.success
    actions = [s.action for s in episode.steps]
    assert actions == ["switch_kettle", "add_water", "add_milk", "add_sugar", "add_teabag", "stir"]
    assert episode.steps[2].outcome.state_after == (1, 1, 1, 0, 0, 0)


def test_an_action_that_never_works_gives_up_after_max_attempts() -> None:
    env = SymbolicEnv({"add_milk": 99})
    episode = ClosedLoopExecutor(scripted_policy, max_attempts=3).run(env)
    assert not episode.success
    assert [s.attempt for s in episode.steps if s.action == "add_milk"] == [1, 2, 3]
    assert episode.stop_reason.startswith("gave up: add_milk tried 3 times")
    assert "grasp_failed" in episode.stop_reason
    assert episode.final_state[BIT_INDEX["cup_milk"]] == 0


def test_a_policy_that_hesitates_forever_hits_the_attempt_bound() -> None:
    episode = ClosedLoopExecutor(lambda state: "do_nothing", max_attempts=2).run(SymbolicEnv({}))
    assert not episode.success and len(episode.steps) == 2
    assert "do_nothing tried 2 times" in episode.stop_reason


def test_the_step_limit_bounds_an_episode() -> None:
    episode = ClosedLoopExecutor(scripted_policy, max_steps=4).run(SymbolicEnv({}))
    assert not episode.success and len(episode.steps) == 4
    assert episode.stop_reason.startswith("step limit")


def test_cold_water_is_not_tea_even_with_every_bit_set() -> None:
    def water_first(state: tuple[int, ...]) -> str:
        return "add_water" if not state[BIT_INDEX["cup_water"]] else scripted_policy(state)

    episode = ClosedLoopExecutor(water_first).run(SymbolicEnv({}))
    assert episode.final_state == TEA_MADE and not episode.success
    assert "before the kettle boiled" in episode.stop_reason


def test_water_that_went_cold_in_the_cup_is_not_tea() -> None:
    episode = ClosedLoopExecutor(scripted_policy).run(SymbolicEnv({}, temperature=HOT_WATER_C - 1))
    assert episode.final_state == TEA_MADE and not episode.success
    assert f"the water in the cup is at {HOT_WATER_C - 1}" in episode.stop_reason


def test_executed_entries_have_the_execute_report_format() -> None:
    episode = ClosedLoopExecutor(scripted_policy).run(SymbolicEnv({"stir": 1}))
    entry = episode.steps[-2].to_dict()
    assert set(entry) == {"action", "attempt", "ok", "reason", "state_before", "state_after", "sim_time"}
    assert entry["action"] == "stir" and entry["ok"] is False and entry["reason"] == "grasp_failed"


@pytest.mark.parametrize("bad", [{"max_attempts": 0}, {"max_steps": 0}])
def test_bounds_must_be_positive(bad: dict[str, int]) -> None:
    with pytest.raises(ValueError):
        ClosedLoopExecutor(scripted_policy, **bad)
