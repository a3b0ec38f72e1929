"""R-MaxEnt (robust maximum-entropy behaviour cloning) and its w ≡ 1 baseline, MaxEnt.

The policy is log-linear, π_λ(a|s) = exp(λ·f(s,a)) / z_λ(s), and λ, w solve the problem of
the paper's Fig. 2 (:mod:`learners.loglinear`):

    min_{λ, w}  -(1/M) Σ_d w_d ℓ_d(λ) + (α/2)‖λ‖²   s.t.  Σw = M, 0 ≤ w ≤ 1.

**Why an L2 term.** When the trusted demonstrations are separable — every state always
followed by the same action, which is the normal case for a symbolic task with a few
demonstrators — the likelihood keeps rising as ‖λ‖ → ∞ and Fig. 2 has no minimiser: the
solvers would run off to infinity and the weights would be decided by round-off. The
penalty (α/2)‖λ‖² (a Gaussian prior on λ) makes the λ-problem strictly convex with a
unique, finite solution for every w, keeps π away from 0 and 1 on states the trusted
demonstrations never visit, and, unlike a box on λ, keeps every gradient smooth for
SLSQP and L-BFGS. α is the price of one unit of ‖λ‖² against one nat of mean per-step
log-likelihood; α → 0 is the paper's unregularised problem.
"""

from __future__ import annotations

import copy
import hashlib
import math
import time
from numbers import Real
from typing import Any, Hashable, Sequence

import numpy as np

from learners.demos import (Demo, StackedDemos, check_states, drop_idle_stacked, drop_idle_steps,
                            stack_demos)
from learners.estimator import DemoEstimator
from learners.invariants import RuleTable, detect
from learners.support import detect_by_support
from learners.loglinear import LogLinearProblem
from learners.termination import TerminationFeatures, with_stop_stacked, with_stop_steps
from learners.threads import single_blas_thread
from learners.solvers import Builder, Solution, fit_lambda, random_starts, solve_alternating, solve_sqp

SOLVERS = ("fast", "sqp")
DETECTORS = ("invariants", "likelihood", "support")


class _LogLinearPolicy(DemoEstimator):
    """Shared by R-MaxEnt and MaxEnt: the problem set-up and π_λ (the protocol of :mod:`learners.estimator`)."""

    features: Any
    alpha: float
    refit_features: bool
    skip_idle_steps: bool

    model_termination: bool

    def _prepare(self, demos: Sequence[Demo], stacked: StackedDemos | None = None
                 ) -> tuple[Sequence[Demo], StackedDemos]:
        """Check the demonstrations (before anything is dropped) and stack what is learned from;
        ``stacked``: the demonstrations as given, already checked and stacked."""
        n_actions = self.features.n_actions
        if stacked is None:
            stacked = stack_demos(demos, n_actions)
        if hasattr(self._feature_prototype(), "fit_stacked") and (
                not self.model_termination or np.all(stacked.has_next[np.cumsum(stacked.lengths) - 1])):
            # the same steps as below, selected on the stacked arrays (the map needs no lists)
            if self.skip_idle_steps:
                stacked = drop_idle_stacked(stacked)
            if self.model_termination:
                stacked = with_stop_stacked(stacked, n_actions)
            return demos, stacked
        if self.skip_idle_steps:
            demos = drop_idle_steps(demos)
        if self.model_termination:
            demos = with_stop_steps(demos, n_actions)
            n_actions += 1
        elif not self.skip_idle_steps:
            return demos, stacked
        return demos, stack_demos(demos, n_actions, checked=True)

    def _feature_prototype(self) -> Any:
        return TerminationFeatures(self.features) if self.model_termination else self.features

    def _builder(self, demos: Sequence[Demo], stacked: StackedDemos) -> Builder:
        """``build(w)``: fit the feature map on the demonstrations weighted by w (once, on the
        first w, when ``refit_features`` is off) and aggregate; a feature tensor seen before
        gives back the same problem object, which the solvers take as "the map did not change"."""
        unique_states, state_index = LogLinearProblem.aggregate(stacked)
        problems: dict[bytes, tuple[LogLinearProblem, Any]] = {}  # by feature tensor (its digest)
        fixed: list[tuple[LogLinearProblem, Any]] = []  # the one map, when refit_features is off

        def build(w: np.ndarray) -> tuple[LogLinearProblem, Any]:
            if fixed:
                return fixed[0]
            feature_map = copy.deepcopy(self._feature_prototype())
            if hasattr(feature_map, "fit_stacked"):  # fits the steps _prepare selected
                feature_map.fit_stacked(stacked, w)
            else:
                feature_map.fit(demos, w)
            tensor = feature_map.transform(unique_states)
            # a digest, not the bytes: the tensor is U·A·K floats, and every map seen is kept
            digest = hashlib.sha1(np.ascontiguousarray(tensor), usedforsecurity=False).digest()
            key = repr(tensor.shape).encode() + digest
            if key not in problems:
                problems[key] = (LogLinearProblem.from_steps(tensor, state_index, stacked), feature_map)
            if not self.refit_features:
                fixed.append(problems[key])
            return problems[key]

        return build

    def fit(self, demos: Sequence[Demo], groups: Sequence[Hashable] | None = None) -> Any:
        """Fit on ``demos``, a sequence of ``(states (T, d), actions (T,))``; returns ``self``.
        ``groups`` (the demonstrators) is accepted for the common protocol and ignored."""
        with single_blas_thread():
            self._fit(demos)
        return self

    def _fit(self, demos: Sequence[Demo]) -> None:  # pragma: no cover - interface
        raise NotImplementedError

    def _store(self, solution: Solution, n_trusted: float, started: float) -> None:
        self.coef_ = solution.lam
        self.weights_ = solution.weights
        self.objective_ = solution.objective
        self.n_iter_ = solution.n_iter
        self.features_ = solution.feature_map
        self.n_trusted_ = n_trusted
        self.demo_loglik_ = solution.problem.demo_loglik(solution.lam)
        self.fit_seconds_ = time.perf_counter() - started

    def _predict_proba(self, states: np.ndarray) -> np.ndarray:
        """π_λ(a | s) for each state, shape (N, n_actions) (with termination modelled: given
        that the demonstrator does not stop)."""
        s = check_states(states, self.features_.n_state_dims_)
        logits = self.features_.transform(s) @ self.coef_
        if self.model_termination:
            logits = logits[:, :-1]
        logits -= logits.max(axis=1, keepdims=True)
        p = np.exp(logits)
        return p / p.sum(axis=1, keepdims=True)


