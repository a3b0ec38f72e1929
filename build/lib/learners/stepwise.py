"""A log-linear policy fitted on individually weighted steps: the machinery of the peers.

The peers (:mod:`learners.ileed`, :mod:`learners.mixture`, :mod:`learners.segments`,
:mod:`learners.trimmed`) share R-MaxEnt's policy class, π_λ(a|s) = exp(λ·f(s,a)) / z_λ(s)
for a feature map f (:mod:`learners.features`), but weight *steps*, not demonstrations:

    min_λ  -(1/Σ_n v_n) Σ_n v_n log π_λ(a_n | s_n) + (α/2)‖λ‖²,     v_n ≥ 0,

a weighted multinomial logistic regression, solved by :func:`learners.newton.fit_lambda`
on :class:`learners.loglinear.LogLinearProblem` with every step its own row of counts.
The feature map is fitted once, on every demonstration (a peer does not rebuild it from
what it trusts). ``skip_idle_steps`` and ``model_termination`` select the steps as for
:class:`learners.RMaxEnt` (:func:`learners.demos.drop_idle_steps`, :mod:`learners.termination`).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from learners.demos import Demo, StackedDemos, check_states, drop_idle_stacked, stack_demos
from learners.loglinear import LogLinearProblem
from learners.newton import fit_lambda
from learners.termination import TerminationFeatures, with_stop_stacked


def unstack(stacked: StackedDemos) -> list[Demo]:
    """Stacked demonstrations back as a list, each with its final state where it is known."""
    bounds = np.cumsum(stacked.lengths)[:-1]
    ends = np.cumsum(stacked.lengths) - 1
    demos = []
    for d, (s, a) in enumerate(zip(np.split(stacked.states, bounds), np.split(stacked.actions, bounds))):
        if stacked.has_next[ends[d]]:
            s = np.vstack([s, stacked.next_states[ends[d]]])
        demos.append((s, a))
    return demos


@dataclass
class StepProblem:
    """The selected steps, the fitted feature map and the aggregated problem.

    ``stacked``: the steps learned from (with a stop step per demonstration when
    termination is modelled: action ``n_actions``); ``feature_map``: fitted on them;
    ``problem``: one count row per step; ``state_index[n]``: step n's distinct state.
    """

    stacked: StackedDemos
    feature_map: Any
    problem: LogLinearProblem
    state_index: np.ndarray
    n_actions: int  # real actions (without stop)
    model_termination: bool

    @classmethod
    def build(cls, features: Any, demos: Sequence[Demo], skip_idle_steps: bool = False,
              model_termination: bool = False) -> "StepProblem":
        """Check ``demos`` (``ValueError`` naming a bad one), select the steps, fit the map."""
        if not hasattr(features, "n_actions") or not hasattr(features, "transform"):
            raise ValueError(f"features must be a feature map (fit, transform, n_actions), got {features!r}")
        n_actions = int(features.n_actions)
        stacked = stack_demos(demos, n_actions)
        if skip_idle_steps:
            stacked = drop_idle_stacked(stacked)
        feature_map = copy.deepcopy(features)
        if model_termination:
            ends = np.cumsum(stacked.lengths) - 1
            if not np.all(stacked.has_next[ends]):
                d = int(np.flatnonzero(~stacked.has_next[ends])[0])
                raise ValueError(f"modelling termination needs each demonstration's final state: "
                                 f"demonstration {d} has none")
            stacked = with_stop_stacked(stacked, n_actions)
            feature_map = TerminationFeatures(feature_map)
        if hasattr(feature_map, "fit_stacked"):
            feature_map.fit_stacked(stacked)
        else:
            feature_map.fit(unstack(stacked))
        unique, state_index = LogLinearProblem.aggregate(stacked)
        n_steps = len(stacked.actions)
        per_step = StackedDemos(states=stacked.states, actions=stacked.actions, demo_index=np.arange(n_steps),
                                lengths=np.ones(n_steps, dtype=int), next_states=stacked.next_states,
                                has_next=stacked.has_next)
        problem = LogLinearProblem.from_steps(feature_map.transform(unique), state_index, per_step)
        return cls(stacked, feature_map, problem, state_index, n_actions, model_termination)

    @property
    def n_steps(self) -> int:
        return len(self.stacked.actions)

    @property
    def n_policy_actions(self) -> int:
        """A: the actions of the fitted policy (the real ones, plus stop when modelled)."""
        return self.problem.n_actions

    def fit(self, step_weights: np.ndarray, alpha: float, lam0: np.ndarray | None = None) -> np.ndarray:
        """λ of the weighted logistic regression above (λ = 0's neighbourhood when all v = 0)."""
        total = float(step_weights.sum())
        if total <= 0:
            return np.zeros(self.problem.n_features)
        lam, _ = fit_lambda(self.problem, step_weights, total, alpha, lam0=lam0)
        return lam

    def step_log_proba(self, lam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """log π_λ(a_n | s_n) for every step (N,), and log π_λ(· | s_u) for every distinct state (U, A)."""
        log_pi = self.problem.log_policy(lam)
        return log_pi[self.state_index, self.stacked.actions], log_pi

    def demo_sums(self, values: np.ndarray) -> np.ndarray:
        """Σ over each demonstration's steps of a per-step quantity, shape (D,)."""
        return np.bincount(self.stacked.demo_index, weights=values, minlength=self.stacked.n_demos)

    def predict_proba(self, lam: np.ndarray, states: np.ndarray) -> np.ndarray:
        """π_λ(a | s), shape (N, n_actions) (with termination modelled: given that the demonstrator does not stop)."""
        s = check_states(states, self.feature_map.n_state_dims_)
        logits = self.feature_map.transform(s) @ lam
        logits = logits[:, :self.n_actions]
        logits -= logits.max(axis=1, keepdims=True)
        p = np.exp(logits)
        return p / p.sum(axis=1, keepdims=True)


def check_alpha(alpha: Any, name: str = "alpha") -> float:
    """A finite number >= 0, else ``ValueError``."""
    if isinstance(alpha, bool) or not isinstance(alpha, (int, float, np.floating, np.integer)) \
            or not np.isfinite(alpha) or alpha < 0:
        raise ValueError(f"{name} must be a finite number >= 0, got {alpha!r}")
    return float(alpha)
