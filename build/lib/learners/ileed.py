"""ILEED: imitation learning by estimating the expertise of demonstrators (Beliaev et al., ICML 2022).

Demonstrator i at state s acts optimally with probability σ_i(s), its *expertise*, and
otherwise errs, spreading its error over the actions the optimal policy does not favour:

    p_i(a | s) = σ_i(s) π(a|s) + (1 − σ_i(s)) (1 − π(a|s)) / (A − 1),
    σ_i(s)     = sigmoid(⟨x(s), ω_i⟩),

the paper's discrete-action model (its "IRT" loss). π is the optimal policy, here
log-linear, π_λ(a|s) ∝ exp(λ·f(s,a)) on a feature map f as for R-MaxEnt; x(s) = [s, 1] is
the state embedding (the paper learns one with a network; a linear embedding of the
state is the same model with a fixed featurizer) and ω_i (d + 1 numbers) the embedding of
demonstrator i. λ and ω are fitted jointly by maximum likelihood over all steps n,

    min_{λ, Ω}  -(1/N) Σ_n log p_{i(n)}(a_n | s_n) + (α/2)‖λ‖² + (β/2)‖Ω‖²,

by L-BFGS with analytic gradients, from the MaxEnt fit (λ) and σ ≡ ``initial_expertise``
(Ω: the bias only). Non-convex: a demonstrator who always errs could also be explained
by an inverted π; the start at high expertise picks the majority's reading.
A demonstration's trust (``weights_``) is its demonstrator's mean expertise over its states.
"""

from __future__ import annotations

import time
from typing import Any, Hashable, Sequence

import numpy as np
from scipy.optimize import minimize
from scipy.special import expit

from learners.demos import Demo
from learners.estimator import DemoEstimator, check_groups
from learners.stepwise import StepProblem, check_alpha
from learners.threads import single_blas_thread

_EPS = 1e-12


class ILEED(DemoEstimator):
    """ILEED for discrete actions (see the module docstring).

    Parameters: ``features`` (a feature map, copied; e.g. ``StateActionFeatures(n_actions)``),
    ``alpha`` (L2 on λ), ``beta`` (L2 on the demonstrator embeddings ω), ``initial_expertise``
    (σ at the start, in (0, 1)), ``skip_idle_steps``, ``model_termination`` (as for
    :class:`learners.RMaxEnt`), ``max_iter`` (L-BFGS), ``random_state`` (unused: the fit is
    deterministic; kept for a uniform protocol).

    ``fit(demos, groups)``: ``groups`` names each demonstration's demonstrator (e.g. the
    participant); ``None`` makes each demonstration its own demonstrator.
    Attributes after ``fit``: ``coef_`` (λ), ``omega_`` (G, d + 1), ``groups_`` (each
    demonstration's demonstrator index), ``expertise_`` (per step of the fitted steps),
    ``weights_``, ``objective_``, ``n_iter_``, ``fit_seconds_``.
    """

    def __init__(self, features: Any, alpha: float = 1e-2, beta: float = 1e-2, initial_expertise: float = 0.9,
                 skip_idle_steps: bool = False, model_termination: bool = False, max_iter: int = 500,
                 random_state: int = 0) -> None:
        self.features = features
        self.alpha = alpha
        self.beta = beta
        self.initial_expertise = initial_expertise
        self.skip_idle_steps = skip_idle_steps
        self.model_termination = model_termination
        self.max_iter = max_iter
        self.random_state = random_state

    def fit(self, demos: Sequence[Demo], groups: Sequence[Hashable] | None = None) -> "ILEED":
        started = time.perf_counter()
        alpha, beta = check_alpha(self.alpha), check_alpha(self.beta, "beta")
        if not 0 < self.initial_expertise < 1:
            raise ValueError(f"initial_expertise must be in (0, 1), got {self.initial_expertise!r}")
        steps = StepProblem.build(self.features, demos, self.skip_idle_steps, self.model_termination)
        group_of_demo = check_groups(groups, steps.stacked.n_demos)
        if steps.n_policy_actions < 2:
            raise ValueError("ILEED needs at least two actions (errors go to the other actions)")
        with single_blas_thread():
            lam0 = steps.fit(np.ones(steps.n_steps), alpha)
            n_groups = int(group_of_demo.max()) + 1
            x = np.hstack([steps.stacked.states, np.ones((steps.n_steps, 1))])  # x(s_n) = [s_n, 1]
            group = group_of_demo[steps.stacked.demo_index]
            omega0 = np.zeros((n_groups, x.shape[1]))
            omega0[:, -1] = np.log(self.initial_expertise / (1 - self.initial_expertise))
            objective = _Objective(steps, x, group, n_groups, alpha, beta)
            result = minimize(objective, np.concatenate([lam0, omega0.ravel()]), jac=True, method="L-BFGS-B",
                              options={"maxiter": self.max_iter, "gtol": 1e-7})
        n_features = steps.problem.n_features
        self.coef_ = result.x[:n_features]
        self.omega_ = result.x[n_features:].reshape(n_groups, -1)
        self.groups_ = group_of_demo
        self.expertise_ = expit(np.sum(x * self.omega_[group], axis=1))
        self.weights_ = steps.demo_sums(self.expertise_) / steps.stacked.lengths
        self.objective_ = float(result.fun)
        self.n_iter_ = int(result.nit)
        self.steps_ = steps
        self.fit_seconds_ = time.perf_counter() - started
        return self

    def _predict_proba(self, states: np.ndarray) -> np.ndarray:
        return self.steps_.predict_proba(self.coef_, states)


