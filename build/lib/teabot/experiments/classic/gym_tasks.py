"""The two classic-control tasks of the paper's section V, as gymnasium environments.

A :class:`ClassicTask` names a gymnasium environment, its scripted expert and the
"opposite" of each action that the adversary substitutes for the expert's choice:

- ``mountaincar`` (``MountainCar-v0``): actions 0 push left, 1 no push, 2 push right;
  the opposite swaps 0 and 2 and keeps 1. Goal: position >= 0.5 within 200 steps.
- ``acrobot`` (``Acrobot-v1``): actions 0, 1, 2 apply torque -1, 0, +1 N·m at the elbow;
  the opposite swaps -1 and +1 and keeps 0. Goal: the tip above the bar (height > 1)
  within 500 steps.

Both environments give reward -1 per step until the goal, so an episode's return is
minus its length; ``terminated`` from gymnasium is exactly "reached the goal".
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Callable

import numpy as np

from teabot.experiments.classic.experts import acrobot_expert, mountain_car_expert

if TYPE_CHECKING:
    import gymnasium

Policy = Callable[[np.ndarray], np.ndarray]
"""A batched deterministic policy: states ``(N, d)`` -> action indices ``(N,)``."""


@dataclass(frozen=True)
class ClassicTask:
    """A gymnasium task with a scripted expert and an action-reversal for the adversary."""

    name: str
    gym_id: str
    expert: Policy
    opposite: tuple[int, ...]  # opposite[a]: the action the adversary takes where the expert takes a

    @property
    def n_actions(self) -> int:
        return len(self.opposite)

    def make_env(self) -> "gymnasium.Env":
        """A fresh environment with gymnasium's own time limit (gymnasium is imported here, lazily)."""
        import gymnasium

        return gymnasium.make(self.gym_id)

    def normalise(self, states: np.ndarray) -> np.ndarray:
        """States mapped affinely from the observation box ``[low, high]`` onto ``[-1, 1]``.

        The learners see these, not the raw observations: Mountain-Car's velocity spans
        0.14 against the position's 1.8, and a linear policy on raw states would need a
        velocity weight some hundred times the others (which regularisation forbids).
        """
        low, high = self.observation_bounds
        return (np.asarray(states, dtype=float) - (high + low) / 2) / ((high - low) / 2)

    @cached_property
    def observation_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """``(low, high)`` of gymnasium's observation space."""
        env = self.make_env()
        space = env.observation_space
        env.close()
        return space.low.astype(float), space.high.astype(float)

    def adversary(self, states: np.ndarray) -> np.ndarray:
        """The adversarial policy: the opposite of the expert's action at every state."""
        return np.asarray(self.opposite)[self.expert(states)]


TASKS: dict[str, ClassicTask] = {
    "mountaincar": ClassicTask("mountaincar", "MountainCar-v0", mountain_car_expert, opposite=(2, 1, 0)),
    "acrobot": ClassicTask("acrobot", "Acrobot-v1", acrobot_expert, opposite=(2, 1, 0)),
}


def get_task(name: str) -> ClassicTask:
    """The task called ``name``; a ``ValueError`` naming the known ones otherwise."""
    try:
        return TASKS[name]
    except KeyError:
        raise ValueError(f"unknown environment {name!r} (known: {', '.join(TASKS)})") from None
