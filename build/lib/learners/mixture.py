"""An EM mixture of an expert and an adversary (after RPIL, Crowe 2020).

Each demonstration d was produced either by the expert, who follows π, or by an adversary,
who prefers what the expert avoids: at each step it takes a with probability

    q(a | s) = (1 − π(a|s)) / (A − 1)        (1 − π renormalised over the A actions).

With prior ρ of a demonstration being the expert's, the likelihoods of demonstration d's
steps, L_E(d) = Π_t π(a_t|s_t) and L_A(d) = Π_t q(a_t|s_t), give the E-step posterior

    r_d = ρ L_E(d) / (ρ L_E(d) + (1 − ρ) L_A(d)),

and the M-step refits π as a weighted logistic regression, every step of d weighted r_d
(:class:`learners.stepwise.StepProblem`; the adversary's term, which also depends on π,
is left out of the M-step, so π is a model of the expert's steps only), and, with
``n_trusted="auto"``, ρ = mean r_d. With M given, ρ = M/D stays fixed. The start is the
MaxEnt fit (r ≡ 1); EM stops when no r_d moves by more than ``tol``.
``weights_`` are the posteriors r_d.
"""

from __future__ import annotations

import time
from typing import Any, Hashable, Sequence

import numpy as np
from scipy.special import expit

from learners.demos import Demo
from learners.estimator import DemoEstimator
from learners.rmaxent import check_n_trusted
from learners.stepwise import StepProblem, check_alpha
from learners.threads import single_blas_thread

# π is kept inside [ε, 1 − ε] in the adversary's likelihood (log(1 − π) at π = 1).
_EPS = 1e-9


class ExpertAdversaryEM(DemoEstimator):
    """Expert/adversary mixture fitted by EM (see the module docstring).

    Parameters: ``features`` (a feature map, copied), ``n_trusted`` (M in (0, D], prior
    ρ = M/D; or ``"auto"``: ρ learned, from ``initial_prior``), ``alpha`` (L2 on λ),
    ``skip_idle_steps``, ``model_termination`` (as for :class:`learners.RMaxEnt`),
    ``max_iter`` (EM iterations), ``tol``, ``random_state`` (unused: deterministic).
    Attributes after ``fit``: ``coef_``, ``weights_`` (r_d), ``prior_`` (ρ),
    ``log_likelihood_`` (Σ_d log(ρ L_E + (1 − ρ) L_A)), ``n_iter_``, ``fit_seconds_``.
    """

    def __init__(self, features: Any, n_trusted: float | str = "auto", alpha: float = 1e-2,
                 initial_prior: float = 0.5, skip_idle_steps: bool = False, model_termination: bool = False,
                 max_iter: int = 50, tol: float = 1e-4, random_state: int = 0) -> None:
        self.features = features
        self.n_trusted = n_trusted
        self.alpha = alpha
        self.initial_prior = initial_prior
        self.skip_idle_steps = skip_idle_steps
        self.model_termination = model_termination
        self.max_iter = max_iter
        self.tol = tol
        self.random_state = random_state

    def fit(self, demos: Sequence[Demo], groups: Sequence[Hashable] | None = None) -> "ExpertAdversaryEM":
        """Fit on ``demos``; ``groups`` is ignored (the mixture is per demonstration)."""
        started = time.perf_counter()
        alpha = check_alpha(self.alpha)
        if not 0 < self.initial_prior < 1:
            raise ValueError(f"initial_prior must be in (0, 1), got {self.initial_prior!r}")
        if self.max_iter < 1:
            raise ValueError(f"max_iter must be >= 1, got {self.max_iter!r}")
        steps = StepProblem.build(self.features, demos, self.skip_idle_steps, self.model_termination)
        n_demos = steps.stacked.n_demos
        n_trusted = check_n_trusted(self.n_trusted, n_demos)
        if steps.n_policy_actions < 2:
            raise ValueError("the mixture needs at least two actions (the adversary takes the others)")
        prior = self.initial_prior if n_trusted is None else n_trusted / n_demos
        posterior = np.ones(n_demos)
        lam = None
        with single_blas_thread():
            for iteration in range(1, self.max_iter + 1):
                lam = steps.fit(posterior[steps.stacked.demo_index], alpha, lam0=lam)  # M-step: π
                new, log_likelihood = self._e_step(steps, lam, prior)
                if n_trusted is None:
                    prior = float(np.clip(new.mean(), 0.5 / n_demos, 1 - 0.5 / n_demos))  # M-step: ρ
                moved = np.max(np.abs(new - posterior))
                posterior = new
                if moved < self.tol:
                    break
        self.coef_ = lam
        self.weights_ = posterior
        self.prior_ = prior
        self.log_likelihood_ = log_likelihood
        self.n_iter_ = iteration
        self.steps_ = steps
        self.fit_seconds_ = time.perf_counter() - started
        return self

    @staticmethod
    def _e_step(steps: StepProblem, lam: np.ndarray, prior: float) -> tuple[np.ndarray, float]:
        """The posteriors r_d and the log-likelihood of the mixture at (λ, ρ)."""
        log_taken, _ = steps.step_log_proba(lam)
        pi = np.clip(np.exp(log_taken), _EPS, 1 - _EPS)
        log_expert = steps.demo_sums(np.log(pi))
        log_adversary = steps.demo_sums(np.log((1 - pi) / (steps.n_policy_actions - 1)))
        prior = min(max(prior, _EPS), 1 - _EPS)  # (M = D: every demonstration the expert's)
        a, b = np.log(prior) + log_expert, np.log1p(-prior) + log_adversary
        return expit(a - b), float(np.sum(np.logaddexp(a, b)))

    def _predict_proba(self, states: np.ndarray) -> np.ndarray:
        return self.steps_.predict_proba(self.coef_, states)
