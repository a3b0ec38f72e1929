"""The tea task meets the generic learners: demonstrations in, a policy and a plan out.

:mod:`learners` knows nothing of tea: it sees ``(states, actions)`` arrays with action
indices. This module converts :class:`tasks.Demonstration` objects, builds a learner by
name (``rmaxent``, ``maxent``, ``bc``) on task-precedence-graph features, and plans from
the empty cup through the symbolic model :func:`tasks.transition`.
"""

from __future__ import annotations

from typing import Any, Callable, Mapping, Sequence

import numpy as np

import learners
from tasks import ACTIONS, BITS, EMPTY_CUP, Demonstration, State, is_correct, is_terminal, transition

LEARNERS: tuple[str, ...] = ("rmaxent", "maxent", "bc")
SOLVERS: tuple[str, ...] = learners.rmaxent.SOLVERS
# An upper bound on a sensible plan: every action once, stirs in between, a few spare.
MAX_PLAN_STEPS = 3 * len(ACTIONS)
# A demonstration whose weight is below this is distrusted (reported, flagged); above it, trusted.
TRUST_THRESHOLD = 0.5


def distrusted(weights: Mapping[str, float]) -> list[str]:
    """The ids whose weight is below :data:`TRUST_THRESHOLD`, in the order given."""
    return [demo_id for demo_id, weight in weights.items() if weight < TRUST_THRESHOLD]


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
# Every feature family the studies use, by name: (n_actions, seed) -> a fresh feature map.
# "onehot" (state ⊗ one-hot action) and "rbf" (Gaussian bumps + state, ⊗ one-hot action) are
# the classic-control study's (teabot.experiments.classic.study).
FEATURE_MAPS: dict[str, Callable[..., Any]] = {
    "precedence": lambda n_actions, seed=0: learners.PrecedenceFeatures(n_actions),
    "tpg": lambda n_actions, seed=0: learners.TPGFeatures(n_actions),
    "onehot": lambda n_actions, seed=0: learners.StateActionFeatures(n_actions),
    "rbf": lambda n_actions, seed=0: _rbf_features(n_actions, seed),
}


def _rbf_features(n_actions: int, seed: int) -> Any:
    from learners.basis import RBFFeatures

    return RBFFeatures(n_actions, seed=seed)


def make_features(kind: str) -> Any:
    """A fresh feature map of the given family (see :data:`FEATURES`)."""
    if kind not in FEATURES:
        raise ValueError(f"unknown feature family {kind!r}; known: {', '.join(FEATURES)}")
    return FEATURE_MAPS[kind](len(ACTIONS))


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
    if name != "bc":
        options.setdefault("skip_idle_steps", features == "precedence")
        options.setdefault("model_termination", features == "precedence")
    if name == "rmaxent":
        options["solver"] = solver
        # the default detects by the invariants of the majority; the paper's set-up by Fig. 2's likelihood
        options.setdefault("detector", "invariants" if features == "precedence" else "likelihood")
    return build_learner(name, len(ACTIONS), lambda: make_features(features), n_trusted=n_trusted, seed=seed,
                         **options)


def build_learner(name: str, n_actions: int, features: Callable[[], Any], n_trusted: float | str, seed: int,
                  **options: Any) -> Any:
    """The estimator called ``name`` (of :data:`LEARNERS`) for any task: ``features()`` makes the
    feature map of the log-linear ones, ``options`` go to the estimator's constructor. Shared by
    :func:`make_learner` (tea) and the classic-control study."""
    if name == "bc":
        return learners.BehaviorCloning(n_actions, random_state=seed, **options)
    if name == "maxent":
        return learners.MaxEnt(features(), **options)
    if name == "rmaxent":
        return learners.RMaxEnt(features(), n_trusted=n_trusted, random_state=seed, **options)
    raise ValueError(f"unknown learner {name!r}; known: {', '.join(LEARNERS)}")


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
