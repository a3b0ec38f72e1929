"""Trimmed-loss behaviour cloning: iterative trimmed loss minimisation (ITLM, Shen & Sanghavi 2019).

ITLM alternates between fitting the model on the samples it currently trusts and
trusting the samples the fit explains best. Here a sample is a demonstration and its
loss the mean negative log-likelihood per step, L_d(λ) = −(1/T_d) Σ_t log π_λ(a_dt|s_dt):

    S ← all demonstrations;  repeat:  λ ← argmin_λ Σ_{d∈S} Σ_t −log π_λ(a_dt|s_dt) + (α/2)‖λ‖²,
                                       S ← the M demonstrations of least L_d(λ),

until S stops changing (or ``max_iter``). The first fit is on every demonstration (ITLM
starts from the untrimmed model). With ``n_trusted="auto"``, M is chosen on the
model of the best-explained half as for R-MaxEnt: every demonstration within
``auto_tolerance`` nats per step of that half's median loss
(:func:`learners.rmaxent.count_within_tolerance`). ``weights_``: 1 for S, 0 otherwise.
"""

from __future__ import annotations

import math
import time
from numbers import Real
from typing import Any, Hashable, Sequence

import numpy as np

from learners.demos import Demo
from learners.estimator import DemoEstimator
from learners.rmaxent import check_n_trusted, count_within_tolerance
from learners.stepwise import StepProblem, check_alpha
from learners.threads import single_blas_thread
from learners.trusted import keep_lowest, n_to_keep


class TrimmedBC(DemoEstimator):
    """ITLM on a log-linear policy (see the module docstring).

    Parameters: ``features`` (a feature map, copied), ``n_trusted`` (M, an integer count in
    [1, D] — a fractional M is rounded down — or ``"auto"``), ``alpha``, ``auto_tolerance``,
    ``skip_idle_steps``, ``model_termination`` (as for :class:`learners.RMaxEnt`),
    ``max_iter``, ``random_state`` (unused: deterministic; ties in loss go to the lower index).
    Attributes after ``fit``: ``coef_``, ``weights_``, ``demo_loss_`` (L_d), ``n_trusted_``,
    ``n_iter_``, ``fit_seconds_``.
    """

    def __init__(self, features: Any, n_trusted: float | str = "auto", alpha: float = 1e-2,
                 auto_tolerance: float = 0.6, skip_idle_steps: bool = False, model_termination: bool = False,
                 max_iter: int = 20, random_state: int = 0) -> None:
        self.features = features
        self.n_trusted = n_trusted
        self.alpha = alpha
        self.auto_tolerance = auto_tolerance
        self.skip_idle_steps = skip_idle_steps
        self.model_termination = model_termination
        self.max_iter = max_iter
        self.random_state = random_state

    def fit(self, demos: Sequence[Demo], groups: Sequence[Hashable] | None = None) -> "TrimmedBC":
        """Fit on ``demos``; ``groups`` is ignored."""
        started = time.perf_counter()
        alpha = check_alpha(self.alpha)
        if not (isinstance(self.auto_tolerance, Real) and self.auto_tolerance >= 0):
            raise ValueError(f"auto_tolerance must be a number >= 0, got {self.auto_tolerance!r}")
        if self.max_iter < 1:
            raise ValueError(f"max_iter must be >= 1, got {self.max_iter!r}")
        steps = StepProblem.build(self.features, demos, self.skip_idle_steps, self.model_termination)
        n_demos = steps.stacked.n_demos
        n_trusted = check_n_trusted(self.n_trusted, n_demos)
        with single_blas_thread():
            if n_trusted is None:
                trusted, lam, loss, _ = self._trim(steps, math.ceil(n_demos / 2), alpha)
                n_keep = count_within_tolerance(-loss, math.ceil(n_demos / 2), self.auto_tolerance)
            else:
                n_keep = n_to_keep(n_trusted)
            trusted, lam, loss, n_iter = self._trim(steps, n_keep, alpha)
        self.coef_ = lam
        self.weights_ = trusted.astype(float)
        self.demo_loss_ = loss
        self.n_trusted_ = float(n_keep)
        self.n_iter_ = n_iter
        self.steps_ = steps
        self.fit_seconds_ = time.perf_counter() - started
        return self

    def _trim(self, steps: StepProblem, n_keep: int,
              alpha: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
        """ITLM keeping ``n_keep``: the trusted set, λ, the losses L_d and the iterations."""
        trusted = np.ones(steps.stacked.n_demos, bool)
        lam, loss = self._fit_trusted(steps, trusted, alpha, None)
        for iteration in range(1, self.max_iter + 1):
            new = keep_lowest(loss, n_keep)  # least loss first, ties by index
            if np.array_equal(new, trusted):
                break
            trusted = new
            lam, loss = self._fit_trusted(steps, trusted, alpha, lam)
        return trusted, lam, loss, iteration

    @staticmethod
    def _fit_trusted(steps: StepProblem, trusted: np.ndarray, alpha: float,
                     lam0: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """λ fitted on the trusted demonstrations' steps, and every demonstration's loss L_d under it."""
        lam = steps.fit(trusted[steps.stacked.demo_index].astype(float), alpha, lam0=lam0)
        log_taken, _ = steps.step_log_proba(lam)
        return lam, -steps.demo_sums(log_taken) / steps.stacked.lengths

    def _predict_proba(self, states: np.ndarray) -> np.ndarray:
        return self.steps_.predict_proba(self.coef_, states)
