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
from teabot.learner_names import FEATURES, LEARNERS, TAKES_M  # the one registry of names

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
    """A fresh, unfitted learner: a name of :data:`LEARNERS` (``n_trusted`` goes to those of
    :data:`TAKES_M`), or a plug-in ``"module:callable"`` (:func:`load_plugin`).

    The log-linear learners use the ``features`` family (:data:`FEATURES`; ``precedence``
    also skips the steps that leave the state unchanged and models termination);
    ``options`` go to the estimator's constructor. Raises ``ValueError`` for an unknown
    name, solver or family, or a plug-in that does not load.
    """
    if is_plugin(name):
        return load_plugin(name)(n_actions=len(ACTIONS), n_trusted=n_trusted, seed=seed)
    if name not in LEARNERS:
        raise ValueError(f"unknown learner {name!r}; known: {', '.join(LEARNERS)}, or module:callable")
    if solver not in SOLVERS:
        raise ValueError(f"unknown solver {solver!r}; known: {', '.join(SOLVERS)}")
    if name != "bc":
        options.setdefault("skip_idle_steps", features == "precedence")
        options.setdefault("model_termination", features == "precedence")
    if name == "rmaxent":
        options["solver"] = solver
        # the default detects by support (a mistake made alike or each its own); the paper's set-up by Fig. 2's likelihood
        options.setdefault("detector", "support" if features == "precedence" else "likelihood")
    return build_learner(name, len(ACTIONS), lambda: make_features(features), n_trusted=n_trusted, seed=seed,
                         **options)


def build_learner(name: str, n_actions: int, features: Callable[[], Any], n_trusted: float | str, seed: int,
                  **options: Any) -> Any:
    """The estimator called ``name`` (of :data:`LEARNERS`) for any task: ``features()`` makes the
    feature map of the log-linear ones, ``options`` go to the estimator's constructor. Shared by
    :func:`make_learner` (tea) and the classic-control study."""
    constructors: dict[str, Callable[[], Any]] = {
        "bc": lambda: learners.BehaviorCloning(n_actions, random_state=seed, **options),
        "maxent": lambda: learners.MaxEnt(features(), **options),
        "rmaxent": lambda: learners.RMaxEnt(features(), n_trusted=n_trusted, random_state=seed, **options),
        "ileed": lambda: learners.ILEED(features(), random_state=seed, **options),
        "em": lambda: learners.ExpertAdversaryEM(features(), n_trusted=n_trusted, random_state=seed, **options),
        "segments": lambda: learners.SegmentFilter(features(), random_state=seed, **options),
        "itlm": lambda: learners.TrimmedBC(features(), n_trusted=n_trusted, random_state=seed, **options),
    }
    if name not in constructors:
        raise ValueError(f"unknown learner {name!r}; known: {', '.join(LEARNERS)}")
    return constructors[name]()


def is_plugin(name: str) -> bool:
    """Whether a learner name is a plug-in, ``module:callable``."""
    return ":" in name


def load_plugin(spec: str) -> Callable[..., Any]:
    """The factory of a plug-in learner ``"module:callable"``, checked: it is called as
    ``factory(n_actions=..., n_trusted=..., seed=...)`` and must return an unfitted estimator with
    ``fit`` and ``predict_proba`` (see ``docs/learners.md``). ``ValueError`` saying what is wrong."""
    import importlib

    module_name, _, attribute = spec.partition(":")
    if not module_name or not attribute:
        raise ValueError(f"a plug-in learner is module:callable, got {spec!r}")
    try:
        module = importlib.import_module(module_name)
    except Exception as exc:  # an import error of any kind is the user's module: say which and why
        raise ValueError(f"learner {spec!r}: cannot import {module_name!r} ({type(exc).__name__}: {exc})") from None
    factory = getattr(module, attribute, None)
    if not callable(factory):
        raise ValueError(f"learner {spec!r}: {module_name} has no callable {attribute!r}")

    def checked(**arguments: Any) -> Any:
        try:
            learner = factory(**arguments)
        except Exception as exc:  # the user's factory: its failure is their input's, said in one line
            raise ValueError(f"learner {spec!r}: {attribute}({', '.join(f'{k}=...' for k in arguments)}) raised "
                             f"{type(exc).__name__}: {exc}") from None
        missing = [m for m in ("fit", "predict_proba") if not callable(getattr(learner, m, None))]
        if missing:
            raise ValueError(f"learner {spec!r} returned {type(learner).__name__}, which has no "
                             f"{' and no '.join(missing)}")
        return learner

    return checked


