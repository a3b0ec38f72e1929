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


# A rate or support that equals its threshold in exact arithmetic counts as reaching it:
# weighted sums over many demonstrations (a study repeated 100 times, weights M/D) round
# either side of it, which made the graph, and so Fig. 2's problem, depend on D and on the
# order of summation.
RATE_TOLERANCE = 1e-9


def discover_effects(stacked: StackedDemos, n_actions: int, step_weights: np.ndarray,
                     min_effect_rate: float) -> tuple[int, ...]:
    """The state coordinate each action sets (-1: none); see the module docstring.
    ``step_weights``: each step's demonstration weight."""
    rises = (stacked.states <= 0.5) & (stacked.next_states > 0.5)  # (N, n)
    effects = []
    for a in range(n_actions):
        taking = stacked.has_next & (stacked.actions == a)  # a's steps whose next state is known
        total = step_weights[taking].sum()
        if total <= 0 or rises.shape[1] == 0:
            effects.append(-1)
            continue
        rate = step_weights[taking] @ rises[taking] / total  # (n,)
        best = int(np.argmax(rate))
        effects.append(best if rate[best] >= min_effect_rate * (1 - RATE_TOLERANCE) else -1)
    return tuple(effects)


def build_precedence_graph(stacked: StackedDemos, n_actions: int, demo_weights: np.ndarray,
                           min_support: float = 0.5, min_effect_rate: float = 0.5) -> PrecedenceGraph:
    """The precedence graph of the demonstrations weighted by ``demo_weights`` (D,) (steps of
    actions outside ``range(n_actions)`` are left out)."""
    step_weights = demo_weights[stacked.demo_index]
    effects = discover_effects(stacked, n_actions, step_weights, min_effect_rate)
    # the step at which each demonstration takes each of its actions for the last time
    ours = np.flatnonzero(stacked.actions < n_actions)
    keys = (stacked.demo_index[ours] * n_actions + stacked.actions[ours])[::-1]
    _, first_from_end = np.unique(keys, return_index=True)
    last = np.sort(ours[len(ours) - 1 - first_from_end])
    predecessors = []
    for a in range(n_actions):
        at = last[stacked.actions[last] == a]
        total = step_weights[at].sum()  # the weight of the demonstrations that take a
        predecessors.append(tuple(
            b for b in range(n_actions) if effects[b] >= 0 and effects[b] != effects[a] and total > 0
            and step_weights[at] @ (stacked.states[at, effects[b]] > 0.5) / total
            >= min_support * (1 - RATE_TOLERANCE)))
    return PrecedenceGraph(effects=effects, predecessors=tuple(predecessors))
