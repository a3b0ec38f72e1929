"""The policy of the detectors that only choose whom to trust: MaxEnt on the trusted demonstrations."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from learners.demos import Demo
from learners.estimator import DemoEstimator
from learners.rmaxent import MaxEnt


class TrustedMaxEnt(DemoEstimator):
    """Base of a detector with 0/1 weights: ``_fit_policy`` fits :class:`learners.MaxEnt` (the
    estimator's ``features``, ``alpha``, ``skip_idle_steps``, ``model_termination``) on the
    demonstrations of weight above 0.5 as ``policy_``, and ``predict_proba`` is its."""

    features: Any
    alpha: float
    skip_idle_steps: bool
    model_termination: bool

    def _fit_policy(self, demos: Sequence[Demo], weights: np.ndarray) -> None:
        self.policy_ = MaxEnt(self.features, alpha=self.alpha, skip_idle_steps=self.skip_idle_steps,
                              model_termination=self.model_termination).fit(
            [demo for demo, w in zip(demos, weights) if w > 0.5])

    def _predict_proba(self, states: np.ndarray) -> np.ndarray:
        return self.policy_.predict_proba(states)
