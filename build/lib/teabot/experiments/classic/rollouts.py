"""Seeded episodes of a batched policy in a classic-control task.

Every episode starts from ``env.reset(seed=...)``, so an episode is reproducible from its
seed and its actions alone; the policy is queried once per step for all episodes still
running (one ``(N, d)`` call instead of N calls).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from teabot.experiments.classic.gym_tasks import ClassicTask, Policy


@dataclass(frozen=True)
class Rollout:
    """One episode: the states the policy saw and the actions it took (``states[t]`` -> ``actions[t]``)."""

    seed: int
    states: np.ndarray  # (T, d) float
    actions: np.ndarray  # (T,) int
    total_reward: float
    reached_goal: bool

    def __len__(self) -> int:
        return len(self.actions)

    def pair(self) -> tuple[np.ndarray, np.ndarray]:
        """The demonstration as the learners take it: ``(states, actions)``."""
        return self.states, self.actions


def rollouts(
    task: ClassicTask,
    policy: Policy,
    seeds: Sequence[int],
    max_steps: int | Sequence[int] | None = None,
) -> list[Rollout]:
    """Run ``policy`` from each seeded initial state until the goal, the env's time limit, or ``max_steps``.

    ``max_steps`` may be one number for all episodes or one per seed (the adversary is
    stopped where the expert from the same initial state stopped).
    """
    n = len(seeds)
    limits = np.broadcast_to(np.inf if max_steps is None else np.asarray(max_steps, dtype=float), (n,))
    envs = [task.make_env() for _ in range(n)]
    observations = [env.reset(seed=int(seed))[0] for env, seed in zip(envs, seeds)]
    states: list[list[np.ndarray]] = [[] for _ in range(n)]
    actions: list[list[int]] = [[] for _ in range(n)]
    rewards = np.zeros(n)
    reached = np.zeros(n, dtype=bool)
    running = [i for i in range(n) if limits[i] > 0]
    while running:
        chosen = policy(np.stack([observations[i] for i in running]))
        still_running = []
        for i, action in zip(running, chosen):
            states[i].append(np.asarray(observations[i], dtype=float))
            actions[i].append(int(action))
            observations[i], reward, terminated, truncated, _ = envs[i].step(int(action))
            rewards[i] += reward
            reached[i] = terminated
            if not (terminated or truncated or len(actions[i]) >= limits[i]):
                still_running.append(i)
        running = still_running
    for env in envs:
        env.close()
    dim = envs[0].observation_space.shape[0] if n else 0
    return [
        Rollout(
            seed=int(seeds[i]),
            states=np.array(states[i]).reshape(-1, dim),
            actions=np.array(actions[i], dtype=int),
            total_reward=float(rewards[i]),
            reached_goal=bool(reached[i]),
        )
        for i in range(n)
    ]
