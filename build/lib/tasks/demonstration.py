"""A demonstration: the states a demonstrator saw and the actions it took, as one value.

``steps[i].state`` is observed *before* ``steps[i].action``; ``final_state`` is observed
after the last action. A :class:`Demonstration` checks itself when it is built, so that
no inconsistent one exists anywhere (the file reader and writer rely on it):

* every state is six 0/1 bits and every action one of :data:`tasks.task.ACTIONS`;
* ``source="symbolic"`` states come from the symbolic model, so they must follow it,
  ``s_{i+1} = transition(s_i, a_i)`` and ``final_state = transition(s_{T-1}, a_{T-1})``.
  States from the simulator (``source="sim"``) are what the physics did: a failed
  primitive leaves its bit at 0, so no such chain is required of them;
* a label is the evaluation truth of the task's correctness predicate:
  ``"correct"`` demonstrations satisfy :func:`tasks.task.is_correct`, ``"adversarial"``
  ones violate it, ``None`` means unknown.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping

import numpy as np

from tasks.task import (
    ACTION_INDEX,
    State,
    is_correct,
    transition,
    validate_action,
    validate_state,
    water_was_hot,
)

LABELS: tuple[str | None, ...] = ("correct", "adversarial", None)
SOURCES: tuple[str, ...] = ("symbolic", "sim")


@dataclass(frozen=True)
class Step:
    """One observation and the action taken in it."""

    state: State
    action: str

    def __post_init__(self) -> None:
        object.__setattr__(self, "state", validate_state(self.state))
        validate_action(self.action)


@dataclass(frozen=True)
class Demonstration:
    """One demonstration of the tea task (see the module docstring for its invariants)."""

    id: str
    participant: str
    label: str | None
    source: str
    steps: tuple[Step, ...]
    final_state: State
    meta: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("id", "participant"):
            value = getattr(self, name)
            if not isinstance(value, str) or not value:
                raise ValueError(f"{name} must be a non-empty string, got {value!r}")
        if self.label not in LABELS:
            raise ValueError(f"label must be 'correct', 'adversarial' or null, got {self.label!r}")
        if self.source not in SOURCES:
            raise ValueError(f"source must be one of {', '.join(SOURCES)}, got {self.source!r}")
        steps = tuple(self.steps)
        if not steps or not all(isinstance(s, Step) for s in steps):
            raise ValueError("a demonstration needs at least one step, each a Step")
        object.__setattr__(self, "steps", steps)
        object.__setattr__(self, "final_state", validate_state(self.final_state))
        if not isinstance(self.meta, Mapping):
            raise ValueError(f"meta must be a mapping, got {type(self.meta).__name__}")
        if self.source == "symbolic":
            self._check_symbolic_chain()
        self._check_label()

    def _check_symbolic_chain(self) -> None:
        observed = [s.state for s in self.steps[1:]] + [self.final_state]
        for i, (step, after) in enumerate(zip(self.steps, observed)):
            expected = transition(step.state, step.action)
            if after != expected:
                where = "final_state" if i == len(self.steps) - 1 else f"steps[{i + 1}].state"
                raise ValueError(
                    f"symbolic demonstration: {where} is {list(after)} but {step.action} "
                    f"in {list(step.state)} gives {list(expected)}"
                )

    def _check_label(self) -> None:
        if self.label is None:
            return
        correct = self.is_correct()
        if correct != (self.label == "correct"):
            verdict = "satisfies" if correct else "violates"
            raise ValueError(
                f"label {self.label!r} but the demonstration {verdict} the correctness predicate "
                f"(final state {list(self.final_state)}, hot water when poured: {water_was_hot(self.states, self.actions)})"
            )

    @property
    def states(self) -> tuple[State, ...]:
        """The state before each action (``T`` of them; ``final_state`` excluded)."""
        return tuple(s.state for s in self.steps)

    @property
    def actions(self) -> tuple[str, ...]:
        """The action names, in order."""
        return tuple(s.action for s in self.steps)

    def is_correct(self) -> bool:
        """The task's correctness predicate on this demonstration."""
        return is_correct(self.states, self.actions, self.final_state)

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """``(states, actions)`` for a learner: an int array ``(T, 6)`` and action indices ``(T,)``."""
        states = np.array(self.states, dtype=np.int64).reshape(len(self.steps), -1)
        actions = np.array([ACTION_INDEX[a] for a in self.actions], dtype=np.int64)
        return states, actions


def steps_from(states: Iterable[State], actions: Iterable[str]) -> tuple[Step, ...]:
    """Pair each state with the action taken in it."""
    return tuple(Step(s, a) for s, a in zip(states, actions, strict=True))
