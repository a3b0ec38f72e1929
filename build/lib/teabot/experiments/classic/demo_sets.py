"""Expert and adversarial demonstrations, as the paper makes them (section V-A).

An adversarial demonstration is *not* a noisy expert: at every state the adversary takes
the opposite of the expert's action (Mountain-Car 0 <-> 2, Acrobot -1 <-> +1 torque; the
neutral action stays) and the environment is stepped with that swapped action, so its
states follow the wrong policy. It lasts as long as the expert's demonstration from the
same initial state (the expert's length is the demonstrator's "turn"), which keeps each
demonstration's share of the pooled state-action pairs comparable; left running to the
time limit the adversary, which never reaches the goal, would simply have more data.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from teabot.experiments.classic.rollouts import Rollout, rollouts
from teabot.experiments.classic.gym_tasks import ClassicTask


@dataclass(frozen=True)
class DemoSet:
    """Demonstrations with the ground truth of which are adversarial."""

    episodes: list[Rollout]
    adversarial: np.ndarray  # (D,) bool

    def pairs(self) -> list[tuple[np.ndarray, np.ndarray]]:
        return [episode.pair() for episode in self.episodes]


def expert_demos(task: ClassicTask, seeds: Sequence[int]) -> list[Rollout]:
    """The expert from each seeded initial state, until it reaches the goal (or the time limit)."""
    return rollouts(task, task.expert, seeds)


def adversarial_demos(task: ClassicTask, seeds: Sequence[int]) -> list[Rollout]:
    """The action-reversing adversary from each seeded initial state, for the expert's length from there."""
    lengths = [len(episode) for episode in expert_demos(task, seeds)]
    return rollouts(task, task.adversary, seeds, max_steps=lengths)


def demo_set(task: ClassicTask, seeds: Sequence[int], adversarial: Sequence[bool]) -> DemoSet:
    """One demonstration per seed, adversarial where ``adversarial`` says so."""
    mask = np.asarray(adversarial, dtype=bool)
    if mask.shape != (len(seeds),):
        raise ValueError(f"need one adversarial flag per seed ({len(seeds)}), got {mask.shape}")
    seeds = np.asarray(seeds)
    by_seed = {e.seed: e for e in expert_demos(task, seeds[~mask])}
    by_seed |= {e.seed: e for e in adversarial_demos(task, seeds[mask])}
    return DemoSet(episodes=[by_seed[int(s)] for s in seeds], adversarial=mask)
