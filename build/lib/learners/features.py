"""Feature maps f(s, a) for log-linear policies π(a|s) ∝ exp(λ · f(s, a)).

Protocol (shared with :mod:`learners.basis`): ``fit(demos, weights=None) -> self``,
``transform(states) -> (N, n_actions, K)``, attribute ``n_actions``; after ``fit``,
``n_features_`` (K) and ``n_state_dims_`` (d).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from learners.demos import Demo, StackedDemos, check_demo_weights, check_states, stack_demos
from learners.tpg import PrecedenceGraph, build_precedence_graph


class StateActionFeatures:
    """The state crossed with a one-hot action, plus a per-action bias:

        f(s, a) = e_a ⊗ [s, 1]        (K = n_actions · (d + 1)),

    so each action's logit is an affine function of the state: the features of
    multinomial logistic regression.
    """

    def __init__(self, n_actions: int) -> None:
        if n_actions < 1:
            raise ValueError(f"n_actions must be >= 1, got {n_actions}")
        self.n_actions = n_actions

    def fit(self, demos: Sequence[Demo], weights: np.ndarray | None = None) -> "StateActionFeatures":
        stacked = stack_demos(demos, self.n_actions)
        check_demo_weights(weights, stacked.n_demos)
        self.n_state_dims_ = stacked.n_state_dims
        self.n_features_ = self.n_actions * (self.n_state_dims_ + 1)
        return self

    def transform(self, states: np.ndarray) -> np.ndarray:
        s = check_states(states, self.n_state_dims_)
        block = np.hstack([s, np.ones((len(s), 1))])  # (N, d + 1)
        width = block.shape[1]
        out = np.zeros((len(s), self.n_actions, self.n_features_))
        for a in range(self.n_actions):
            out[:, a, a * width:(a + 1) * width] = block
        return out


class _GraphFeatureMap:
    """What both precedence-graph maps share: their options and ``fit`` via ``fit_stacked``.

    ``min_support`` and ``min_effect_rate`` are the thresholds of :mod:`learners.tpg`.
    """

    def __init__(self, n_actions: int, min_support: float, min_effect_rate: float) -> None:
        if n_actions < 1:
            raise ValueError(f"n_actions must be >= 1, got {n_actions}")
        if not 0 < min_support <= 1:
            raise ValueError(f"min_support must be in (0, 1], got {min_support}")
        if not 0 < min_effect_rate <= 1:
            raise ValueError(f"min_effect_rate must be in (0, 1], got {min_effect_rate}")
        self.n_actions = n_actions
        self.min_support = min_support
        self.min_effect_rate = min_effect_rate

    def fit(self, demos: Sequence[Demo], weights: np.ndarray | None = None) -> "_GraphFeatureMap":
        return self.fit_stacked(stack_demos(demos, self.n_actions), weights)

    def fit_stacked(self, stacked: StackedDemos, weights: np.ndarray | None = None) -> "_GraphFeatureMap":
        raise NotImplementedError  # pragma: no cover - each map builds its own graph


class TPGFeatures(_GraphFeatureMap):
    """Spatio-temporal features supported by a task precedence graph (paper, VI-2).

    The graph (:mod:`learners.tpg`) gives each action ``a`` an effect coordinate, its
    predecessors ``P(a)`` ("a happens after b") and successors ``S(a)`` ("a happens
    before c"). Action ``a``'s features, all zero for the other actions, are products of
    state bits ``s_j ∈ {0, 1}``:

    * ``1`` — a per-action bias (the demonstrators' habits);
    * ``s_effect(x)`` for ``x`` in ``{a} ∪ P(a) ∪ S(a)`` — "a is already done",
      "b is done when a happens", "c is done before a" (a precedence violated);
    * ``Π_{b ∈ P(a)} s_effect(b)`` when ``|P(a)| ≥ 2`` — "all of a's predecessors are done".

    Built from weighted demonstrations (``fit(demos, weights)``), so R-MaxEnt can rebuild
    the graph from the demonstrations it trusts. Meant for binary state vectors.
    """

    def __init__(self, n_actions: int, min_support: float = 0.5, min_effect_rate: float = 0.5) -> None:
        super().__init__(n_actions, min_support, min_effect_rate)

    def fit_stacked(self, stacked: StackedDemos, weights: np.ndarray | None = None) -> "TPGFeatures":
        """``fit`` on demonstrations already checked and stacked (:func:`learners.demos.stack_demos`)."""
        w = check_demo_weights(weights, stacked.n_demos)
        self.n_state_dims_ = stacked.n_state_dims
        self.graph_: PrecedenceGraph = build_precedence_graph(
            stacked, self.n_actions, w, self.min_support, self.min_effect_rate)
        self.terms_: list[tuple[int, tuple[int, ...]]] = self._terms(self.graph_)
        self.n_features_ = len(self.terms_)
        return self

    @staticmethod
    def _terms(graph: PrecedenceGraph) -> list[tuple[int, tuple[int, ...]]]:
        """Each feature as ``(action, state coordinates whose product it is)``; () is the bias."""
        terms = []
        for a, preds in enumerate(graph.predecessors):
            terms.append((a, ()))
            related = [a, *preds, *graph.successors[a]]
            coords = sorted({graph.effects[x] for x in related if graph.effects[x] >= 0})
            terms.extend((a, (j,)) for j in coords)
            if len(preds) >= 2:
                terms.append((a, tuple(sorted({graph.effects[b] for b in preds}))))
        return terms

    @property
    def feature_names_(self) -> list[str]:
        """Readable names: ``a3: 1``, ``a3: s1``, ``a3: s0·s1·s2``."""
        return [f"a{a}: " + ("·".join(f"s{j}" for j in coords) or "1") for a, coords in self.terms_]

    def transform(self, states: np.ndarray) -> np.ndarray:
        bits = check_states(states, self.n_state_dims_) > 0.5
        out = np.zeros((len(bits), self.n_actions, self.n_features_))
        for k, (a, coords) in enumerate(self.terms_):
            out[:, a, k] = np.all(bits[:, list(coords)], axis=1)  # (the bias: all of none)
        return out


class PrecedenceFeatures(_GraphFeatureMap):
    """Action-generic features of a strict task precedence graph, with weights shared by all actions.

    :class:`TPGFeatures` gives every action its own weights, so its policy also learns
    each demonstrator's habits (which ingredient first); a demonstrator with a rare habit
    is then as badly explained as a wrong one, which is what R-MaxEnt looks at. Here the
    K = 5 features mean the same for every action, so the policy only learns *whether an
    action is allowed by the graph*, not which allowed action people prefer:

    * ``progress`` — the action has an effect that is not in the state yet;
    * ``enabled`` — every predecessor's effect is in the state;
    * ``progress · enabled``;
    * ``violation`` — some successor's effect is already in the state;
    * ``idle`` — the action has no effect (a hesitation).

    The graph is the precedence graph of the trusted demonstrations: an edge must hold
    in a fraction ``min_support`` of the trusted weight. With fractional weights the bar
    is lowered in proportion to the mean weight of the demonstrations in play,
    τ = min_support · Σw / #{d : w_d > 0}: at w ≡ M/D (before anything is known) an edge
    contradicted by up to D − M demonstrations may still be true, with 0/1 weights the
    trusted ones must agree. Ties among allowed actions go to the lowest index in a plan.
    """

    feature_names_ = ("progress", "enabled", "progress·enabled", "violation", "idle")

    def __init__(self, n_actions: int, min_support: float = 1.0, min_effect_rate: float = 0.5) -> None:
        super().__init__(n_actions, min_support, min_effect_rate)

    def fit_stacked(self, stacked: StackedDemos, weights: np.ndarray | None = None) -> "PrecedenceFeatures":
        """``fit`` on demonstrations already checked and stacked (:func:`learners.demos.stack_demos`)."""
        w = check_demo_weights(weights, stacked.n_demos)
        if not np.any(w > 0):
            raise ValueError("at least one demonstration needs a positive weight")
        self.n_state_dims_ = stacked.n_state_dims
        threshold = self.min_support * w.sum() / np.count_nonzero(w)
        self.graph_: PrecedenceGraph = build_precedence_graph(
            stacked, self.n_actions, w, threshold * (1 - 1e-9), self.min_effect_rate)
        self.n_features_ = len(self.feature_names_)
        return self

    def transform(self, states: np.ndarray) -> np.ndarray:
        bits = check_states(states, self.n_state_dims_) > 0.5
        graph = self.graph_
        out = np.zeros((len(bits), self.n_actions, self.n_features_))
        for a, effect in enumerate(graph.effects):
            if effect < 0:
                out[:, a, 4] = 1.0
                continue
            progress = ~bits[:, effect]
            enabled = np.all(bits[:, [graph.effects[b] for b in graph.predecessors[a]]], axis=1)
            # an action without effect may follow others (only predecessors need effects): as a
            # successor its effect -1 stands for the state's last coordinate (kept so that the
            # fitted models do not change)
            violation = np.any(bits[:, [graph.effects[c] for c in graph.successors[a]]], axis=1)
            out[:, a, :4] = np.column_stack([progress, enabled, progress & enabled, violation])
        return out
