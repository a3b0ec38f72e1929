"""The λ-step of R-MaxEnt: argmin_λ Λ(λ, w) for one fixed w (see :mod:`learners.loglinear`).

For fixed w, Λ(·, w) is a weighted multinomial logistic regression over the problem's
aggregated (state, action) rows: convex, and strictly so when α > 0. :func:`fit_lambda`
solves it by Newton's method with a backtracking line search for up to
:data:`NEWTON_MAX_FEATURES` features (on a :class:`Kernel`), by L-BFGS beyond.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg.lapack import dposv
from scipy.optimize import minimize

from learners.loglinear import LogLinearProblem


# Up to this many features the λ-step uses Newton's method (a K × K Hessian is cheap and it
# converges in a handful of steps); beyond it, L-BFGS.
NEWTON_MAX_FEATURES = 64


def fit_lambda(problem: LogLinearProblem, w: np.ndarray, n_trusted: float, alpha: float,
               lam0: np.ndarray | None = None, tol: float = 1e-8, max_iter: int = 2000) -> tuple[np.ndarray, int]:
    """argmin_λ Λ(λ, w) (convex; strictly when α > 0) and the iterations: Newton for small K, else L-BFGS."""
    x0 = np.zeros(problem.n_features) if lam0 is None else lam0
    if problem.n_features <= NEWTON_MAX_FEATURES:
        return _newton(problem, w, n_trusted, alpha, x0, tol, max_iter)
    result = minimize(problem.lambda_objective, x0, args=(w, n_trusted, alpha), jac=True, method="L-BFGS-B",
                      options={"maxiter": max_iter, "gtol": tol, "ftol": tol * 1e-4})
    return result.x, int(result.nit)


def _newton_step(hessian: np.ndarray, grad: np.ndarray) -> np.ndarray:
    """H⁻¹g by Cholesky (H is positive definite when α > 0), else by least squares."""
    _, step, info = dposv(hessian, grad)  # Cholesky solve in one LAPACK call
    if info == 0:
        return step
    return np.linalg.lstsq(hessian, grad, rcond=1e-12)[0]


def _newton(problem: LogLinearProblem, w: np.ndarray, n_trusted: float, alpha: float, lam: np.ndarray,
            tol: float, max_iter: int) -> tuple[np.ndarray, int]:
    """Newton's method with backtracking (Armijo) line search until ‖∇Λ‖∞ < tol.

    The Hessian is singular along directions the policy ignores (a constant added to every
    action's logit) when α = 0; the least-squares step leaves those directions alone.
    With α > 0 the Hessian is positive definite and the step is a plain linear solve.
    """
    kernel = Kernel(problem, w, n_trusted, alpha)
    value, grad, pi = kernel.evaluate(lam)
    for iteration in range(max_iter):
        if np.max(np.abs(grad)) < tol:
            return lam, iteration
        step = _newton_step(kernel.hessian(pi), grad)
        slope = grad @ step  # the squared Newton decrement: about twice the gain still possible
        if slope <= 1e-15 * (1.0 + abs(value)):  # below round-off: nothing left to gain
            return lam, iteration
        t = 1.0
        while True:
            candidate = lam - t * step
            new_value, new_grad, new_pi = kernel.evaluate(candidate)
            if new_value <= value - 1e-4 * t * slope or t < 1e-10:
                break
            t *= 0.5
        if t < 1e-10:
            return lam, iteration
        lam, value, grad, pi = candidate, new_value, new_grad, new_pi
    return lam, max_iter


class Kernel:
    """Λ(·, w), its gradient and Hessian for one fixed w: the sums of
    :meth:`LogLinearProblem.lambda_objective` and ``lambda_hessian``, with the row weights
    v = Cᵀw/M, v_u = Σ_a v_(u,a) and p = Σ_r v_r f_r computed once, not at every call:
    Λ = Σ_u v_u log z_u − pᵀλ + (α/2)‖λ‖², ∇Λ = Σ_(u,a) v_u π(a|s_u) f(s_u, a) − p + αλ.
    """

    def __init__(self, problem: LogLinearProblem, w: np.ndarray, n_trusted: float, alpha: float) -> None:
        self.features = problem.features  # (U, A, K)
        self.flat = self.features.reshape(-1, problem.n_features)  # rows (u, a)
        row_weights = problem.row_weights(w) / n_trusted
        self.state_weights = row_weights.sum(axis=1)  # v_u
        self.pull = row_weights.reshape(-1) @ self.flat  # p
        self.alpha = alpha

    def evaluate(self, lam: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """Λ(λ, w), ∇_λ Λ and π_λ (U, A)."""
        logits = (self.flat @ lam).reshape(self.features.shape[:2])
        largest = logits.max(axis=1, keepdims=True)
        exp = np.exp(logits - largest)
        total = exp.sum(axis=1, keepdims=True)
        value = self.state_weights @ (largest + np.log(total))[:, 0] - self.pull @ lam + 0.5 * self.alpha * lam @ lam
        pi = exp / total
        grad = (pi * self.state_weights[:, None]).reshape(-1) @ self.flat - self.pull + self.alpha * lam
        return float(value), grad, pi

    def hessian(self, pi: np.ndarray) -> np.ndarray:
        """Σ_u v_u Cov_π(·|s_u)[f(s_u, ·)] + αI, at the λ that gave ``pi``."""
        mass = (pi * self.state_weights[:, None]).reshape(-1, 1)
        mean = np.einsum("ua,uak->uk", pi, self.features)  # E_π[f(s_u, ·)], (U, K)
        hessian = (self.flat * mass).T @ self.flat - (mean * self.state_weights[:, None]).T @ mean
        hessian.flat[::len(hessian) + 1] += self.alpha
        return hessian
