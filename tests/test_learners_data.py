"""Small generated demonstration sets for the learners' tests (no tea names: a generic chain task).

A task with ``N_BITS`` bits and one action per bit plus an idle action: action ``j < 4``
sets bit ``j`` in any order, action 4 (the "finish") must come after all of them and
sets bit 4, action 5 does nothing. Demonstrators differ in their order; a wrong
demonstration leaves one of the first four actions out.
"""

from __future__ import annotations

import numpy as np

N_BITS = 5
N_ACTIONS = 6
FINISH, IDLE = 4, 5


def chain_demo(order: list[int], idle_rate: float = 0.0, rng: np.random.Generator | None = None,
               final_state: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Take ``order`` then FINISH, from the all-zero state, hesitating (IDLE) at ``idle_rate``;
    the states end with the final state unless ``final_state`` is False."""
    rng = rng or np.random.default_rng(0)
    state = np.zeros(N_BITS, dtype=int)
    states, actions = [], []
    for action in [*order, FINISH]:
        while rng.random() < idle_rate:
            states.append(state.copy())
            actions.append(IDLE)
        states.append(state.copy())
        actions.append(action)
        state[action] = 1
    if final_state:
        states.append(state.copy())
    return np.array(states), np.array(actions)


def chain_study(n_correct: int, n_wrong: int, idle_rate: float = 0.0, seed: int = 0,
                ) -> tuple[list[tuple[np.ndarray, np.ndarray]], np.ndarray]:
    """``n_correct`` correct demonstrations (random orders) then ``n_wrong`` that skip one step;
    returns the demonstrations and a boolean array marking the wrong ones."""
    rng = np.random.default_rng(seed)
    demos = []
    for i in range(n_correct + n_wrong):
        order = list(rng.permutation(4))
        if i >= n_correct:
            order.remove(int(rng.integers(4)))
        demos.append(chain_demo(order, idle_rate, rng))
    return demos, np.arange(n_correct + n_wrong) >= n_correct


def chain_transition(state: tuple, action: int) -> tuple:
    bits = list(state)
    if action != IDLE:
        bits[action] = 1
    return tuple(bits)


def test_chain_study_marks_the_wrong_demonstrations() -> None:
    demos, wrong = chain_study(3, 2)
    lengths = [len(actions) for _, actions in demos]
    assert lengths == [5, 5, 5, 4, 4] and list(wrong) == [False, False, False, True, True]
    assert all(len(states) == len(actions) + 1 for states, actions in demos)