class _Objective:
    """The negative mean log-likelihood of ILEED's model plus the L2 terms, and its gradient.

    With π_n = π(a_n|s_n), q_n = (1 − π_n)/(A − 1) and p_n = σ_n π_n + (1 − σ_n) q_n:
    ∂log p_n/∂λ = (σ_n − (1 − σ_n)/(A − 1)) π_n (f(s_n, a_n) − E_π f(s_n, ·)) / p_n and
    ∂log p_n/∂ω_i = [i = i(n)] (π_n − q_n) σ_n (1 − σ_n) x(s_n) / p_n.
    """

    def __init__(self, steps: StepProblem, x: np.ndarray, group: np.ndarray, n_groups: int, alpha: float,
                 beta: float) -> None:
        self.steps, self.x, self.group, self.n_groups = steps, x, group, n_groups
        self.alpha, self.beta = alpha, beta
        self.n_features = steps.problem.n_features
        self.n_actions = steps.n_policy_actions
        features = steps.problem.features  # (U, A, K)
        self.taken = features[steps.state_index, steps.stacked.actions]  # f(s_n, a_n), (N, K)
        self.features = features

    def __call__(self, params: np.ndarray) -> tuple[float, np.ndarray]:
        lam = params[:self.n_features]
        omega = params[self.n_features:].reshape(self.n_groups, -1)
        log_taken, log_pi = self.steps.step_log_proba(lam)
        pi_n = np.exp(log_taken)
        sigma = expit(np.sum(self.x * omega[self.group], axis=1))
        other = 1.0 / (self.n_actions - 1)
        q_n = (1 - pi_n) * other
        p_n = np.maximum(sigma * pi_n + (1 - sigma) * q_n, _EPS)
        n = len(p_n)
        value = -np.sum(np.log(p_n)) / n + 0.5 * self.alpha * lam @ lam + 0.5 * self.beta * np.sum(omega ** 2)
        mean_f = np.einsum("ua,uak->uk", np.exp(log_pi), self.features)[self.steps.state_index]  # E_π f, (N, K)
        coef = (sigma - (1 - sigma) * other) * pi_n / p_n
        grad_lam = -(coef @ (self.taken - mean_f)) / n + self.alpha * lam
        coef_omega = (pi_n - q_n) * sigma * (1 - sigma) / p_n
        grad_omega = np.zeros_like(omega)
        np.add.at(grad_omega, self.group, coef_omega[:, None] * self.x)
        grad_omega = -grad_omega / n + self.beta * omega
        return float(value), np.concatenate([grad_lam, grad_omega.ravel()])
