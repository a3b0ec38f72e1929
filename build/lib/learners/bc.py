"""Behaviour cloning as in the paper's baseline (section V-A).

A neural network π_θ(a|s) fitted by maximum likelihood, θ = argmax Π π_θ(a|s), with Adam
on 70 % of the steps and stopping when the error on the other 30 % stops falling —
scikit-learn's ``MLPClassifier(solver="adam", early_stopping=True,
validation_fraction=0.3)``. Every step counts once (no per-demonstration weights).
"""

from __future__ import annotations

import time
import warnings
from typing import Hashable, Sequence

import numpy as np

from learners.demos import Demo, check_states, stack_demos
from learners.estimator import DemoEstimator
from learners.threads import single_blas_thread

# sklearn's early stopping splits off a stratified validation set: it needs every class
# at least twice and a validation set with at least one sample of each class.
_MIN_STEPS_PER_CLASS = 2


class BehaviorCloning(DemoEstimator):
    """Neural-network behaviour cloning (the paper's BC baseline).

    Parameters: ``n_actions``; ``hidden_layer_sizes``, ``learning_rate_init``,
    ``max_iter``, ``n_iter_no_change`` (epochs without validation improvement before
    stopping: with a few hundred steps the validation accuracy plateaus for many epochs
    before it rises again; a patience of 10 stopped at 97 % per-step accuracy and 75 %
    correct plans on clean studies, 50 reaches 99.8 % and 100 %) of the MLP; ``random_state``.

    On data too small for a stratified 70/30 split (an action seen once, or fewer
    validation steps than actions) it trains on every step without early stopping
    (``early_stopped_`` is then False). With a single action in the data the policy is
    that action.

    Attributes after ``fit``: ``weights_`` (ones: BC trusts every demonstration),
    ``objective_`` (the final training log-loss), ``n_iter_`` (epochs),
    ``fit_seconds_``, ``early_stopped_``.
    """

    def __init__(self, n_actions: int, hidden_layer_sizes: tuple[int, ...] = (64,), learning_rate_init: float = 1e-2,
                 max_iter: int = 500, n_iter_no_change: int = 50, random_state: int = 0) -> None:
        self.n_actions = n_actions
        self.hidden_layer_sizes = hidden_layer_sizes
        self.learning_rate_init = learning_rate_init
        self.max_iter = max_iter
        self.n_iter_no_change = n_iter_no_change
        self.random_state = random_state

    def fit(self, demos: Sequence[Demo], groups: Sequence[Hashable] | None = None) -> "BehaviorCloning":
        """Fit on ``demos``; ``groups`` is ignored (every step counts once)."""
        from sklearn.exceptions import ConvergenceWarning
        from sklearn.neural_network import MLPClassifier

        started = time.perf_counter()
        if isinstance(self.n_actions, bool) or not isinstance(self.n_actions, (int, np.integer)) or self.n_actions < 1:
            raise ValueError(f"n_actions must be an integer >= 1, got {self.n_actions!r}")
        stacked = stack_demos(demos, self.n_actions)
        self.n_state_dims_ = stacked.n_state_dims
        self.weights_ = np.ones(stacked.n_demos)
        self.classes_, counts = np.unique(stacked.actions, return_counts=True)
        self.early_stopped_ = False
        if len(self.classes_) == 1:
            self.network_ = None
            self.objective_, self.n_iter_ = 0.0, 0
        else:
            n_validation = int(np.ceil(0.3 * len(stacked.actions)))
            self.early_stopped_ = bool(counts.min() >= _MIN_STEPS_PER_CLASS and n_validation >= len(self.classes_)
                                       and len(stacked.actions) - n_validation >= len(self.classes_))
            self.network_ = MLPClassifier(
                hidden_layer_sizes=self.hidden_layer_sizes, solver="adam", learning_rate_init=self.learning_rate_init,
                max_iter=self.max_iter, early_stopping=self.early_stopped_, validation_fraction=0.3,
                n_iter_no_change=self.n_iter_no_change, random_state=self.random_state)
            with warnings.catch_warnings(), single_blas_thread():
                warnings.simplefilter("ignore", ConvergenceWarning)
                self.network_.fit(stacked.states, stacked.actions)
            self.objective_ = float(self.network_.loss_)
            self.n_iter_ = int(self.network_.n_iter_)
        self.fit_seconds_ = time.perf_counter() - started
        return self

    def _predict_proba(self, states: np.ndarray) -> np.ndarray:
        """π_θ(a | s), shape (N, n_actions); actions never demonstrated get probability 0."""
        s = check_states(states, self.n_state_dims_)
        proba = np.zeros((len(s), self.n_actions))
        if self.network_ is None:
            proba[:, self.classes_[0]] = 1.0
        else:
            proba[:, self.network_.classes_] = self.network_.predict_proba(s)
        return proba