class MaxEnt(_LogLinearPolicy):
    """Maximum-entropy behaviour cloning with every demonstration trusted (w ≡ 1, M = D).

    The dual of feature-expectation matching (paper, eq. 2–3): multinomial logistic
    regression on f(s, a), each demonstration's steps weighted 1/T_d, plus (α/2)‖λ‖².
    ``skip_idle_steps`` and ``model_termination`` as for :class:`RMaxEnt`.
    Attributes after ``fit``: ``coef_`` (λ), ``weights_`` (ones), ``objective_`` (Λ),
    ``n_iter_`` (L-BFGS iterations), ``fit_seconds_``, ``features_``, ``demo_loglik_``.
    """

    refit_features = False

    def __init__(self, features: Any, alpha: float = 1e-2, skip_idle_steps: bool = False,
                 model_termination: bool = False, tol: float = 1e-8) -> None:
        self.features = features
        self.alpha = alpha
        self.skip_idle_steps = skip_idle_steps
        self.model_termination = model_termination
        self.tol = tol

    def _fit(self, demos: Sequence[Demo]) -> None:
        started = time.perf_counter()
        _check_alpha(self.alpha)
        demos, stacked = self._prepare(demos)
        w = np.ones(stacked.n_demos)
        problem, feature_map = self._builder(demos, stacked)(w)
        lam, n_iter = fit_lambda(problem, w, stacked.n_demos, self.alpha, tol=self.tol)
        solution = Solution(lam, w, problem.objective(lam, w, stacked.n_demos, self.alpha), n_iter, problem,
                            feature_map)
        self._store(solution, float(stacked.n_demos), started)


