"""Rolling a learned policy forward through a known transition model."""

from __future__ import annotations

from typing import Any, Callable, Hashable, Sequence

import numpy as np


def plan(policy: Any, start_state: Sequence[float], transition: Callable[[tuple, int], Sequence[float]],
         is_terminal: Callable[[tuple], bool], max_steps: int = 50) -> list[int]:
    """The policy's most likely action, state after state, from ``start_state``.

    ``policy.predict`` picks the action (ties: lowest index); ``transition(state, a)``
    gives the next state. Stops at a terminal state, after ``max_steps`` actions, or when
    a (state, action) pair comes round a second time (a deterministic policy in a
    deterministic model would loop forever). Returns the action indices taken.
    """
    if max_steps < 0:
        raise ValueError(f"max_steps must be >= 0, got {max_steps}")
    state = tuple(start_state)
    actions: list[int] = []
    seen: set[tuple[Hashable, int]] = set()
    while not is_terminal(state) and len(actions) < max_steps:
        action = int(policy.predict(np.asarray([state], dtype=float))[0])
        if (state, action) in seen:
            break
        seen.add((state, action))
        actions.append(action)
        state = tuple(transition(state, action))
    return actions
