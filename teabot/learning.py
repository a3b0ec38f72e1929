"""The tea task meets the generic learners: demonstrations in, a policy and a plan out.

:mod:`learners` knows nothing of tea: it sees ``(states, actions)`` arrays with action
indices. This module converts :class:`tasks.Demonstration` objects, builds a learner by
name (``rmaxent``, ``maxent``, ``bc``) on task-precedence-graph features, and plans from
the empty cup through the symbolic model :func:`tasks.transition`.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

import learners
from tasks import ACTIONS, BITS, EMPTY_CUP, Demonstration, State, is_correct, is_terminal, transition

LEARNERS: tuple[str, ...] = ("rmaxent", "maxent", "bc")
SOLVERS: tuple[str, ...] = learners.rmaxent.SOLVERS
# A demonstration whose weight is below this is reported as distrusted (flagged).
FLAG_BELOW = 0.5
# An upper bound on a sensible plan: every action once, stirs in between, a few spare.
MAX_PLAN_STEPS = 3 * len(ACTIONS)


def demo_arrays(demos: Sequence[Demonstration]) -> list[tuple[np.ndarray, np.ndarray]]:
    """Each demonstration as the learners' ``(states (T + 1, 6), action indices (T,))``:
    the states before each action and the final state (which shows what the last action did)."""
    arrays = []
    for demo in demos:
        states, actions = demo.arrays()
        arrays.append((np.vstack([states, np.asarray(demo.final_state, dtype=states.dtype)]), actions))
    return arrays


# Feature families of the log-linear learners:
# "precedence" — action-generic features of the trusted demonstrations' strict precedence
#   graph, learned from the steps that change the state (hesitations are noise, not errors)
#   and from where each demonstration stops (leaving an ingredient out shows only there);
# "tpg" — the paper's per-action TPG features, every step counted (the faithful set-up).
FEATURES: tuple[str, ...] = ("precedence", "tpg")


def make_features(kind: str) -> Any:
    """A fresh feature map of the given family (see :data:`FEATURES`)."""
    if kind == "precedence":
        return learners.PrecedenceFeatures(len(ACTIONS))
    if kind == "tpg":
        return learners.TPGFeatures(len(ACTIONS))
    raise ValueError(f"unknown feature family {kind!r}; known: {', '.join(FEATURES)}")


def make_learner(name: str, n_trusted: float | str = "auto", solver: str = "fast", seed: int = 0,
                 features: str = "precedence", **options: Any) -> Any:
    """A fresh, unfitted learner: ``rmaxent`` (trusting ``n_trusted``), ``maxent`` or ``bc``.

    The log-linear learners use the ``features`` family (:data:`FEATURES`; ``precedence``
    also skips the steps that leave the state unchanged and models termination);
    ``options`` go to the estimator's constructor. Raises ``ValueError`` for an unknown
    name, solver or family.
    """
    if name not in LEARNERS:
        raise ValueError(f"unknown learner {name!r}; known: {', '.join(LEARNERS)}")
    if solver not in SOLVERS:
        raise ValueError(f"unknown solver {solver!r}; known: {', '.join(SOLVERS)}")
    if name == "bc":
        return learners.BehaviorCloning(len(ACTIONS), random_state=seed, **options)
    feature_map = make_features(features)
    options.setdefault("skip_idle_steps", features == "precedence")
    options.setdefault("model_termination", features == "precedence")
    if name == "maxent":
        return learners.MaxEnt(feature_map, **options)
    # the default detects by the invariants of the majority; the paper's set-up by Fig. 2's likelihood
    options.setdefault("detector", "invariants" if features == "precedence" else "likelihood")
    return learners.RMaxEnt(feature_map, n_trusted=n_trusted, solver=solver, random_state=seed, **options)


def describe_rule(rule: tuple[str, int, int]) -> str:
    """A broken rule of :mod:`learners.invariants` in the task's words: ``ends without cup_milk``,
    ``add_water before water_hot`` (the action's effect came about while the bit was 0)."""
    kind, action, bit = rule
    if kind == "end":
        return f"ends without {BITS[bit]}"
    return f"{ACTIONS[action]} before {BITS[bit]}"


def flag_reasons(learner: Any) -> list[list[str]]:
    """Per demonstration, why the learner distrusts it (empty when trusted, or when the learner gives no reasons)."""
    reasons = getattr(learner, "reasons_", None)
    if reasons is None:
        return [[] for _ in learner.weights_]
    return [[describe_rule(learner.rules_[r]) for r in rules] for rules in reasons]


def fit_learner(learner: Any, demos: Sequence[Demonstration]) -> Any:
    """``learner.fit`` on the demonstrations' arrays (the labels are never looked at)."""
    return learner.fit(demo_arrays(demos))


def plan_tea(policy: Any, start: Sequence[int] = EMPTY_CUP) -> list[str]:
    """The policy's plan from ``start`` through the symbolic model, as action names."""
    indices = learners.plan(policy, tuple(start), lambda s, a: transition(s, ACTIONS[a]), is_terminal,
                            MAX_PLAN_STEPS)
    return [ACTIONS[a] for a in indices]


def plan_makes_tea(plan: Sequence[str], start: Sequence[int] = EMPTY_CUP) -> bool:
    """Whether executing ``plan`` symbolically from ``start`` makes correct tea (:func:`tasks.is_correct`)."""
    states: list[State] = [tuple(start)]  # type: ignore[list-item]
    for action in plan:
        states.append(transition(states[-1], action))
    return is_correct(states[:-1], plan, states[-1])
