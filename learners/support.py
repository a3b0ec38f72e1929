"""Detection by support: a mistake made alike by many, or made differently by each.

Two readings of the same demonstrations, both with M (the number to trust) given:

* **Alike** — the invariants of the majority (:func:`learners.invariants.detect`): the goal the
  majority reaches, then the fewest order rules whose breakers are exactly the D − M to exclude.
* **Each its own** — by support (:mod:`learners.order_rules`): score each demonstration by how
  surprising its steps are under the *other* trusted ones (leave-one-out, so a mistake cannot
  vouch for itself),

      S_d(T) = max( max_r [d breaks r] · s_dr ,  Σ_{goal rules r} [d breaks r] · s_dr ),
      s_dr = −log p_{−d}(r | T)    (+ 0.01 Σ_r s_dr to break ties),

  the worst rule and not the sum, since a correct demonstration in a rare legal order breaks
  many habits, each a little; but the goal rules summed, since a demonstration that stops early
  leaves several steps undone that other wrong ones may leave undone too. Two searches for the
  M to trust: backward elimination (drop the most surprising, re-estimate on the rest, until M
  remain) and re-fitting (trust the M least surprising, re-estimate, a few rounds). Each runs
  twice: by S_d, and by the *departure*

      S'_d(T) = S_d(T) + 0.1 Σ_r s_dr,

  which also counts how far d strays from the others' orders in every rule, a little each: a
  step taken far from where the others take it breaks the order with each step it passes, none
  of them a rule that all the others keep. A fifth search scores *against everyone* once (the M
  least surprising by S_d(all), nothing re-estimated): re-estimating on fewer lets a habit that
  several correct demonstrations share look, once one of them is out, like each one's own
  mistake, and the searches then exclude them one after the other. Only the candidates change;
  J below still chooses.

Which one. With M known, what ``auto`` (below) would flag weighs in when it flags at most
D − M: several recordings that each forget a step nobody else forgets vouch for each other under
leave-one-out, and J alone then keeps them. A shared mistake's explanation that trusts one of
them is the explanation of something else, so it never holds. Then *alike* when its explanation is
exact and short — every excluded demonstration breaks one of its rules, nobody else breaks any,
they number at most min(4, max(1, ⌊(D − M)/3⌋)) — and leaves a clean rest: at most
max(1, ⌊(D − M)/6⌋) trusted demonstrations that break a rule all the other trusted keep (*lone
breakers*). A few rules singling out exactly the D − M, and a clean rest, is what a shared
mistake looks like; a habit with D − M breakers leaves the real mistakes in. Up to
max(2, ⌊(D − M)/8⌋) lone breakers, *alike* still holds unless an each-its-own reading explains
every exclusion (each excluded demonstration breaks a rule all its trusted keep) and leaves fewer
lone breakers. Otherwise the trusted set least surprising to itself, J(T) = Σ_{d ∈ T} S_d(T),
among *alike*, the five searches and, when ``auto`` flags any, *goals first* (those flagged
excluded, then backward elimination), each flagged demonstration a set trusts adding
:data:`FLAG_COST` = log((1 − ``AUTO_RARE``)/``AUTO_RARE``) to its J: a preference, not a veto,
since a correct demonstration that leaves out a step most others take is flagged too (where the
mistakes are of order only, often most of the flagged).

**Without M** (``n_trusted=None``) nothing is forced. A demonstration is *flagged* (weight 0)
when it ends without a coordinate that at least 1 − ``AUTO_RARE`` of the trusted others end
with (re-estimated as flags fall); it is *unsure* (listed, weight ½) when it breaks a rule every
other trusted demonstration keeps, or ends without a coordinate that a majority but fewer reach:
on the symbols alone an order only it takes is a habit as often as a mistake, and a step that a
minority leaves out alike may be optional.

Nothing here knows what a coordinate or an action means.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from learners.demos import StackedDemos
from learners.invariants import Detection, RuleTable, detect, missed_goal
from learners.order_rules import OrderRules

# Ties in S_d are broken by the summed surprise, scaled by this; the departure S'_d weighs it so.
TIE_BREAK = 1e-2
DEPARTURE_WEIGHT = 0.1
# A shared mistake's explanation: at most this many rules, each explaining this many exclusions,
# leaving at most this many lone breakers among the trusted, or one per this many exclusions.
MAX_SHARED_RULES = 4
EXCLUSIONS_PER_RULE = 3
MAX_LONE_BREAKERS = 2
EXCLUSIONS_PER_LONE_BREAKER = 8
# ... and alike holds outright up to this many lone breakers, or one per this many exclusions.
CLEAN_LONE_BREAKERS = 1
EXCLUSIONS_PER_CLEAN_LONE_BREAKER = 6
# A rule speaks of a lone breaker only where it applies to at least this many others.
MIN_OTHERS = 3
# Without M: flag a demonstration that misses a coordinate that all but this share of the others
# reach; the unsure keep this weight (not flagged, a trust threshold of 0.5 being "below 0.5").
AUTO_RARE = 0.2
UNSURE_WEIGHT = 0.5
# With M known, trusting a demonstration ``auto`` flags adds this to J: the log-odds, at auto's own
# threshold, that a demonstration missing what all but AUTO_RARE of the others reach is wrong.
FLAG_COST = math.log((1.0 - AUTO_RARE) / AUTO_RARE)


@dataclass(frozen=True)
class SupportDetection:
    """``detection`` (weights Σ = M and reasons, indices into ``table``'s rules), ``scores`` (D,)
    S_d under the trusted set (larger: more suspect), ``unsure`` (indices of the demonstrations
    kept but listed apart), ``reading`` (``"alike"``, ``"auto"``, ``"goals first"`` or a name of
    :data:`SEARCHES`), ``table`` (the :class:`RuleTable` read)."""

    detection: Detection
    scores: np.ndarray
    unsure: tuple[int, ...]
    reading: str
    table: RuleTable


def goal_rules(rules: OrderRules) -> np.ndarray:
    """(R,) bool: which rules are goal rules ("j set at the end")."""
    return np.array([rule[0] == "end" for rule in rules.rules], dtype=bool)


def support_scores(rules: OrderRules, trusted: np.ndarray, sum_weight: float = TIE_BREAK) -> np.ndarray:
    """(D,): S_d(T) above, every demonstration scored against the trusted others; with
    ``sum_weight`` = :data:`DEPARTURE_WEIGHT` the departure S'_d(T)."""
    surprise = rules.surprise(trusted.astype(float))
    worst = surprise.max(axis=1, initial=0.0)
    goal_sum = (surprise * goal_rules(rules)).sum(axis=1)
    return np.maximum(worst, goal_sum) + sum_weight * surprise.sum(axis=1)


def departure_scores(rules: OrderRules, trusted: np.ndarray) -> np.ndarray:
    """(D,): the departure S'_d(T) above."""
    return support_scores(rules, trusted, DEPARTURE_WEIGHT)


Scorer = Callable[[OrderRules, np.ndarray], np.ndarray]


def self_surprise(rules: OrderRules, trusted: np.ndarray) -> float:
    """J(T) = Σ_{d ∈ T} S_d(T): how surprising the trusted set is to itself."""
    return float(support_scores(rules, trusted)[trusted].sum())


def eliminate(rules: OrderRules, n_keep: int, trusted: np.ndarray | None = None,
              score: Scorer = support_scores) -> np.ndarray:
    """(D,) bool: ``n_keep`` trusted after backward elimination from ``trusted`` (default everyone):
    the most surprising by ``score`` out, one at a time, re-estimating in between; ties: the
    lower index goes."""
    trusted = np.ones(len(rules.applies), dtype=bool) if trusted is None else trusted.copy()
    while trusted.sum() > n_keep:
        scores = score(rules, trusted)
        candidates = np.flatnonzero(trusted)
        trusted[candidates[np.argmax(scores[candidates])]] = False
    return trusted


def refit(rules: OrderRules, n_keep: int, rounds: int = 4, score: Scorer = support_scores) -> np.ndarray:
    """(D,) bool: from everyone, the ``n_keep`` least surprising by ``score`` under the trusted,
    re-estimated ``rounds`` times or until the set stays (ties: the lower index stays)."""
    trusted = np.ones(len(rules.applies), dtype=bool)
    for _ in range(rounds):
        scores = score(rules, trusted)
        new = np.zeros(len(trusted), dtype=bool)
        new[np.lexsort((np.arange(len(scores)), scores))[:n_keep]] = True
        if np.array_equal(new, trusted):
            break
        trusted = new
    return trusted


# The searches of the "each its own" reading, by name: (rules, n_keep) -> (D,) bool trusted.
SEARCHES: dict[str, Callable[[OrderRules, int], np.ndarray]] = {
    "eliminate": eliminate,
    "refit": refit,
    "eliminate by departure": lambda rules, n_keep: eliminate(rules, n_keep, score=departure_scores),
    "refit by departure": lambda rules, n_keep: refit(rules, n_keep, score=departure_scores),
    "against everyone": lambda rules, n_keep: refit(rules, n_keep, rounds=1),
}


def lone_breakers(rules: OrderRules, trusted: np.ndarray) -> np.ndarray:
    """(D,) bool: the trusted demonstrations that break a rule every other trusted one keeps
    (where it applies to at least :data:`MIN_OTHERS` others)."""
    broken, applies = rules.broken & trusted[:, None], rules.applies & trusted[:, None]
    alone = broken & (broken.sum(axis=0) - broken == 0) & (applies.sum(axis=0) - applies >= MIN_OTHERS)
    return alone.any(axis=1)


def explains_every_exclusion(rules: OrderRules, trusted: np.ndarray) -> bool:
    """Whether every demonstration left out of ``trusted`` breaks a rule that all of ``trusted``
    keep (where it applies to at least :data:`MIN_OTHERS` of them)."""
    held = trusted[:, None]
    kept = ~(rules.broken & held).any(axis=0) & ((rules.applies & held).sum(axis=0) >= MIN_OTHERS)
    return bool(np.all((rules.broken[~trusted] & kept).any(axis=1)))


def shared_mistake_rest(table: RuleTable, rules: OrderRules, detection: Detection) -> int | None:
    """The lone breakers the invariants' explanation leaves among the trusted when it is exact and
    short (see the module docstring), ``None`` when it is not."""
    excluded = np.flatnonzero(detection.weights < 1.0)
    if not len(excluded) or not all(detection.reasons[d] for d in excluded):
        return None
    used = sorted({r for d in excluded for r in detection.reasons[d]})
    order_rules = [r for r in used if not table.is_goal[r]]  # the majority's goal is no explanation to count
    if len(order_rules) > min(MAX_SHARED_RULES, max(1, len(excluded) // EXCLUSIONS_PER_RULE)):
        return None
    if set(np.flatnonzero(table.broken[:, used].any(axis=1)).tolist()) != set(excluded.tolist()):
        return None
    return int(lone_breakers(rules, detection.weights >= 1.0).sum())


def _reasons(table: RuleTable, trusted: np.ndarray) -> tuple[tuple[int, ...], ...]:
    """Per demonstration not in ``trusted``, the table's rules it breaks that every trusted one keeps."""
    kept = ~(table.broken & trusted[:, None]).any(axis=0)
    return tuple(() if trusted[d] else tuple(np.flatnonzero(table.broken[d] & kept).tolist())
                 for d in range(len(trusted)))


def _auto_flags(rules: OrderRules) -> tuple[np.ndarray, np.ndarray]:
    """``(flagged, trusted)`` of the ``auto`` reading: who ends without what all but
    :data:`AUTO_RARE` of the trusted others reach (re-estimated as flags fall), and the rest."""
    trusted = np.ones(len(rules.applies), dtype=bool)
    is_goal, bar = goal_rules(rules), -math.log(AUTO_RARE)
    for _ in range(len(trusted)):
        surprise = rules.surprise(trusted.astype(float))
        flagged = (surprise * is_goal).max(axis=1, initial=0.0) >= bar
        if np.array_equal(~flagged, trusted):
            break
        trusted = ~flagged
    if not trusted.any():  # nobody reaches what the others do: nothing to say
        trusted[:] = True
    return ~trusted, trusted


def detect_without_m(table: RuleTable, rules: OrderRules) -> SupportDetection:
    """The ``auto`` reading (see the module docstring): weight 0 for the flagged, ``UNSURE_WEIGHT``
    for the unsure, 1 for the rest."""
    _, trusted = _auto_flags(rules)
    misses_majority = missed_goal(table).any(axis=1)
    unsure = trusted & (lone_breakers(rules, trusted) | misses_majority)
    weights = np.where(unsure, UNSURE_WEIGHT, trusted.astype(float))
    detection = Detection(weights, _reasons(table, trusted & ~unsure))
    return SupportDetection(detection, support_scores(rules, trusted), tuple(np.flatnonzero(unsure).tolist()), "auto",
                            table)


def _shared_mistake(table: RuleTable, rules: OrderRules, alike: Detection, flagged: np.ndarray,
                    n_keep: int) -> tuple[str, np.ndarray] | None:
    """The reading when a shared mistake holds, and its trusted (see the module docstring):
    *alike*, or the least J(T) of the searches that explain every exclusion and leave fewer lone
    breakers when *alike* leaves more than a clean rest; ``None`` when no shared mistake holds."""
    trusted_alike = alike.weights >= 1.0
    to_exclude = len(trusted_alike) - n_keep
    rest = None if (flagged & trusted_alike).any() else shared_mistake_rest(table, rules, alike)
    if rest is None or rest > max(MAX_LONE_BREAKERS, to_exclude // EXCLUSIONS_PER_LONE_BREAKER):
        return None
    if rest <= max(CLEAN_LONE_BREAKERS, to_exclude // EXCLUSIONS_PER_CLEAN_LONE_BREAKER):
        return "alike", trusted_alike
    cleaner = {name: t for name, t in ((name, search(rules, n_keep)) for name, search in SEARCHES.items())
               if explains_every_exclusion(rules, t) and lone_breakers(rules, t).sum() < rest}
    if not cleaner:
        return "alike", trusted_alike
    reading = min(cleaner, key=lambda name: self_surprise(rules, cleaner[name]))  # ties: the earlier
    return reading, cleaner[reading]


def _each_its_own(rules: OrderRules, trusted_alike: np.ndarray, flagged: np.ndarray, n_keep: int) -> tuple[str, np.ndarray]:
    """The reading chosen when no shared mistake holds, and its trusted (see the module docstring):
    the least J(T) + :data:`FLAG_COST` · |T ∩ flagged| (ties: the earlier)."""
    readings = {"alike": trusted_alike, **{name: search(rules, n_keep) for name, search in SEARCHES.items()}}
    if flagged.any():
        readings["goals first"] = eliminate(rules, n_keep, ~flagged)

    def cost(name: str) -> float:
        return self_surprise(rules, readings[name]) + FLAG_COST * int((readings[name] & flagged).sum())

    reading = min(readings, key=cost)
    return reading, readings[reading]


def detect_by_support(stacked: StackedDemos, n_actions: int, n_trusted: float | None) -> SupportDetection:
    """Weights (Σ = M; one fractional where M is), reasons, scores and the unsure (see the module
    docstring); ``n_trusted=None`` for the ``auto`` reading."""
    table = RuleTable.from_stacked(stacked, n_actions)
    rules = OrderRules.from_stacked(stacked, n_actions)
    if n_trusted is None:
        return detect_without_m(table, rules)
    n_demos = stacked.n_demos
    to_exclude = math.ceil(n_demos - n_trusted - 1e-9)
    n_keep = n_demos - to_exclude
    alike = detect(table, n_trusted)
    flagged, _ = _auto_flags(rules)
    if not 0 < flagged.sum() <= to_exclude:
        flagged[:] = False  # too many to leave out: auto's flags say nothing here
    reading, trusted = (_shared_mistake(table, rules, alike, flagged, n_keep)
                        or _each_its_own(rules, alike.weights >= 1.0, flagged, n_keep))
    scores = support_scores(rules, trusted)
    if reading == "alike":
        return SupportDetection(alike, scores, (), reading, table)
    weights = trusted.astype(float)
    excluded = np.flatnonzero(~trusted)
    if len(excluded):  # the least suspect of the excluded takes the fractional part of M, if any
        weights[excluded[np.argmin(scores[excluded])]] = to_exclude - (n_demos - n_trusted)
    return SupportDetection(Detection(weights, _reasons(table, trusted)), scores, (), reading, table)
