"""Task precedence graphs learned from (weighted) demonstrations.

The states are binary vectors (a coordinate above 0.5 is "set"). Two things are read off
the demonstrations, generically — nothing here knows what the coordinates mean:

* **Effects.** The effect of action ``a`` is the state coordinate that flips 0 → 1 when
  ``a`` is taken: ``effect(a) = argmax_j P_w(s'_j = 1, s_j = 0 | a)``, kept when that
  rate is at least ``min_effect_rate`` (an action that changes nothing, such as a
  hesitation, has no effect). ``s'`` is the next state of the same demonstration (the
  final state after its last step, when the demonstration carries one).
* **Precedence.** ``b`` precedes ``a`` ("a happens after b") when ``b``'s effect is
  already in the state when ``a`` is taken for the last time in a demonstration (the
  occurrence whose effect stays: an extra stir halfway through does not count), in at
  least a fraction ``min_support`` of the (weighted) demonstrations that take ``a``:
  ``support(b → a) = Σ_d w_d [s_effect(b) set at a's last step in d] / Σ_{d ∋ a} w_d``.

Each demonstration counts with its weight, so a graph built with R-MaxEnt's weights is
the graph of the trusted demonstrations only.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from learners.demos import StackedDemos


@dataclass(frozen=True)
class PrecedenceGraph:
    """``effects[a]``: the state coordinate action ``a`` sets, or -1 when it has none.
    ``predecessors[a]``: the actions whose effect is in the state whenever ``a`` is taken."""

    effects: tuple[int, ...]
    predecessors: tuple[tuple[int, ...], ...]

    @cached_property
    def successors(self) -> tuple[tuple[int, ...], ...]:
        n = len(self.effects)
        return tuple(tuple(a for a in range(n) if b in self.predecessors[a]) for b in range(n))

    @property
    def edges(self) -> list[tuple[int, int]]:
        """``(b, a)`` for every "a happens after b"."""
        return [(b, a) for a, preds in enumerate(self.predecessors) for b in preds]


# A rate or support that equals its threshold in exact arithmetic counts as reaching it:
# weighted sums over many demonstrations (a study repeated 100 times, weights M/D) round
# either side of it, which made the graph, and so Fig. 2's problem, depend on D and on the
# order of summation.
RATE_TOLERANCE = 1e-9


def _by_action(actions: np.ndarray, weights: np.ndarray, n_actions: int) -> np.ndarray:
    """(A, n): row ``a`` holds the weights of the steps that take ``a``, zeros elsewhere."""
    taken = np.zeros((n_actions, len(actions)))
    known = actions < n_actions
    taken[actions[known], np.flatnonzero(known)] = weights[known]
    return taken


def discover_effects(stacked: StackedDemos, n_actions: int, step_weights: np.ndarray,
                     min_effect_rate: float) -> tuple[int, ...]:
    """The state coordinate each action sets (-1: none); see the module docstring."""
    known = stacked.has_next
    now, after = stacked.states[known] > 0.5, stacked.next_states[known] > 0.5
    rises = (~now & after).astype(float)  # (n, d)
    actions, weights = stacked.actions[known], step_weights[known]
    taken = _by_action(actions, weights, n_actions)
    totals = taken.sum(axis=1)
    rises_by_action = taken @ rises  # (A, d)
    if rises.shape[1] == 0:
        return (-1,) * n_actions
    rate = np.divide(rises_by_action, totals[:, None], out=np.zeros_like(rises_by_action),
                     where=totals[:, None] > 0)
    best = np.argmax(rate, axis=1)
    keep = (totals > 0) & (rate[np.arange(n_actions), best] >= min_effect_rate * (1 - RATE_TOLERANCE))
    return tuple(np.where(keep, best, -1).tolist())


def last_occurrences(stacked: StackedDemos, n_actions: int) -> np.ndarray:
    """Indices of the steps at which each demonstration takes each of its actions for the last time."""
    keys = (stacked.demo_index * n_actions + stacked.actions)[::-1]
    _, first_from_end = np.unique(keys, return_index=True)
    return np.sort(len(keys) - 1 - first_from_end)


def build_precedence_graph(stacked: StackedDemos, n_actions: int, demo_weights: np.ndarray,
                           min_support: float = 0.5, min_effect_rate: float = 0.5) -> PrecedenceGraph:
    """The precedence graph of the demonstrations weighted by ``demo_weights`` (D,)."""
    step_weights = demo_weights[stacked.demo_index]
    effects = discover_effects(stacked, n_actions, step_weights, min_effect_rate)
    last = last_occurrences(stacked, n_actions)
    bits = stacked.states[last] > 0.5
    actions, weights = stacked.actions[last], step_weights[last]
    taken = _by_action(actions, weights, n_actions)
    totals = taken.sum(axis=1)
    effect_index = np.array([max(e, 0) for e in effects])
    done = taken @ bits[:, effect_index].astype(float)  # (A, A): weight of a's last steps with b's effect set
    effect_of = np.asarray(effects)
    support = np.divide(done, totals[:, None], out=np.zeros_like(done), where=totals[:, None] > 0)
    allowed = ((effect_of[None, :] >= 0) & (effect_of[None, :] != effect_of[:, None])
               & (totals[:, None] > 0) & (support >= min_support * (1 - RATE_TOLERANCE)))  # [a, b]: b may precede a
    predecessors = [tuple(np.flatnonzero(row).tolist()) for row in allowed]
    return PrecedenceGraph(effects=effects, predecessors=tuple(predecessors))
