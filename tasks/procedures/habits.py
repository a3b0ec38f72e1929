"""Participants' habits: each has a preferred way through the partial order, varied per trial.

A habit is a priority per step (lower first). A trial perturbs the priorities by Gaussian noise
of scale ``dispersion`` and takes, at every point, the ready step (all it needs done) of least
perturbed priority — a linearisation near the participant's favourite one. Optional steps are
done with the participant's own probability, and a repeatable step is done again, later, with
the participant's repeat rate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tasks.procedures.graph import TaskGraph


@dataclass(frozen=True)
class Habit:
    """``priority[s]``: how early the participant likes step s (lower first); ``dispersion``: the
    per-trial noise on it; ``include_optional``: P(an optional step is done); ``repeat_rate``:
    P(a repeatable step is done a second time)."""

    priority: tuple[float, ...]
    dispersion: float
    include_optional: float
    repeat_rate: float

    def __post_init__(self) -> None:
        for name in ("dispersion",):
            if not getattr(self, name) >= 0:
                raise ValueError(f"{name} must be >= 0, got {getattr(self, name)}")
        for name in ("include_optional", "repeat_rate"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name} is a probability in [0, 1], got {getattr(self, name)}")

    def perform(self, graph: TaskGraph, rng: np.random.Generator) -> list[int]:
        """One correct trial: a linearisation near the habit's, optional steps kept or not, repeats added."""
        n = graph.n_steps
        if len(self.priority) != n:
            raise ValueError(f"the habit orders {len(self.priority)} steps, the task has {n}")
        keys = np.asarray(self.priority) + self.dispersion * rng.normal(size=n)
        skipped = {s for s in sorted(graph.optional) if rng.random() >= self.include_optional}
        wanted = [s for s in range(n) if s not in skipped]
        done: set[int] = set()
        steps: list[int] = []
        while True:
            ready = [s for s in wanted if s not in done and graph.needs[s] <= done]
            if not ready:
                break
            s = min(ready, key=lambda r: (keys[r], r))
            steps.append(s)
            done.add(s)
        for s in sorted(graph.repeatable & done):
            if rng.random() < self.repeat_rate:
                first = steps.index(s)
                steps.insert(int(rng.integers(first + 1, len(steps) + 1)), s)
        return steps


def make_habit(graph: TaskGraph, rng: np.random.Generator, dispersion: float) -> Habit:
    """A participant's habit: priorities N(0, 1) per step, P(optional) in [0.3, 0.9], repeat rate in [0, 0.4]."""
    return Habit(priority=tuple(float(x) for x in rng.normal(size=graph.n_steps)), dispersion=float(dispersion),
                 include_optional=float(rng.uniform(0.3, 0.9)), repeat_rate=float(rng.uniform(0.0, 0.4)))