class RMaxEnt(_LogLinearPolicy):
    """Robust maximum-entropy behaviour cloning: a weight in [0, 1] per demonstration, Σw = M,
    and the maximum-entropy policy of the weighted demonstrations.

    Two ways to choose the weights (``detector``):

    * ``"likelihood"`` (the default) — the paper's Fig. 2: λ and w jointly, by ``solver``;
      any features, any states.
    * ``"invariants"`` — from the invariants of the majority (:mod:`learners.invariants`):
      demonstrations that miss the goal the majority reaches, then (with M given) the
      simplest set of order rules that separates the rest. Needs binary states and each
      demonstration's final state. λ is then the convex λ-step of Fig. 2 at those weights.
    * ``"support"`` — a mistake made alike by many (the invariants) or made differently by each
      (backward elimination by leave-one-out surprise), whichever the data show
      (:mod:`learners.support`); the same needs as ``"invariants"``. Without M it flags only a
      demonstration that misses what nearly all others reach, and lists apart (``unsure_``)
      those that break a rule all others keep.

    Parameters
    ----------
    features:
        A feature map (:mod:`learners.features`, :mod:`learners.basis`); it is copied, not fitted in place.
    detector:
        ``"invariants"``, ``"likelihood"`` or ``"support"`` (see above).
    n_trusted:
        M, the number of demonstrations trusted (a real in (0, D]; a fractional M gives one
        fractional weight), or ``"auto"``. With the invariants detector, ``"auto"`` trusts
        every demonstration that reaches the majority's goal. With the likelihood detector: first solve with
        M₀ = ⌈D/2⌉ (the paper's premise is that correct demonstrations are the majority)
        to get a model of the most consistent half, score every demonstration by ℓ_d
        under it, and trust those within
        ``auto_tolerance`` nats per step of the median score of that half (at least M₀ of
        them); then solve with that M. (The largest gap in the sorted scores is no good
        cut here: scores fall in small steps — an extra stir, a rare order — and the step
        from the last correct to the first wrong demonstration is rarely the largest.)
    solver:
        ``"fast"`` (alternating LP / logistic regression with restarts) or ``"sqp"``
        (SLSQP on λ and w jointly, as in the paper); see :mod:`learners.solvers`.
    alpha:
        The L2 weight on λ (see the module docstring for why it is needed).
    skip_idle_steps:
        Learn only from the steps that changed the state (:func:`learners.demos.drop_idle_steps`):
        a hesitation then costs a correct demonstration nothing. Off: every step counts, as in the paper.
    model_termination:
        Also learn when demonstrators stop (:mod:`learners.termination`): each
        demonstration must then carry its final state. Off: as in the paper.
    refit_features:
        Rebuild the feature map from the current weights as they change (a precedence
        graph of the trusted demonstrations only). Off: the map is fitted once on all
        demonstrations and the solvers solve exactly Fig. 2.
    n_restarts:
        Random starts of the fast solver besides w ≡ M/D.
    n_swap_tries:
        Swaps the fast solver's final 1-swap search solves per round, the most promising
        by its second-order screen (0: no search).
    random_state:
        Seed of those starts.

    Attributes after ``fit``: ``weights_`` (D,), ``coef_`` (λ), ``objective_`` (Λ at the
    solution), ``n_iter_`` (alternations, SLSQP or Newton iterations), ``n_trusted_`` (M used),
    ``demo_loglik_`` (ℓ_d), ``features_`` (the fitted map), ``fit_seconds_``; with the
    invariants and support detectors also ``rules_`` (the :class:`learners.invariants.RuleTable`'s rules,
    ``("end", -1, j)`` or ``("after", a, j)``) and ``reasons_`` (per demonstration, the
    indices into ``rules_`` that it breaks and that explain its exclusion; empty when trusted);
    with the support detector ``scores_`` (S_d, larger is more suspect), ``unsure_`` (the
    demonstrations kept but listed apart: with ``"auto"``, those breaking a rule every other
    trusted one keeps) and ``reading_`` (which reading decided, :mod:`learners.support`).
    """

    def __init__(self, features: Any, n_trusted: float | str = "auto", detector: str = "likelihood",
                 solver: str = "fast", alpha: float = 1e-2,
                 skip_idle_steps: bool = False, model_termination: bool = False, refit_features: bool = True,
                 n_restarts: int = 2, n_swap_tries: int = 12, max_iter: int = 50, auto_tolerance: float = 0.6,
                 random_state: int = 0) -> None:
        self.features = features
        self.n_trusted = n_trusted
        self.detector = detector
        self.solver = solver
        self.alpha = alpha
        self.skip_idle_steps = skip_idle_steps
        self.model_termination = model_termination
        self.refit_features = refit_features
        self.n_restarts = n_restarts
        self.n_swap_tries = n_swap_tries
        self.max_iter = max_iter
        self.auto_tolerance = auto_tolerance
        self.random_state = random_state

    def _fit(self, demos: Sequence[Demo]) -> None:
        started = time.perf_counter()
        if self.solver not in SOLVERS:
            raise ValueError(f"solver must be one of {', '.join(SOLVERS)}, got {self.solver!r}")
        if self.detector not in DETECTORS:
            raise ValueError(f"detector must be one of {', '.join(DETECTORS)}, got {self.detector!r}")
        _check_alpha(self.alpha)
        if not (isinstance(self.auto_tolerance, Real) and self.auto_tolerance >= 0):
            raise ValueError(f"auto_tolerance must be a number >= 0, got {self.auto_tolerance!r}")
        if self.n_restarts < 0 or self.n_swap_tries < 0:
            raise ValueError(f"n_restarts and n_swap_tries must be >= 0, got {self.n_restarts}, {self.n_swap_tries}")
        as_given = stack_demos(demos, self.features.n_actions)
        demos, stacked = self._prepare(demos, as_given)
        n_demos = stacked.n_demos
        n_trusted = check_n_trusted(self.n_trusted, n_demos)
        build = self._builder(demos, stacked)
        if self.detector in ("invariants", "support"):
            # the rules are read off the demonstrations as given (hesitations and all)
            support = (detect_by_support(as_given, self.features.n_actions, n_trusted)
                       if self.detector == "support" else None)
            table = (RuleTable.from_stacked(as_given, self.features.n_actions) if support is None
                     else support.table)
            detection = detect(table, n_trusted) if support is None else support.detection
            w = detection.weights
            problem, feature_map = build(w)
            lam, n_iter = fit_lambda(problem, w, float(w.sum()), self.alpha)
            solution = Solution(lam, w, problem.objective(lam, w, float(w.sum()), self.alpha), n_iter, problem,
                                feature_map)
            self._store(solution, float(w.sum()), started)
            self.rules_ = table.rules
            self.reasons_ = detection.reasons
            if support is not None:
                self.scores_, self.unsure_, self.reading_ = support.scores, support.unsure, support.reading
            return
        rng = np.random.default_rng(self.random_state)
        if n_trusted is None:
            core_size = math.ceil(n_demos / 2)
            core = self._solve(build, n_demos, core_size, rng)
            n_trusted = float(count_within_tolerance(core.problem.demo_loglik(core.lam), core_size,
                                                     self.auto_tolerance))
        self._store(self._solve(build, n_demos, n_trusted, rng), n_trusted, started)

    def _solve(self, build: Builder, n_demos: int, n_trusted: float, rng: np.random.Generator) -> Solution:
        if self.solver == "sqp":
            return solve_sqp(build, n_demos, n_trusted, self.alpha)
        starts = random_starts(n_demos, n_trusted, self.n_restarts, rng)
        return solve_alternating(build, starts, n_trusted, self.alpha, self.max_iter,
                                 n_swap_tries=self.n_swap_tries)


