"""The estimator protocol every learner here follows (scikit-learn's conventions).

* A scikit-learn estimator: it derives from :class:`sklearn.base.BaseEstimator`, its
  ``__init__`` stores its hyper-parameters unmodified and does nothing else, so
  :func:`sklearn.base.clone`, ``get_params`` and ``set_params`` work; every check of a
  hyper-parameter happens in ``fit``.
* ``fit(demos, groups=None) -> self`` does all the work. ``demos`` is a sequence of
  ``(states, actions)`` (:mod:`learners.demos`); ``groups`` optionally names each
  demonstration's demonstrator (any hashable labels, one per demonstration), for the
  learners that model demonstrators (:class:`learners.ILEED`); the others ignore it.
* After ``fit``: ``predict_proba(states) -> (N, n_actions)``, ``predict(states) -> (N,)``
  (the most likely action, ties to the lowest index), ``weights_`` (D,), the trust in
  each demonstration in [0, 1] (a demonstration is *flagged* when its weight is below
  0.5), and ``fit_seconds_``. Before ``fit``, ``predict_proba`` raises
  :class:`sklearn.exceptions.NotFittedError`.
* Bad input raises ``ValueError`` naming the problem.

The log-linear learners (R-MaxEnt, MaxEnt and the peers ILEED, ExpertAdversaryEM,
SegmentFilter, TrimmedBC) take a feature map (:mod:`learners.features`; it knows
``n_actions``) as their first parameter; BehaviorCloning takes ``n_actions``.
"""

from __future__ import annotations

from typing import Hashable, Sequence

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.utils.validation import check_is_fitted

from learners.policy import PolicyMixin


class DemoEstimator(PolicyMixin, BaseEstimator):
    """Base of the learners: the protocol above; subclasses implement ``fit`` and ``_predict_proba``."""

    def predict_proba(self, states: np.ndarray) -> np.ndarray:
        """π(a | s) for each state, shape (N, n_actions); ``NotFittedError`` before ``fit``."""
        check_is_fitted(self, "weights_")
        return self._predict_proba(states)

    def _predict_proba(self, states: np.ndarray) -> np.ndarray:  # pragma: no cover - interface
        raise NotImplementedError


def check_groups(groups: Sequence[Hashable] | np.ndarray | None, n_demos: int) -> np.ndarray:
    """Each demonstration's demonstrator as an index 0 ... G − 1 (in order of first
    appearance); ``None``: every demonstration its own demonstrator. Else ``ValueError``."""
    if groups is None:
        return np.arange(n_demos)
    labels = list(groups)
    if len(labels) != n_demos:
        raise ValueError(f"groups must name one demonstrator per demonstration ({n_demos}), got {len(labels)}")
    index: dict[Hashable, int] = {}
    try:
        return np.array([index.setdefault(label, len(index)) for label in labels], dtype=int)
    except TypeError:
        raise ValueError("groups must be hashable labels (e.g. participant names)") from None
