"""The λ-step of R-MaxEnt: argmin_λ Λ(λ, w) for one fixed w (see :mod:`learners.loglinear`).

For fixed w, Λ(·, w) is a weighted multinomial logistic regression over the problem's
aggregated (state, action) rows: convex, and strictly so when α > 0. :func:`solve_lambda`
solves it by Newton's method with a backtracking line search for up to
:data:`NEWTON_MAX_FEATURES` features, by L-BFGS beyond; the Newton iterations evaluate Λ,
its gradient and its Hessian through a :class:`Kernel` on the rows laid out action-major
(:func:`action_major`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.linalg.lapack import dposv
from scipy.optimize import minimize

from learners.loglinear import LogLinearProblem


# Up to this many features the λ-step uses Newton's method (a K × K Hessian is cheap and it
# converges in a handful of steps); beyond it, L-BFGS.
NEWTON_MAX_FEATURES = 64


@dataclass(frozen=True)
class LambdaFit:
    """λ = argmin Λ(·, w) as a λ-step found it: iterations, and (Newton) its kernel and the
    masses at λ, from which the Hessian at λ costs one more product."""

    lam: np.ndarray
    n_iter: int
    kernel: "Kernel | None" = None
    mass: np.ndarray | None = None

    def hessian(self, problem: LogLinearProblem, w: np.ndarray, n_trusted: float, alpha: float) -> np.ndarray:
        """∇²_λ Λ(λ, w)."""
        if self.kernel is not None:
            return self.kernel.hessian(self.mass)
        return problem.lambda_hessian(self.lam, w, n_trusted, alpha)


def fit_lambda(problem: LogLinearProblem, w: np.ndarray, n_trusted: float, alpha: float,
               lam0: np.ndarray | None = None, tol: float = 1e-8, max_iter: int = 2000) -> tuple[np.ndarray, int]:
    """argmin_λ Λ(λ, w) (convex; strictly when α > 0): Newton for small K, else L-BFGS."""
    fit = solve_lambda(problem, w, n_trusted, alpha, lam0, tol, max_iter)
    return fit.lam, fit.n_iter


def solve_lambda(problem: LogLinearProblem, w: np.ndarray, n_trusted: float, alpha: float,
                lam0: np.ndarray | None = None, tol: float = 1e-8, max_iter: int = 2000) -> LambdaFit:
    x0 = np.zeros(problem.n_features) if lam0 is None else lam0
    if problem.n_features <= NEWTON_MAX_FEATURES:
        return _newton(problem, w, n_trusted, alpha, x0, tol, max_iter)
    result = minimize(problem.lambda_objective, x0, args=(w, n_trusted, alpha), jac=True, method="L-BFGS-B",
                      options={"maxiter": max_iter, "gtol": tol, "ftol": tol * 1e-4})
    return LambdaFit(result.x, int(result.nit))


def _newton_step(hessian: np.ndarray, grad: np.ndarray) -> np.ndarray:
    """H⁻¹g by Cholesky (H is positive definite when α > 0), else by least squares."""
    _, step, info = dposv(hessian, grad)  # Cholesky solve in one LAPACK call
    if info == 0:
        return step
    return np.linalg.lstsq(hessian, grad, rcond=1e-12)[0]


def _newton(problem: LogLinearProblem, w: np.ndarray, n_trusted: float, alpha: float, lam: np.ndarray,
            tol: float, max_iter: int) -> LambdaFit:
    """Newton's method with backtracking (Armijo) line search until ‖∇Λ‖∞ < tol.

    The Hessian is singular along directions the policy ignores (a constant added to every
    action's logit) when α = 0; the least-squares step leaves those directions alone.
    With α > 0 the Hessian is positive definite and the step is a plain linear solve.
    The row weights v = Cᵀw are computed once per call (:class:`Kernel`).
    """
    kernel = Kernel(problem, w, n_trusted, alpha)
    value, grad, mass = kernel.evaluate(lam)
    for iteration in range(max_iter):
        if np.max(np.abs(grad)) < tol:
            return LambdaFit(lam, iteration, kernel, mass)
        step = _newton_step(kernel.hessian(mass), grad)
        slope = grad @ step  # the squared Newton decrement: about twice the gain still possible
        if slope <= 1e-15 * (1.0 + abs(value)):  # below round-off: nothing left to gain
            return LambdaFit(lam, iteration, kernel, mass)
        t = 1.0
        while True:
            candidate = lam - t * step
            new_value, new_grad, new_mass = kernel.evaluate(candidate)
            if new_value <= value - 1e-4 * t * slope or t < 1e-10:
                break
            t *= 0.5
        if t < 1e-10:
            return LambdaFit(lam, iteration, kernel, mass)
        lam, value, grad, mass = candidate, new_value, new_grad, new_mass
    return LambdaFit(lam, max_iter, kernel, mass)


class Kernel:
    """Λ(·, w), its gradient and Hessian for one fixed w (the same numbers as
    :meth:`LogLinearProblem.lambda_objective` and ``lambda_hessian``, without their per-call
    set-up), on the problem's rows held action-major (:class:`ActionMajor`): the per-state
    max and sum over the few actions are then reductions over the first axis, which numpy
    vectorises along the states (over a short last axis it is several times slower).

    With θ = Fλ (the logits), log z_u = log Σ_a exp θ_(a,u), v = Cᵀw/M and v_u = Σ_a v_(a,u):
    Λ = Σ_u v_u log z_u − pᵀλ + (α/2)‖λ‖², p = Σ_r v_r f_r fixed for the kernel, and
    ∇Λ = Σ_r m_r f_r − p + αλ with the masses m_(a,u) = v_u π(a|s_u), all a product or two.
    """

    def __init__(self, problem: LogLinearProblem, w: np.ndarray, n_trusted: float, alpha: float) -> None:
        row_weights = problem.row_weights(w)
        state_weights = row_weights.sum(axis=1)
        self.layout = layout = action_major(problem, state_weights > 0)
        if layout.states is not None:
            row_weights, state_weights = row_weights[layout.states], state_weights[layout.states]
        self.n_actions, self.n_states, self.n_features = layout.features.shape
        self.flat = layout.flat
        self.state_weights = state_weights / n_trusted  # v_u
        self.pull = (row_weights.T.reshape(-1) / n_trusted) @ self.flat  # p
        visited = self.state_weights > 0
        self.inverse_root_weights = np.zeros(self.n_states)  # 1/√v_u (0 where v_u = 0)
        self.inverse_root_weights[visited] = 1.0 / np.sqrt(self.state_weights[visited])
        self.alpha = alpha

    def evaluate(self, lam: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """Λ(λ, w), ∇_λ Λ and the masses m (A, U)."""
        logits = (self.flat @ lam).reshape(self.n_actions, self.n_states)
        largest = logits.max(axis=0)
        exp = np.exp(logits - largest)
        total = exp.sum(axis=0)
        value = self.state_weights @ (largest + np.log(total)) - self.pull @ lam + 0.5 * self.alpha * (lam @ lam)
        mass = exp * (self.state_weights / total)
        grad = mass.reshape(-1) @ self.flat - self.pull + self.alpha * lam
        return float(value), grad, mass

    def hessian(self, mass: np.ndarray) -> np.ndarray:
        """Σ_u v_u Cov_{π(·|s_u)}[f(s_u, ·)] + αI: the second moment Σ_r m_r f_r f_rᵀ less
        Σ_u ν_u ν_uᵀ / v_u, ν_u = Σ_a m_(a,u) f(s_u, a) = v_u E_π[f(s_u, ·)]."""
        layout, k = self.layout, self.n_features
        if layout.pairs is None:
            second = (self.flat * mass.reshape(-1, 1)).T @ self.flat
            nu = (mass[:, :, None] * layout.features).sum(axis=0)  # (U, K)
        else:
            rows, index, values = layout.pairs
            flat_mass = mass.reshape(-1)
            second = np.bincount(index, weights=flat_mass[rows] * values, minlength=k * k).reshape(k, k)
            rows, index, values = layout.entries
            nu = np.bincount(index, weights=flat_mass[rows] * values, minlength=self.n_states * k).reshape(
                self.n_states, k)
        centred = nu * self.inverse_root_weights[:, None]
        hessian = second - centred.T @ centred
        hessian.flat[::k + 1] += self.alpha
        return hessian


# The sparse second moment is used while the rows' non-zero products number at most this
# fraction of the dense product's R·K² (beyond it BLAS is faster), and only for more than
# SPARSE_MIN_FEATURES features (for fewer the dense one costs next to nothing, and the pairs
# cost more to list than they save).
SPARSE_PRODUCTS_MAX = 0.125
SPARSE_MIN_FEATURES = 16
# The kernel leaves out the states no trusted demonstration visits (v_u = 0: they add
# nothing to Λ(·, w)) when they are at least this fraction of all; for fewer, working on
# all states saves building (and caching) the layout of another subset.
UNVISITED_SUBSET_MIN = 0.25


@dataclass(frozen=True)
class ActionMajor:
    """A problem's features laid out for the kernel: ``features`` (A, U', K) over the
    states ``states`` (indices; ``None``: all U), ``flat`` its rows (a, u) as (A·U', K);
    for sparse features (a precedence graph's: a few non-zeros per row) also ``entries``,
    each non-zero f_rk of a row r = (a, u) as (r, u·K + k, f_rk), and ``pairs``, each pair
    of non-zeros f_rp, f_rq of a row as (r, p·K + q, f_rp f_rq): the Hessian's sums over
    rows are then ``bincount``s over these (``None`` when the features are too dense)."""

    features: np.ndarray
    flat: np.ndarray
    states: np.ndarray | None
    entries: tuple[np.ndarray, np.ndarray, np.ndarray] | None
    pairs: tuple[np.ndarray, np.ndarray, np.ndarray] | None

    @cached_property
    def gradient_bound(self) -> float:
        """G = max over states u and actions a, a' of ‖f(s_u, a) − f(s_u, a')‖: a bound on
        ‖∇ℓ_d(λ)‖ = ‖Σ_(u,a) C_d,(u,a) (f(s_u, a) − E_π[f(s_u, ·)])‖ for every d and λ
        (C's rows sum to 1, and E_π[f(s_u, ·)] is a mean of the f(s_u, a'))."""
        by_state = self.features.transpose(1, 0, 2)  # (U', A, K)
        gram = by_state @ by_state.transpose(0, 2, 1)  # f(s_u, a)·f(s_u, a'), (U', A, A)
        norms = np.diagonal(gram, axis1=1, axis2=2)
        squared = norms[:, :, None] + norms[:, None, :] - 2.0 * gram
        return float(np.sqrt(max(float(squared.max()), 0.0))) * (1 + 1e-9)  # (1 + 1e-9): for round-off

    @cached_property
    def flat_t(self) -> np.ndarray:
        """``flat`` transposed, contiguous (K, A·U'): λ's of several fits times it give their logits."""
        return np.ascontiguousarray(self.flat.T)


def action_major(problem: LogLinearProblem, visited: np.ndarray) -> ActionMajor:
    """The layout of ``problem``'s features on all states, or on the ``visited`` ones when
    many are not (:data:`UNVISITED_SUBSET_MIN`); cached on the problem."""
    cache = problem.__dict__.setdefault("action_major", {})
    subset = np.count_nonzero(~visited) >= UNVISITED_SUBSET_MIN * len(visited)
    key = visited.tobytes() if subset else None
    if key not in cache:
        states = np.flatnonzero(visited) if subset else None
        features = np.ascontiguousarray((problem.features if states is None else problem.features[states])
                                        .transpose(1, 0, 2))
        n_actions, n_states, k = features.shape
        flat = features.reshape(-1, k)
        rows, cols = np.nonzero(flat) if k > SPARSE_MIN_FEATURES else (None, None)
        per_row = None if rows is None else np.bincount(rows, minlength=len(flat))
        if per_row is None or int(per_row @ per_row) > SPARSE_PRODUCTS_MAX * flat.size * k:
            cache[key] = ActionMajor(features, flat, states, None, None)
        else:
            values = flat[rows, cols]
            row_start = np.cumsum(per_row) - per_row
            reach = per_row[rows]  # each non-zero pairs with every non-zero of its row
            left = np.repeat(np.arange(len(rows)), reach)
            right = row_start[rows[left]] + (np.arange(len(left)) - np.repeat(np.cumsum(reach) - reach, reach))
            cache[key] = ActionMajor(features, flat, states, (rows, (rows % n_states) * k + cols, values),
                                      (rows[left], cols[left] * k + cols[right], values[left] * values[right]))
    return cache[key]

