"""The BC baseline and the planner."""

from __future__ import annotations

import numpy as np
import pytest

import learners
from test_learners_data import FINISH, IDLE, N_ACTIONS, N_BITS, chain_study, chain_transition


def test_bc_learns_the_chain_task() -> None:
    demos, _ = chain_study(20, 0, seed=5)
    model = learners.BehaviorCloning(N_ACTIONS, random_state=0).fit(demos)
    assert model.early_stopped_ and np.all(model.weights_ == 1) and model.n_iter_ > 0
    proba = model.predict_proba(np.array([[1, 1, 1, 1, 0], [0, 0, 0, 0, 0]]))
    assert proba.shape == (2, N_ACTIONS) and np.allclose(proba.sum(axis=1), 1)
    assert np.argmax(proba[0]) == FINISH and np.argmax(proba[1]) < FINISH
    assert proba[0, IDLE] == 0  # never demonstrated


def test_bc_trains_without_early_stopping_on_tiny_data() -> None:
    demos, _ = chain_study(1, 0)  # every action seen once: no stratified 70/30 split exists
    model = learners.BehaviorCloning(N_ACTIONS).fit(demos)
    assert not model.early_stopped_
    assert model.predict(np.array([[1, 1, 1, 1, 0]]))[0] == FINISH


def test_bc_with_a_single_action_predicts_it() -> None:
    states = np.zeros((3, N_BITS))
    model = learners.BehaviorCloning(N_ACTIONS).fit([(states, np.full(3, 2))])
    assert list(model.predict(states)) == [2, 2, 2]


def test_bc_rejects_bad_input() -> None:
    with pytest.raises(ValueError, match="does not know"):
        learners.BehaviorCloning(3).fit([(np.zeros((2, N_BITS)), np.array([0, 3]))])
    with pytest.raises(ValueError, match="no steps"):
        learners.BehaviorCloning(3).fit([(np.zeros((0, N_BITS)), np.zeros(0, dtype=int))])


@pytest.mark.parametrize("make", [
    lambda: learners.RMaxEnt(learners.PrecedenceFeatures(N_ACTIONS), n_trusted=16),
    lambda: learners.RMaxEnt(learners.TPGFeatures(N_ACTIONS), n_trusted=16),
    lambda: learners.MaxEnt(learners.TPGFeatures(N_ACTIONS)),
    lambda: learners.BehaviorCloning(N_ACTIONS),
])
def test_the_planner_reproduces_a_correct_sequence(make) -> None:
    demos, _ = chain_study(16, 0, idle_rate=0.1, seed=6)
    policy = make().fit(demos)
    start = (0,) * N_BITS
    plan = learners.plan(policy, start, chain_transition, lambda s: s == (1,) * N_BITS, max_steps=20)
    assert sorted(plan[:4]) == [0, 1, 2, 3] and plan[4:] == [FINISH]


class _Constant:
    def __init__(self, action: int) -> None:
        self.action = action

    def predict(self, states: np.ndarray) -> np.ndarray:
        return np.full(len(states), self.action)


def test_the_planner_stops_on_a_repeat_and_at_the_step_limit() -> None:
    never = lambda s: False  # noqa: E731
    assert learners.plan(_Constant(IDLE), (0,) * N_BITS, chain_transition, never, max_steps=20) == [IDLE]
    assert learners.plan(_Constant(0), (0,) * N_BITS, chain_transition, never, max_steps=1) == [0]
    assert learners.plan(_Constant(0), (1,) * N_BITS, chain_transition, lambda s: True) == []
    with pytest.raises(ValueError, match="max_steps"):
        learners.plan(_Constant(0), (0,) * N_BITS, chain_transition, never, max_steps=-1)
