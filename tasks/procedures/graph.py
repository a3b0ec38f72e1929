"""A procedure as a partial order of steps: which step needs which, which may be left out or repeated.

A task of n steps is a directed acyclic graph: ``needs[s]`` are the steps that must be done
before step ``s``. The state of a procedure is the steps done so far (one bit per step), and
doing step ``s`` sets bit ``s``. A sequence of steps is **correct** when every step is taken
with all it needs done, no step that is not ``repeatable`` is taken twice, and every step that is
not ``optional`` is done by the end. An optional step is needed by no required step (leaving it
out must leave the rest doable).

:func:`random_task_graph` draws one in layers: step ids are shuffled, the steps spread over
``depth`` layers (depth 2: wide and shallow; depth n: a chain), and every step beyond the first
layer needs one step of the layer before and, now and then, older ones.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Sequence

import numpy as np

MIN_STEPS, MAX_STEPS = 5, 30


@dataclass(frozen=True)
class TaskGraph:
    """``needs[s]``: the steps done before step ``s`` (direct needs); ``optional``, ``repeatable``: step sets."""

    needs: tuple[frozenset[int], ...]
    optional: frozenset[int] = field(default_factory=frozenset)
    repeatable: frozenset[int] = field(default_factory=frozenset)

    def __post_init__(self) -> None:
        object.__setattr__(self, "needs", tuple(frozenset(int(b) for b in row) for row in self.needs))
        object.__setattr__(self, "optional", frozenset(int(s) for s in self.optional))
        object.__setattr__(self, "repeatable", frozenset(int(s) for s in self.repeatable))
        n = len(self.needs)
        if not MIN_STEPS <= n <= MAX_STEPS:
            raise ValueError(f"a procedure has {MIN_STEPS} to {MAX_STEPS} steps, got {n}")
        for s, row in enumerate(self.needs):
            outside = sorted(b for b in row if not 0 <= b < n or b == s)
            if outside:
                raise ValueError(f"step {s} needs {outside}: a need must be another step in 0 ... {n - 1}")
        for name, steps in (("optional", self.optional), ("repeatable", self.repeatable)):
            outside = sorted(s for s in steps if not 0 <= s < n)
            if outside:
                raise ValueError(f"{name} steps {outside} are not steps of 0 ... {n - 1}")
        cycle = find_cycle(self.needs)
        if cycle:
            raise ValueError("the task graph has a cycle: " + " needs ".join(map(str, cycle)))
        for s in range(n):
            needed_optional = sorted(self.needs[s] & self.optional)
            if s not in self.optional and needed_optional:
                raise ValueError(f"required step {s} needs optional steps {needed_optional}")
        if len(self.optional) == n:
            raise ValueError("every step is optional: a procedure needs at least one required step")

    @property
    def n_steps(self) -> int:
        return len(self.needs)

    @cached_property
    def required(self) -> frozenset[int]:
        return frozenset(range(self.n_steps)) - self.optional

    @cached_property
    def ancestors(self) -> tuple[frozenset[int], ...]:
        """Every step needed before each step, directly or through others (the transitive closure)."""
        done: dict[int, frozenset[int]] = {}
        for s in topological_order(self.needs):
            done[s] = frozenset(self.needs[s]).union(*(done[b] for b in self.needs[s]))
        return tuple(done[s] for s in range(self.n_steps))

    @cached_property
    def edges(self) -> tuple[tuple[int, int], ...]:
        """The direct needs as pairs ``(before, after)``."""
        return tuple((b, s) for s in range(self.n_steps) for b in sorted(self.needs[s]))

    @cached_property
    def depth(self) -> int:
        """The number of steps on the longest chain of needs."""
        level: dict[int, int] = {}
        for s in topological_order(self.needs):
            level[s] = 1 + max((level[b] for b in self.needs[s]), default=0)
        return max(level.values())

    def first_violation(self, steps: Sequence[int]) -> int | None:
        """The index of the first step that makes ``steps`` wrong (taken before a step it needs, or a
        second time though not repeatable), ``len(steps)`` when every step is right but a required
        one is never done, ``None`` when the sequence is correct."""
        done: set[int] = set()
        for t, s in enumerate(steps):
            if not 0 <= s < self.n_steps:
                raise ValueError(f"step {s} at index {t} is not a step of 0 ... {self.n_steps - 1}")
            if (s in done and s not in self.repeatable) or not self.needs[s] <= done:
                return t
            done.add(s)
        return None if self.required <= done else len(steps)

    def is_correct(self, steps: Sequence[int]) -> bool:
        return self.first_violation(steps) is None


def find_cycle(needs: Sequence[frozenset[int]]) -> list[int]:
    """A cycle of ``needs`` as the steps along it (first repeated last), or ``[]`` when there is none."""
    colour = [0] * len(needs)  # 0 unseen, 1 on the path, 2 finished
    path: list[int] = []

    def visit(s: int) -> list[int]:
        colour[s] = 1
        path.append(s)
        for b in sorted(needs[s]):
            if 0 <= b < len(needs):
                if colour[b] == 1:
                    return path[path.index(b):] + [b]
                if colour[b] == 0 and (found := visit(b)):
                    return found
        path.pop()
        colour[s] = 2
        return []

    for s in range(len(needs)):
        if colour[s] == 0 and (found := visit(s)):
            return found
    return []


def topological_order(needs: Sequence[frozenset[int]]) -> list[int]:
    """The steps, each after all it needs (ties by id); for an acyclic ``needs``."""
    order: list[int] = []
    placed: set[int] = set()
    while len(order) < len(needs):
        ready = [s for s in range(len(needs)) if s not in placed and needs[s] <= placed]
        order.extend(ready)
        placed.update(ready)
    return order


def random_task_graph(n_steps: int, rng: np.random.Generator, depth: int | None = None,
                      extra_need_rate: float = 0.3, optional_share: float = 0.1,
                      repeatable_share: float = 0.1) -> TaskGraph:
    """A random layered task (see the module docstring): ``depth`` layers (drawn in 2 ... n when
    ``None``); each step beyond the first layer needs one step of the previous layer, and each older
    step with probability ``extra_need_rate / layer`` (at most two extra); ``optional_share`` of the
    steps that nothing needs are optional, ``repeatable_share`` of all steps repeatable."""
    if not MIN_STEPS <= n_steps <= MAX_STEPS:
        raise ValueError(f"a procedure has {MIN_STEPS} to {MAX_STEPS} steps, got {n_steps}")
    depth = int(rng.integers(2, n_steps + 1)) if depth is None else depth
    if not 2 <= depth <= n_steps:
        raise ValueError(f"depth must be in 2 ... {n_steps} (the number of steps), got {depth}")
    for name, share in (("extra_need_rate", extra_need_rate), ("optional_share", optional_share),
                        ("repeatable_share", repeatable_share)):
        if not 0.0 <= share <= 1.0:
            raise ValueError(f"{name} must be in [0, 1], got {share}")
    ids = [int(s) for s in rng.permutation(n_steps)]
    sizes = np.ones(depth, dtype=int) + np.bincount(rng.integers(0, depth, n_steps - depth), minlength=depth)
    layers, start = [], 0
    for size in sizes:
        layers.append(ids[start:start + size])
        start += size
    needs: list[set[int]] = [set() for _ in range(n_steps)]
    for level in range(1, depth):
        older = [s for layer in layers[:level - 1] for s in layer]
        for s in layers[level]:
            needs[s].add(int(rng.choice(layers[level - 1])))
            extra = [b for b in older if rng.random() < extra_need_rate / level]
            needs[s].update(extra[:2])
    needed = set().union(*needs)
    sinks = [s for s in range(n_steps) if s not in needed]
    n_optional = min(int(round(optional_share * n_steps)), len(sinks) - 1)
    optional = {int(s) for s in rng.choice(sinks, size=max(n_optional, 0), replace=False)}
    repeatable = {int(s) for s in rng.choice(n_steps, size=int(round(repeatable_share * n_steps)), replace=False)}
    return TaskGraph(tuple(frozenset(row) for row in needs), frozenset(optional), frozenset(repeatable))