def describe_rule(rule: tuple[str, int, int], actions: Sequence[str] = ACTIONS,
                  coordinates: Sequence[str] = BITS) -> str:
    """A broken rule of :mod:`learners.invariants` in the task's words: ``ends without cup_milk``,
    ``add_water before water_hot`` (the action's effect came about while the coordinate was 0).
    ``actions`` and ``coordinates`` name them (the tea task's by default; a recorded procedure's
    steps name both)."""
    kind, action, coordinate = rule
    if kind == "end":
        return f"ends without {coordinates[coordinate]}"
    return f"{actions[action]} before {coordinates[coordinate]}"


def flag_reasons(learner: Any) -> list[list[str]]:
    """Per demonstration, why the learner distrusts it (empty when trusted, or when the learner gives no reasons)."""
    reasons = getattr(learner, "reasons_", None)
    if reasons is None:
        return [[] for _ in learner.weights_]
    return [[describe_rule(learner.rules_[r]) for r in rules] for rules in reasons]


def tea_task_graph(demos: Sequence[Demonstration], weights: Sequence[float]) -> tuple[Any, dict[str, list]]:
    """The task graph the trusted demonstrations agree on and, per distrusted one (by id), the edges
    it breaks (:func:`teabot.task_graph.trusted_task_graph`)."""
    from teabot.task_graph import trusted_task_graph

    return trusted_task_graph(demo_arrays(demos), list(weights), len(ACTIONS), TRUST_THRESHOLD, [d.id for d in demos])


def fit_learner(learner: Any, demos: Sequence[Demonstration]) -> Any:
    """``learner.fit`` on the demonstrations' arrays (the labels are never looked at), with the
    participants as ``groups`` where the learner's ``fit`` takes them (ILEED models each one);
    returns the learner, its ``fit_seconds_`` set when it does not time itself."""
    import inspect
    import time

    arrays = demo_arrays(demos)
    started = time.perf_counter()
    if "groups" in inspect.signature(learner.fit).parameters:
        learner.fit(arrays, groups=[demo.participant for demo in demos])
    else:
        learner.fit(arrays)
    if not hasattr(learner, "fit_seconds_"):  # a plug-in that does not time itself
        learner.fit_seconds_ = time.perf_counter() - started
    return learner


class Greedy:
    """``predict`` for a policy that offers only ``predict_proba`` (a plug-in): the most likely
    action, ties to the lowest index, as :class:`learners.policy.PolicyMixin` does."""

    def __init__(self, policy: Any) -> None:
        self.policy = policy

    def predict(self, states: np.ndarray) -> np.ndarray:
        return np.argmax(self.policy.predict_proba(states), axis=1)


def greedy(policy: Any) -> Any:
    """``policy`` itself where it has ``predict``, else a :class:`Greedy` over its ``predict_proba``."""
    return policy if callable(getattr(policy, "predict", None)) else Greedy(policy)


def plan_tea(policy: Any, start: Sequence[int] = EMPTY_CUP) -> list[str]:
    """The policy's plan from ``start`` through the symbolic model, as action names."""
    indices = learners.plan(greedy(policy), tuple(start), lambda s, a: transition(s, ACTIONS[a]), is_terminal,
                            MAX_PLAN_STEPS)
    return [ACTIONS[a] for a in indices]


def plan_makes_tea(plan: Sequence[str], start: Sequence[int] = EMPTY_CUP) -> bool:
    """Whether executing ``plan`` symbolically from ``start`` makes correct tea (:func:`tasks.is_correct`)."""
    states: list[State] = [tuple(start)]  # type: ignore[list-item]
    for action in plan:
        states.append(transition(states[-1], action))
    return is_correct(states[:-1], plan, states[-1])
