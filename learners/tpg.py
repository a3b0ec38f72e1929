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


@dataclass(frozen=True)
class StepCounts:
    """What a precedence graph needs from the steps, per demonstration, so that the graph of
    weights w is a few products w · (D, ·).

    ``known[d, a]``: d's steps taking a whose next state is known; ``rises[d, a·n + j]``:
    those of them that set coordinate j (0 → 1); ``takes[d, a]``: 1 when d takes a;
    ``last_bits[d, a·n + j]``: coordinate j set at d's last step taking a (n = state length).
    """

    known: np.ndarray  # (D, A)
    rises: np.ndarray  # (D, A·n)
    takes: np.ndarray  # (D, A)
    last_bits: np.ndarray  # (D, A·n)


def step_counts(stacked: StackedDemos, n_actions: int) -> StepCounts:
    """:class:`StepCounts` of ``stacked`` (steps of actions outside ``range(n_actions)`` are left out;
    at least one step must be left)."""
    n_demos = stacked.n_demos
    ours = np.flatnonzero(stacked.actions < n_actions)
    key = stacked.demo_index[ours] * n_actions + stacked.actions[ours]  # (demonstration, action) of each step
    # the steps grouped by key, in time order within a group (a stable sort), and where each group starts
    order = np.argsort(key, kind="stable")
    sorted_keys = key[order]
    starts = np.flatnonzero(np.concatenate(([True], sorted_keys[1:] != sorted_keys[:-1])))
    group_keys = sorted_keys[starts]
    steps = ours[order]
    known = stacked.has_next[steps]
    rises = known[:, None] & (stacked.states[steps] <= 0.5) & (stacked.next_states[steps] > 0.5)
    last = steps[np.append(starts[1:], len(steps)) - 1]  # each group's last step

    def by_key(per_group: np.ndarray) -> np.ndarray:
        out = np.zeros((n_demos * n_actions, *per_group.shape[1:]))
        out[group_keys] = per_group
        return out.reshape(n_demos, -1)

    return StepCounts(known=by_key(np.add.reduceat(known.astype(float), starts)),
                      rises=by_key(np.add.reduceat(rises.astype(float), starts, axis=0)),
                      takes=by_key(np.ones(len(starts))),
                      last_bits=by_key((stacked.states[last] > 0.5).astype(float)))


def discover_effects(counts: StepCounts, demo_weights: np.ndarray, min_effect_rate: float) -> tuple[int, ...]:
    """The state coordinate each action sets (-1: none); see the module docstring."""
    totals = demo_weights @ counts.known  # (A,): weight of each action's steps with a known next state
    n_actions = len(totals)
    if counts.rises.shape[1] == 0:
        return (-1,) * n_actions
    rises_by_action = (demo_weights @ counts.rises).reshape(n_actions, -1)  # (A, n)
    rate = np.divide(rises_by_action, totals[:, None], out=np.zeros_like(rises_by_action),
                     where=totals[:, None] > 0)
    best = np.argmax(rate, axis=1)
    keep = (totals > 0) & (rate[np.arange(n_actions), best] >= min_effect_rate * (1 - RATE_TOLERANCE))
    return tuple(np.where(keep, best, -1).tolist())


def build_precedence_graph(stacked: StackedDemos, n_actions: int, demo_weights: np.ndarray,
                           min_support: float = 0.5, min_effect_rate: float = 0.5) -> PrecedenceGraph:
    """The precedence graph of the demonstrations weighted by ``demo_weights`` (D,)."""
    counts = step_counts(stacked, n_actions)
    effects = discover_effects(counts, demo_weights, min_effect_rate)
    totals = demo_weights @ counts.takes  # (A,): weight of the demonstrations that take each action
    bits_done = (demo_weights @ counts.last_bits).reshape(n_actions, -1)  # (A, n): weight of a's last steps with j set
    effect_of = np.asarray(effects)
    done = bits_done[:, np.maximum(effect_of, 0)]  # (A, A): weight of a's last steps with b's effect set
    support = np.divide(done, totals[:, None], out=np.zeros_like(done), where=totals[:, None] > 0)
    allowed = ((effect_of[None, :] >= 0) & (effect_of[None, :] != effect_of[:, None])
               & (totals[:, None] > 0) & (support >= min_support * (1 - RATE_TOLERANCE)))  # [a, b]: b may precede a
    predecessors = tuple(tuple(b for b, ok in enumerate(row) if ok) for row in allowed.tolist())
    return PrecedenceGraph(effects=effects, predecessors=predecessors)
