"""Stopping as a decision: a demonstration ends because its demonstrator chose to stop.

A per-step policy never sees where a demonstration ends, yet that is where leaving an
ingredient out shows: a wrong demonstration stops with work left, while a correct one
that only did something early (an extra stir it will redo later) stops finished. With
``model_termination`` the log-linear learners add a virtual action ``stop`` (index
``n_actions``), taken once at each demonstration's final state, so that

    ℓ_d = (1/(T_d + 1)) [Σ_t log π(a_dt | s_dt) + log π(stop | s_d,final)].

Its features are its own, ``e_stop ⊗ [s, 1]`` (a stopping rule linear in the state);
every other action keeps the features of the wrapped map. The learned policy offers the
real actions only: π(a | s, not stopping).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from learners.demos import Demo, StackedDemos, check_states


def with_stop_steps(demos: Sequence[Demo], n_actions: int) -> list[Demo]:
    """Each demonstration with a last step (final state, ``n_actions``); it must carry its final state."""
    stopped = []
    for d, (states, actions) in enumerate(demos):
        s, a = np.asarray(states), np.asarray(actions)
        if len(s) != len(a) + 1:
            raise ValueError(f"modelling termination needs each demonstration's final state: demonstration {d} "
                             f"has {len(s)} states for {len(a)} actions (expected {len(a) + 1})")
        stopped.append((s, np.append(a, n_actions)))
    return stopped


def with_stop_stacked(stacked: StackedDemos, n_actions: int) -> StackedDemos:
    """:func:`with_stop_steps` on stacked demonstrations that all carry their final state:
    after each demonstration's last step a stop step (action ``n_actions``) from its final state."""
    ends = np.cumsum(stacked.lengths)  # where each demonstration's stop step goes
    finals = stacked.next_states[ends - 1]
    at = ends + np.arange(stacked.n_demos)  # positions of the stop steps in the new arrays
    n = len(stacked.actions) + stacked.n_demos
    stop = np.zeros(n, bool)
    stop[at] = True

    def merged(steps: np.ndarray, extra: np.ndarray) -> np.ndarray:
        out = np.empty((n, *steps.shape[1:]), dtype=steps.dtype)
        out[~stop], out[stop] = steps, extra
        return out

    return StackedDemos(states=merged(stacked.states, finals),
                        actions=merged(stacked.actions, np.full(stacked.n_demos, n_actions, stacked.actions.dtype)),
                        demo_index=merged(stacked.demo_index, np.arange(stacked.n_demos)),
                        lengths=stacked.lengths + 1, next_states=merged(stacked.next_states, finals),
                        has_next=merged(stacked.has_next, np.zeros(stacked.n_demos, bool)))


def _without_stop_steps(stacked: StackedDemos, n_real_actions: int) -> StackedDemos:
    """The steps of the real actions (< ``n_real_actions``): each demonstration without its stop step."""
    real = stacked.actions < n_real_actions
    # The stop step's state is the final state: it stays the next state of the last real step.
    return StackedDemos(states=stacked.states[real], actions=stacked.actions[real],
                        demo_index=stacked.demo_index[real], lengths=stacked.lengths - 1,
                        next_states=stacked.next_states[real], has_next=stacked.has_next[real])


class TerminationFeatures:
    """A feature map with one more action, ``stop``, whose features are ``[s, 1]`` of its own.

    ``fit`` takes demonstrations ending in a stop step (:func:`with_stop_steps`) and fits
    the wrapped map on them without it (the stop step's state is their final state).
    """

    def __init__(self, base: Any) -> None:
        self.base = base
        self.n_actions = base.n_actions + 1

    def fit(self, demos: Sequence[Demo], weights: np.ndarray | None = None) -> "TerminationFeatures":
        self.base.fit([(states, np.asarray(actions)[:-1]) for states, actions in demos], weights)
        return self._fitted()

    def fit_stacked(self, stacked: StackedDemos, weights: np.ndarray | None = None) -> "TerminationFeatures":
        """``fit`` on checked, stacked demonstrations (each one ending in its stop step)."""
        without_stop = _without_stop_steps(stacked, self.base.n_actions)
        if hasattr(self.base, "fit_stacked"):
            self.base.fit_stacked(without_stop, weights)
        else:
            bounds = np.cumsum(without_stop.lengths)[:-1]
            states = np.split(without_stop.states, bounds)
            finals = without_stop.next_states[np.cumsum(without_stop.lengths) - 1]
            self.base.fit([(np.vstack([s, f]), a) for s, f, a in
                           zip(states, finals, np.split(without_stop.actions, bounds))], weights)
        return self._fitted()

    def _fitted(self) -> "TerminationFeatures":
        self.n_state_dims_ = self.base.n_state_dims_
        self.n_features_ = self.base.n_features_ + self.n_state_dims_ + 1
        return self

    def transform(self, states: np.ndarray) -> np.ndarray:
        s = check_states(states, self.n_state_dims_)
        out = np.zeros((len(s), self.n_actions, self.n_features_))
        out[:, :-1, : self.base.n_features_] = self.base.transform(s)
        out[:, -1, self.base.n_features_:-1] = s
        out[:, -1, -1] = 1.0
        return out
