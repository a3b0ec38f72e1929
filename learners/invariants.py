"""Invariants of the majority: which demonstrations break what the others always do.

States are binary vectors (a coordinate above 0.5 is set) and nothing here knows what a
coordinate or an action means. Two kinds of rule are read off the demonstrations:

* **Effects.** Each action's effect is the coordinate it sets (:func:`learners.tpg.discover_effects`,
  every demonstration counted once: what an action does is not a matter of trust). The
  *lasting* step of action ``a`` in a demonstration is the last step at which ``a`` set its
  effect ``e`` (``s_e = 0`` before, ``1`` after), counted only when ``e`` is still set in the
  final state: an extra stir undone by a later ingredient is not lasting; of two pours the
  first one is, when it set the coordinate and nothing cleared it.
* **Goal rules** ``end(j)``: coordinate ``j`` is set in the final state. The *goal* is the
  set of coordinates that a majority of the demonstrations end with; a
  demonstration that ends without one of them has not done what the others do.
* **Order rules** ``a after j``: when ``a``'s lasting step happened, coordinate ``j`` was
  set. ``j`` ranges over the coordinates that some action sets and no action undoes (clears
  in most of its steps): a coordinate that can be undone (stirring, undone by the next
  ingredient) is no progress that a later step could need; one that fell once by a drift
  of the physics still is. A demonstration breaks the rule when ``a``'s
  effect lasted but came about while ``j`` was not yet set.

Habits and mistakes differ in how the demonstrations agree on a rule. A habit — an order
some people prefer — is a rule that the demonstrations split on, with exceptions on both
sides; a rule of the task is kept by every correct demonstration, so excluding its
breakers leaves it without an exception. :func:`detect` therefore works in two stages:

1. **The goal.** Every demonstration that misses a goal coordinate is excluded. The goal is
   a majority vote per coordinate, robust while fewer than half miss any one coordinate,
   and needs no count of how many to trust.
2. **The order** (only when the number to trust, M, is given). Among the demonstrations
   that reach the goal, the k that must still go are chosen as the *simplest explanation*:
   the fewest order rules whose breakers are exactly k demonstrations, each of them then
   kept by every trusted one (:func:`explain`). A habit rarely has exactly k breakers, and
   a habit that is a tendency (a participant who *usually* adds milk first) has no single
   rule that separates it; a mistake made every time does. Without M this stage is not
   run: an order that a minority takes is, on the data alone, a habit — excluding its
   breakers would flag a rare but legal order as often as a mistake.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from learners.demos import StackedDemos
from learners.tpg import discover_effects

# Cost of a demonstration that must be excluded but no chosen rule explains, in rules:
# one unexplained exclusion costs as much as two more rules in the explanation.
UNEXPLAINED_COST = 2.0


@dataclass(frozen=True)
class RuleTable:
    """The rules of a set of demonstrations and which demonstration keeps or breaks each.

    ``rules[r]`` is ``("end", -1, j)`` or ``("after", a, j)``; ``applies[d, r]``: rule r
    says something about demonstration d (goal rules always; ``a after j`` when d has a
    lasting step of ``a``); ``broken[d, r]``: d breaks it. ``effects[a]``: the coordinate
    action a sets, -1 for none.
    """

    rules: tuple[tuple[str, int, int], ...]
    applies: np.ndarray  # (D, R) bool
    broken: np.ndarray  # (D, R) bool
    effects: tuple[int, ...]

    @property
    def is_goal(self) -> np.ndarray:
        """(R,) bool: which rules are goal rules."""
        return np.array([kind == "end" for kind, _, _ in self.rules], dtype=bool)

    @classmethod
    def from_stacked(cls, stacked: StackedDemos, n_actions: int) -> "RuleTable":
        """The rule table of checked, stacked demonstrations that all carry their final state."""
        ends = np.cumsum(stacked.lengths) - 1
        if not np.all(stacked.has_next[ends]):
            missing = int(np.flatnonzero(~stacked.has_next[ends])[0])
            raise ValueError(f"the goal and order rules need each demonstration's final state: demonstration "
                             f"{missing} has as many states as actions (give T + 1 states, the last one final)")
        if not (np.all((stacked.states == 0) | (stacked.states == 1))
                and np.all((stacked.next_states == 0) | (stacked.next_states == 1))):
            raise ValueError("the goal and order rules are read off binary states: every state value must be 0 or 1")
        n_demos = stacked.n_demos
        effects = discover_effects(stacked, n_actions, np.ones(len(stacked.actions)), min_effect_rate=0.5)
        final = stacked.next_states[ends] > 0.5  # (D, n)
        before = stacked.states > 0.5
        after = stacked.next_states > 0.5
        coords = sorted({e for e in effects if e >= 0})
        preconditions = [j for j in coords if not undone_by_an_action(stacked, before, after, j, n_actions)]
        rules: list[tuple[str, int, int]] = []
        applies: list[np.ndarray] = []
        broken: list[np.ndarray] = []
        for j in coords:
            rules.append(("end", -1, j))
            applies.append(np.ones(n_demos, dtype=bool))
            broken.append(~final[:, j])
        steps = np.arange(len(stacked.actions))
        for a, e in enumerate(effects):
            if e < 0:
                continue
            rises = steps[(stacked.actions == a) & ~before[:, e] & after[:, e] & stacked.has_next]
            last = np.full(n_demos, -1)
            np.maximum.at(last, stacked.demo_index[rises], rises)
            lasting = (last >= 0) & final[:, e]
            context = before[np.maximum(last, 0)]  # the state at the lasting step (row 0 where there is none)
            for j in preconditions:
                if j != e:
                    rules.append(("after", a, j))
                    applies.append(lasting)
                    broken.append(lasting & ~context[:, j])
        shape = (n_demos, len(rules))
        return cls(rules=tuple(rules),
                   applies=np.array(applies, dtype=bool).T.reshape(shape),
                   broken=np.array(broken, dtype=bool).T.reshape(shape),
                   effects=tuple(effects))


def undone_by_an_action(stacked: StackedDemos, before: np.ndarray, after: np.ndarray, j: int,
                         n_actions: int) -> bool:
    """Whether some action clears coordinate j (1 → 0) in at least half of its steps taken with j
    set: part of the task's dynamics (an ingredient undoes the stirring), unlike a rare drift of
    the physics (a kettle that cooled below the threshold once), which must not cost the
    coordinate its order rules."""
    known = stacked.has_next & before[:, j]
    for a in range(n_actions):
        steps = known & (stacked.actions == a)
        if steps.any() and np.mean(~after[steps, j]) >= 0.5:
            return True
    return False


def missed_goal(table: RuleTable) -> np.ndarray:
    """(D, R) bool: the goal rules each demonstration breaks, of those in the majority's goal
    (coordinates that more than half of the demonstrations end with); zero for every order rule."""
    ends_with = np.mean(~table.broken, axis=0)  # (R,): share of demonstrations keeping each rule
    in_goal = table.is_goal & (ends_with > 0.5)
    return table.broken & in_goal[None, :]


@dataclass(frozen=True)
class Explanation:
    """Demonstrations to exclude, most certain first, and the order rules that explain them.

    ``excluded``: indices into the rows given to :func:`explain`; ``rules``: the chosen
    rule columns; ``unexplained``: how many of ``excluded`` (the last ones) no chosen rule
    explains (their reasons stay empty).
    """

    excluded: tuple[int, ...]
    rules: tuple[int, ...]
    unexplained: int


def _mask(column: np.ndarray) -> int:
    """A boolean column as an int whose bit d is set where the column is."""
    return int.from_bytes(np.packbits(column, bitorder="little").tobytes(), "little")


def explain(applies: np.ndarray, broken: np.ndarray, k: int, max_rules: int = 6, beam: int = 16) -> Explanation:
    """The simplest explanation of excluding ``k`` of the rows: a set I of rules (columns),
    each kept by more rows than break it, whose breakers together number at most k, chosen
    to minimise ``|I| + UNEXPLAINED_COST · (k − #breakers)``, ties to the stronger rules (more
    rows keep them once the breakers are out: Σ log(1 + keepers)), then to lower indices.
    Exclusions no rule explains are filled by how strongly each row breaks a rule that the
    rest keep (``log((keepers + 1) / (other breakers + 1))``).

    A beam search (``beam`` sets kept per size, up to ``max_rules`` rules) over the rules
    broken by 1 … k rows; rows are bit masks, so a set's breakers are one ``or`` away.
    """
    n_rows, n_rules = broken.shape
    if not 0 <= k <= n_rows:
        raise ValueError(f"cannot exclude {k} of {n_rows} demonstrations")
    if k == 0:
        return Explanation((), (), 0)
    keeps = applies & ~broken
    breakers = [_mask(broken[:, r]) for r in range(n_rules)]
    keepers = [_mask(keeps[:, r]) for r in range(n_rules)]
    n_broken = broken.sum(axis=0)
    candidates = [r for r in range(n_rules) if 0 < n_broken[r] <= k and keeps[:, r].sum() > n_broken[r]]
    everyone = (1 << n_rows) - 1

    def cost(rules: tuple[int, ...], union: int) -> tuple[float, float, tuple[int, ...]]:
        trusted = everyone & ~union
        strength = sum(math.log1p((keepers[r] & trusted).bit_count()) for r in rules)
        return len(rules) + UNEXPLAINED_COST * (k - union.bit_count()), -strength, rules

    best = (UNEXPLAINED_COST * k, 0.0, ()), 0
    frontier: list[tuple[tuple[int, ...], int]] = [((), 0)]
    seen: set[tuple[int, ...]] = set()
    for _ in range(max_rules):
        grown = []
        for rules, union in frontier:
            for r in candidates:
                if r in rules:
                    continue
                bigger = tuple(sorted((*rules, r)))
                joined = union | breakers[r]
                if bigger in seen or joined.bit_count() > k:
                    continue
                seen.add(bigger)
                grown.append((cost(bigger, joined), bigger, joined))
        if not grown:
            break
        grown.sort(key=lambda item: item[0])
        if grown[0][0] < best[0]:
            best = grown[0][0], grown[0][2]
        frontier = [(rules, union) for _, rules, union in grown[:beam]]
    (_, _, rules), union = best
    explained = [d for d in range(n_rows) if union >> d & 1]
    # most certain first: rows breaking more of the chosen rules
    explained.sort(key=lambda d: (-int(broken[d, list(rules)].sum()), d))
    fill = _strongest_breakers(applies, broken, explained, k - len(explained))
    return Explanation(tuple(explained + fill), rules, len(fill))


def _strongest_breakers(applies: np.ndarray, broken: np.ndarray, excluded: list[int], count: int) -> list[int]:
    """``count`` rows not in ``excluded`` that break most strongly a rule the other trusted rows keep."""
    if count <= 0:
        return []
    trusted = np.ones(len(broken))
    trusted[excluded] = 0.0
    keeps = applies & ~broken
    # leave-one-out counts among the trusted: a row's own keep or break does not vouch for itself
    keepers = trusted @ keeps - trusted[:, None] * keeps
    others_breaking = trusted @ broken - trusted[:, None] * broken
    strength = np.where(broken, np.log((keepers + 1) / (others_breaking + 1)), 0.0).max(axis=1, initial=0.0)
    order = [d for d in np.lexsort((np.arange(len(broken)), -np.round(strength, 10))) if trusted[d] > 0]
    return [int(d) for d in order[:count]]


@dataclass(frozen=True)
class Detection:
    """What :func:`detect` decided: ``weights`` (D,) in [0, 1] summing to M, and per
    demonstration the rules (indices into the table) that explain its exclusion."""

    weights: np.ndarray
    reasons: tuple[tuple[int, ...], ...]


def detect(table: RuleTable, n_trusted: float | None) -> Detection:
    """Weights from the invariants of the majority (see the module docstring).

    ``n_trusted``: M in (0, D], or ``None`` to trust every demonstration that reaches the
    majority's goal. With M given, exactly ⌈D − M⌉ demonstrations get weight < 1: first
    those that miss the goal (most missing coordinates first), then those that
    :func:`explain` picks among the rest; the least certain of them takes the fractional
    part of M.
    """
    n_demos = len(table.broken)
    goal_broken = missed_goal(table)
    n_missing = goal_broken.sum(axis=1)
    missing_goal = np.flatnonzero(n_missing > 0)
    missing_goal = sorted(missing_goal.tolist(), key=lambda d: (-int(n_missing[d]), d))
    reasons: list[tuple[int, ...]] = [tuple(np.flatnonzero(goal_broken[d]).tolist()) for d in range(n_demos)]
    if n_trusted is None:
        weights = (n_missing == 0).astype(float)
        if not weights.any():  # nobody reaches the goal: trust the demonstrations that miss the least
            weights = (n_missing == n_missing.min()).astype(float)
        return Detection(weights, tuple(reasons[d] if weights[d] == 0 else () for d in range(n_demos)))
    to_exclude = math.ceil(n_demos - n_trusted - 1e-9)
    if len(missing_goal) >= to_exclude:
        excluded = missing_goal[:to_exclude]
    else:
        reached = np.flatnonzero(n_missing == 0)
        order = ~table.is_goal
        explanation = explain(table.applies[np.ix_(reached, order)], table.broken[np.ix_(reached, order)],
                              to_exclude - len(missing_goal))
        order_rules = np.flatnonzero(order)[list(explanation.rules)]
        excluded = list(missing_goal)
        for row in explanation.excluded:
            d = int(reached[row])
            excluded.append(d)
            reasons[d] = tuple(int(r) for r in order_rules if table.broken[d, r])
    weights = np.ones(n_demos)
    weights[excluded] = 0.0
    if excluded:
        weights[excluded[-1]] = to_exclude - (n_demos - n_trusted)  # the fractional part of M, if any
    kept = set(range(n_demos)) - set(excluded)
    return Detection(weights, tuple(() if d in kept else reasons[d] for d in range(n_demos)))
