"""Demonstrations as learners see them, checked and stacked.

A demonstration is a pair ``(states, actions)``: ``states`` an array ``(T, d)``,
``actions`` an integer array ``(T,)`` of indices in ``range(n_actions)``; ``states[t]``
is observed before ``actions[t]``. ``states`` may also be ``(T + 1, d)``: the last row is
then the final state, observed after the last action (it tells what the last action
did; it is not a step to imitate). Every learner and feature map validates its input
through :func:`stack_demos`, so bad input fails the same way everywhere: a
``ValueError`` that names the demonstration and the problem.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

Demo = tuple[np.ndarray, np.ndarray]


@dataclass(frozen=True)
class StackedDemos:
    """All steps of D demonstrations, one row per step.

    ``demo_index[i]`` is the demonstration step ``i`` belongs to; ``lengths[d]`` is
    ``T_d``, the number of steps of demonstration ``d``. ``next_states[i]`` is the state
    after step ``i``, known where ``has_next[i]`` (not after a last step without a final state).
    """

    states: np.ndarray  # (N, d) float
    actions: np.ndarray  # (N,) int
    demo_index: np.ndarray  # (N,) int
    lengths: np.ndarray  # (D,) int
    next_states: np.ndarray  # (N, d) float
    has_next: np.ndarray  # (N,) bool

    @property
    def n_demos(self) -> int:
        return len(self.lengths)

    @property
    def n_state_dims(self) -> int:
        return self.states.shape[1]


def check_states(states: np.ndarray | Sequence, n_state_dims: int | None = None, what: str = "states") -> np.ndarray:
    """``states`` as a float array ``(N, d)``; a 1-D input is one state.

    Raises ``ValueError`` when it is not numeric and finite, or when ``d`` differs from
    ``n_state_dims`` (the width the learner was fitted on).
    """
    try:
        array = np.asarray(states, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{what} must be numeric: {exc}") from None
    if array.ndim == 1:
        array = array[None, :]
    if array.ndim != 2:
        raise ValueError(f"{what} must be an array (N, d), got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{what} contain NaN or infinite values")
    if n_state_dims is not None and array.shape[1] != n_state_dims:
        raise ValueError(f"{what} have length {array.shape[1]}, expected {n_state_dims}")
    return array


def check_actions(actions: np.ndarray | Sequence, n_actions: int, what: str = "actions") -> np.ndarray:
    """``actions`` as an int array ``(T,)`` of indices in ``range(n_actions)``, else ``ValueError``."""
    array = np.asarray(actions)
    if array.ndim != 1:
        raise ValueError(f"{what} must be a 1-D array of action indices, got shape {array.shape}")
    if array.size and not (np.issubdtype(array.dtype, np.integer) or np.all(np.mod(array, 1) == 0)):
        raise ValueError(f"{what} must be integer action indices, got {array.dtype}")
    array = array.astype(int)
    unknown = array[(array < 0) | (array >= n_actions)]
    if unknown.size:
        raise ValueError(f"{what} contain action index {int(unknown[0])}, which the feature map does not know "
                         f"(it has {n_actions} actions: 0 ... {n_actions - 1})")
    return array


def stack_demos(demos: Sequence[Demo], n_actions: int, n_state_dims: int | None = None,
                checked: bool = False) -> StackedDemos:
    """Check ``demos`` and stack their steps, or raise ``ValueError`` naming the bad one.
    ``checked``: the demonstrations were checked already (they came out of a checked
    stack through :func:`drop_idle_steps` or the like); only stack them."""
    if checked:
        return _stack_arrays([np.asarray(s, dtype=float) for s, _ in demos], [np.asarray(a) for _, a in demos])
    if len(demos) == 0:
        raise ValueError("no demonstrations given")
    checked_states, checked_actions = [], []
    for d, demo in enumerate(demos):
        try:
            demo_states, demo_actions = demo
        except (TypeError, ValueError):
            raise ValueError(f"demonstration {d} is not a pair (states, actions)") from None
        if len(demo_actions) == 0:
            raise ValueError(f"demonstration {d} has no steps")
        s = check_states(demo_states, n_state_dims, what=f"states of demonstration {d}")
        a = check_actions(demo_actions, n_actions, what=f"actions of demonstration {d}")
        if len(s) not in (len(a), len(a) + 1):
            raise ValueError(f"demonstration {d} has {len(s)} states for {len(a)} actions "
                             f"(expected {len(a)}, or {len(a) + 1} with the final state)")
        n_state_dims = s.shape[1]
        checked_states.append(s)
        checked_actions.append(a)
    return _stack_arrays(checked_states, checked_actions)


def _stack_arrays(states: Sequence[np.ndarray], actions: Sequence[np.ndarray]) -> StackedDemos:
    """Stack checked demonstrations, given as their state arrays (T_d or T_d + 1, d) and action
    arrays (T_d,); a missing final state repeats the last one (``has_next`` is then false for
    the last step). Built by index arithmetic on the concatenated arrays: step t of
    demonstration d is row r_d + t of the stacked states (r_d: where d's rows start), its
    next state row r_d + t + 1, or r_d + t for a last step without a final state."""
    lengths = np.fromiter((len(a) for a in actions), dtype=int, count=len(actions))
    n_rows = np.fromiter((len(s) for s in states), dtype=int, count=len(states))
    all_states = np.concatenate(states).astype(float, copy=False)
    demo_index = np.repeat(np.arange(len(lengths)), lengths)
    first_step = np.cumsum(lengths) - lengths
    t = np.arange(len(demo_index)) - first_step[demo_index]  # each step's time within its demonstration
    rows = (np.cumsum(n_rows) - n_rows)[demo_index] + t
    has_next = t + 1 < n_rows[demo_index]
    return StackedDemos(
        states=all_states[rows],
        actions=np.concatenate(actions).astype(int, copy=False),
        demo_index=demo_index,
        lengths=lengths,
        next_states=all_states[rows + has_next],
        has_next=has_next,
    )


def check_demo_weights(weights: np.ndarray | Sequence | None, n_demos: int) -> np.ndarray:
    """Non-negative per-demonstration weights (``None``: all ones), else ``ValueError``."""
    if weights is None:
        return np.ones(n_demos)
    w = np.asarray(weights, dtype=float)
    if w.shape != (n_demos,):
        raise ValueError(f"weights must have one entry per demonstration ({n_demos}), got shape {w.shape}")
    if w.size and not (w.min() >= 0 and np.isfinite(w.max())):  # (a NaN fails both)
        raise ValueError("weights must be finite and >= 0")
    return w


def drop_idle_steps(demos: Sequence[Demo]) -> list[Demo]:
    """The demonstrations without the steps after which the state did not change.

    Such a step (a hesitation, a repeated or a failed action) tells nothing about how the
    task is done, but under a per-step likelihood it costs a correct demonstration as
    much as a real mistake. A last step without a final state is kept (what it did is
    unknown), a final state stays the final state, and a demonstration in which no step
    changed anything keeps its steps. Call it on checked demonstrations (:func:`stack_demos`).
    """
    kept = []
    for states, actions in demos:
        s, a = np.asarray(states), np.asarray(actions)
        final_known = len(s) == len(a) + 1
        after = s[1:] if final_known else s[1:len(a)]
        changed = np.any(after != s[:len(after)], axis=1)
        if not final_known:
            changed = np.r_[changed, True]
        if not changed.any():
            changed[:] = True
        steps = s[:len(a)][changed]
        kept.append((np.vstack([steps, s[-1:]]) if final_known else steps, a[changed]))
    return kept


def drop_idle_stacked(stacked: StackedDemos) -> StackedDemos:
    """:func:`drop_idle_steps` on stacked demonstrations: the same steps, without lists.

    A kept step's next state is its next state in the stacked arrays already: the steps
    dropped after it changed nothing, so the next kept step (or the final state) starts
    from there; a last step without a final state is always kept.
    """
    changed = ~stacked.has_next | np.any(stacked.next_states != stacked.states, axis=1)
    unchanged_demos = np.bincount(stacked.demo_index, weights=changed, minlength=stacked.n_demos) == 0
    changed |= unchanged_demos[stacked.demo_index]
    demo_index = stacked.demo_index[changed]
    return StackedDemos(states=stacked.states[changed], actions=stacked.actions[changed], demo_index=demo_index,
                        lengths=np.bincount(demo_index, minlength=stacked.n_demos),
                        next_states=stacked.next_states[changed], has_next=stacked.has_next[changed])
