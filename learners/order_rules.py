"""Order rules with support: how surprising each demonstration's steps are under the others.

States are binary (a coordinate above 0.5 is set); nothing here knows what a coordinate or an
action means. Each action's effect is the coordinate it sets (:func:`learners.tpg.discover_effects`).
Three kinds of rule are read off every demonstration d, each with the step index at which d
keeps or breaks it (``at``):

* ``("after", a, j)`` — when a's effect came about for the last time, coordinate j was set;
  applies when d's a set its effect, judged at that step. j ranges over the coordinates no
  action undoes (as in :mod:`learners.invariants`).
* ``("end", -1, j)`` — j is set in the final state; applies always, judged at T_d (the stop).
* ``("once", a, -1)`` — a is never taken again once its effect is set (a step that changes
  nothing); applies when d takes a, judged at the first such repeat.

Unlike a strict precedence graph these rules carry **support**. The chance that a demonstration
breaks rule r, estimated from the *other* demonstrations (weights w, leave-one-out, Laplace):

    p_{-d}(r) = (Σ_{d' ≠ d} w_d' [d' breaks r] + 1) / (Σ_{d' ≠ d} w_d' [r applies to d'] + 2),

and the surprise of d's breaking it is −log p_{-d}(r). A habit (an order some take and some do
not) is broken often and costs little; a rule every other demonstration keeps costs
log(D + 1). Leaving d out means a mistake cannot vouch for itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from learners.demos import StackedDemos
from learners.invariants import undone_by_an_action
from learners.tpg import discover_effects


@dataclass(frozen=True)
class OrderRules:
    """``rules[r]``; ``applies``, ``broken`` (D, R) bool; ``at`` (D, R) int: the step index (within
    each demonstration) at which d keeps or breaks r, T_d for end rules."""

    rules: tuple[tuple[str, int, int], ...]
    applies: np.ndarray
    broken: np.ndarray
    at: np.ndarray

    @classmethod
    def from_stacked(cls, stacked: StackedDemos, n_actions: int) -> "OrderRules":
        """The rules of checked, stacked demonstrations that carry their final state."""
        ends = np.cumsum(stacked.lengths) - 1
        if np.any(stacked.lengths == 0) or not np.all(stacked.has_next[ends]):
            raise ValueError("order rules need every demonstration to have a step and its final state "
                             "(T + 1 states, the last one final)")
        n_demos = stacked.n_demos
        first_step = np.cumsum(stacked.lengths) - stacked.lengths
        local = np.arange(len(stacked.actions)) - first_step[stacked.demo_index]
        effects = discover_effects(stacked, n_actions, np.ones(len(stacked.actions)), min_effect_rate=0.5)
        before, after = stacked.states > 0.5, stacked.next_states > 0.5
        final = after[ends]
        coords = sorted({e for e in effects if e >= 0})
        kept_coords = [j for j in coords if not undone_by_an_action(stacked, before, after, j, n_actions)]
        rules: list[tuple[str, int, int]] = []
        columns: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        for j in coords:
            rules.append(("end", -1, j))
            columns.append((np.ones(n_demos, bool), ~final[:, j], stacked.lengths.copy()))
        steps = np.arange(len(stacked.actions))
        for a, e in enumerate(effects):
            if e < 0:
                continue
            rises = steps[(stacked.actions == a) & ~before[:, e] & after[:, e]]
            last = np.full(n_demos, -1)
            np.maximum.at(last, stacked.demo_index[rises], rises)
            has = last >= 0
            context = before[np.maximum(last, 0)]
            when = np.where(has, local[np.maximum(last, 0)], 0)
            for j in kept_coords:
                if j != e:
                    rules.append(("after", a, j))
                    columns.append((has, has & ~context[:, j], when))
            idle = steps[(stacked.actions == a) & before[:, e] & after[:, e]
                         & np.all(before == after, axis=1)]
            repeat = np.full(n_demos, np.iinfo(int).max)
            np.minimum.at(repeat, stacked.demo_index[idle], idle)
            takes = np.bincount(stacked.demo_index[stacked.actions == a], minlength=n_demos) > 0
            repeated = repeat < np.iinfo(int).max
            rules.append(("once", a, -1))
            columns.append((takes, repeated, np.where(repeated, local[np.minimum(repeat, len(local) - 1)], 0)))
        applies, broken, at = (np.array([c[i] for c in columns]).T.reshape(n_demos, len(rules)) for i in range(3))
        return cls(rules=tuple(rules), applies=applies.astype(bool), broken=broken.astype(bool), at=at.astype(int))

    def break_chance(self, weights: np.ndarray | None = None) -> np.ndarray:
        """(D, R): p_{-d}(r), the chance of breaking r estimated from the other demonstrations
        weighted by ``weights`` (default all ones), with one break and one keep added (Laplace)."""
        w = np.ones(len(self.applies)) if weights is None else np.asarray(weights, dtype=float)
        breaks = w @ self.broken - w[:, None] * self.broken
        applies = w @ self.applies - w[:, None] * self.applies
        return (breaks + 1.0) / (applies + 2.0)

    def surprise(self, weights: np.ndarray | None = None) -> np.ndarray:
        """(D, R): −log p_{-d}(r) where d breaks r, 0 elsewhere."""
        return np.where(self.broken, -np.log(self.break_chance(weights)), 0.0)


def first_wrong_steps(surprise: np.ndarray, at: np.ndarray, share: float = 0.8) -> list[int | None]:
    """Per demonstration, the earliest step index at which it breaks a rule whose surprise is at
    least ``share`` of the largest surprise it breaks (``None`` when it breaks nothing)."""
    named: list[int | None] = []
    for row, when in zip(surprise, at):
        if not np.any(row > 0):
            named.append(None)
            continue
        times = np.unique(when[row > 0])
        totals = np.array([row[(row > 0) & (when == t)].max() for t in times])
        named.append(int(times[np.flatnonzero(totals >= share * totals.max())[0]]))
    return named