def check_n_trusted(n_trusted: float | str, n_demos: int) -> float | None:
    """M as a float in (0, D], or ``None`` for ``"auto"``; else ``ValueError`` saying why."""
    if isinstance(n_trusted, str):
        if n_trusted == "auto":
            return None
        raise ValueError(f"n_trusted must be a number or 'auto', got {n_trusted!r}")
    if isinstance(n_trusted, bool) or not isinstance(n_trusted, Real) or not math.isfinite(n_trusted):
        raise ValueError(f"n_trusted must be a finite number or 'auto', got {n_trusted!r}")
    if n_trusted <= 0:
        raise ValueError(f"n_trusted (M) must be > 0, got {n_trusted}")
    if n_trusted > n_demos:
        raise ValueError(f"n_trusted (M) = {n_trusted} exceeds the number of demonstrations D = {n_demos}")
    return float(n_trusted)


def count_within_tolerance(scores: np.ndarray, core_size: int, tolerance: float) -> int:
    """How many ``scores`` lie within ``tolerance`` of the median of the ``core_size`` highest
    (never fewer than ``core_size``): the estimate of M for ``n_trusted="auto"``."""
    ordered = np.sort(scores)[::-1]
    typical = np.median(ordered[:core_size])
    return max(core_size, int(np.count_nonzero(ordered >= typical - tolerance)))


def _check_alpha(alpha: float) -> None:
    if not (isinstance(alpha, Real) and math.isfinite(alpha) and alpha >= 0):
        raise ValueError(f"alpha must be a finite number >= 0, got {alpha!r}")
