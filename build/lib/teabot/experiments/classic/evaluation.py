"""How good a policy is: its return in seeded episodes, and its agreement with the expert."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from teabot.experiments.classic.rollouts import rollouts
from teabot.experiments.classic.gym_tasks import ClassicTask, Policy


def episode_returns(task: ClassicTask, policy: Policy, seeds: Sequence[int]) -> np.ndarray:
    """Undiscounted return of ``policy`` from each seeded initial state (env time limit applies)."""
    return np.array([episode.total_reward for episode in rollouts(task, policy, seeds)])


def random_policy(n_actions: int, seed: int = 0) -> Policy:
    """Uniformly random actions (the paper's lower reference line)."""
    rng = np.random.default_rng(seed)
    return lambda states: rng.integers(n_actions, size=len(states))


def accuracy(policy: Policy, states: np.ndarray, actions: np.ndarray) -> float:
    """Fraction of ``states`` at which ``policy`` takes the demonstrated action."""
    return float(np.mean(policy(states) == actions))
