"""The policy of the detectors that only choose whom to trust: MaxEnt on the trusted demonstrations."""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from learners.demos import Demo
from learners.estimator import DemoEstimator
from learners.rmaxent import MaxEnt


def keep_lowest(scores: np.ndarray, n_keep: int) -> np.ndarray:
    """The mask of the ``n_keep`` lowest ``scores``, ties to the lower index (rounded to 9
    decimals first, so that float noise does not reorder equal scores)."""
    order = np.lexsort((np.arange(len(scores)), np.round(scores, 9)))
    keep = np.zeros(len(scores), bool)
    keep[order[:n_keep]] = True
    return keep


def n_to_keep(n_trusted: float) -> int:
    """How many a detector given M trusts: ⌊M⌋, at least one."""
    return max(1, int(math.floor(n_trusted)))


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
