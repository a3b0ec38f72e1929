"""Two solvers for the R-MaxEnt problem of Fig. 2 (see :mod:`learners.loglinear`).

Both receive ``build(w) -> (problem, fitted feature map)``: a feature map that depends on
the weights (a precedence graph of the trusted demonstrations) is rebuilt as w changes;
one that does not returns the same problem every time.

* :func:`solve_sqp` — the paper's method: SLSQP on (λ, w) jointly, analytic gradients,
  from λ = 0, w ≡ M/D. A local method on a non-convex problem.
* :func:`solve_alternating` — block-coordinate descent. Λ is linear in w, so for fixed λ
  the best w solves an LP over the capped simplex {Σw = M, 0 ≤ w ≤ 1}: weight 1 on the
  ⌊M⌋ best-explained demonstrations (largest ℓ_d), the remainder M − ⌊M⌋ on the next
  one (:func:`top_weights`). For fixed w, Λ is convex in λ (weighted multinomial logistic
  regression, L-BFGS). Each half-step can only lower Λ, w takes finitely many values,
  so with a fixed feature map it stops at a point where neither block can improve —
  and at the global optimum w is such a vertex too (a linear function over a polytope
  attains its minimum at a vertex), so min over λ of [−(1/M)·(sum of the M largest
  ℓ_d(λ)) + (α/2)‖λ‖²] is the whole problem. It restarts from w ≡ M/D (the MaxEnt
  fit) and from random subsets, keeps the lowest Λ, and then tries exchanging one of
  the worst-explained trusted demonstrations for one of the best-explained untrusted
  ones (a 1-swap local search, alternating again after each accepted swap): block
  coordinate descent alone can stop one swap short of the optimum.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np
from scipy.optimize import minimize

from learners.loglinear import LogLinearProblem

Builder = Callable[[np.ndarray], tuple[LogLinearProblem, Any]]


@dataclass(frozen=True)
class Solution:
    """A solver's answer: λ, w, Λ(λ, w), iterations, and the problem it was evaluated on."""

    lam: np.ndarray
    weights: np.ndarray
    objective: float
    n_iter: int
    problem: LogLinearProblem
    feature_map: Any


def top_weights(scores: np.ndarray, n_trusted: float) -> np.ndarray:
    """argmax_w w·scores over {Σw = M, 0 ≤ w ≤ 1}: 1 on the ⌊M⌋ highest scores, M − ⌊M⌋
    on the next; ties go to the lower index."""
    order = np.argsort(-scores, kind="stable")
    whole = int(np.floor(n_trusted + 1e-12))
    w = np.zeros(len(scores))
    w[order[:whole]] = 1.0
    if whole < len(scores):
        w[order[whole]] = n_trusted - whole
    return w


# Up to this many features the λ-step uses Newton's method (a K × K Hessian is cheap and it
# converges in a handful of steps); beyond it, L-BFGS.
NEWTON_MAX_FEATURES = 64


def fit_lambda(problem: LogLinearProblem, w: np.ndarray, n_trusted: float, alpha: float,
               lam0: np.ndarray | None = None, tol: float = 1e-8, max_iter: int = 2000) -> tuple[np.ndarray, int]:
    """argmin_λ Λ(λ, w) (convex; strictly when α > 0): Newton for small K, else L-BFGS."""
    x0 = np.zeros(problem.n_features) if lam0 is None else lam0
    if problem.n_features <= NEWTON_MAX_FEATURES:
        return _newton(problem, w, n_trusted, alpha, x0, tol, max_iter)
    result = minimize(problem.lambda_objective, x0, args=(w, n_trusted, alpha), jac=True, method="L-BFGS-B",
                      options={"maxiter": max_iter, "gtol": tol, "ftol": tol * 1e-4})
    return result.x, int(result.nit)


def _newton(problem: LogLinearProblem, w: np.ndarray, n_trusted: float, alpha: float, lam: np.ndarray,
            tol: float, max_iter: int) -> tuple[np.ndarray, int]:
    """Newton's method with backtracking (Armijo) line search until ‖∇Λ‖∞ < tol.

    The Hessian is singular along directions the policy ignores (a constant added to every
    action's logit) when α = 0; the least-squares step leaves those directions alone.
    """
    value, grad = problem.lambda_objective(lam, w, n_trusted, alpha)
    for iteration in range(max_iter):
        if np.max(np.abs(grad)) < tol:
            return lam, iteration
        hessian = problem.lambda_hessian(lam, w, n_trusted, alpha)
        step = np.linalg.lstsq(hessian, grad, rcond=1e-12)[0]
        slope = grad @ step
        if slope <= 0:  # numerically flat: no descent left
            return lam, iteration
        t = 1.0
        while True:
            candidate = lam - t * step
            new_value, new_grad = problem.lambda_objective(candidate, w, n_trusted, alpha)
            if new_value <= value - 1e-4 * t * slope or t < 1e-10:
                break
            t *= 0.5
        if t < 1e-10:
            return lam, iteration
        lam, value, grad = candidate, new_value, new_grad
    return lam, max_iter


def random_starts(n_demos: int, n_trusted: float, n_random: int, rng: np.random.Generator) -> list[np.ndarray]:
    """w ≡ M/D, then ``n_random`` random vertices of the capped simplex."""
    starts = [np.full(n_demos, n_trusted / n_demos)]
    starts += [top_weights(rng.random(n_demos), n_trusted) for _ in range(n_random)]
    return starts


def _alternate(build: Builder, w: np.ndarray, n_trusted: float, alpha: float, max_iter: int,
               tol: float, lam0: np.ndarray | None = None) -> Solution:
    """Block-coordinate descent from ``w``: λ-step, w-step, until w repeats.

    With a fixed feature map Λ falls at every step and the loop ends at a fixed point
    (w is the best response to λ and λ to w). A map rebuilt from w can make the path
    cycle (the graph changes w, w changes the graph back); a w seen before ends it there.
    ``lam0`` warm-starts the first λ-step (it must fit ``build(w)``'s features).
    """
    problem, feature_map = build(w)
    lam, _ = fit_lambda(problem, w, n_trusted, alpha, lam0, tol)
    seen = {w.tobytes()}
    n_iter = 0
    while n_iter < max_iter:
        n_iter += 1
        w_next = top_weights(problem.demo_loglik(lam), n_trusted)
        if w_next.tobytes() in seen:
            break
        w = w_next
        seen.add(w.tobytes())
        next_problem, feature_map = build(w)
        warm = lam if next_problem is problem else None  # a rebuilt map has other features
        problem = next_problem
        lam, _ = fit_lambda(problem, w, n_trusted, alpha, warm, tol)
    return Solution(lam, w, problem.objective(lam, w, n_trusted, alpha), n_iter, problem, feature_map)


def solve_alternating(build: Builder, starts: Sequence[np.ndarray], n_trusted: float, alpha: float,
                      max_iter: int = 50, tol: float = 1e-8, n_swap_candidates: int = 5) -> Solution:
    """Alternate the LP in w and the logistic regression in λ from each start, keep the best,
    then polish it by 1-swaps among ``n_swap_candidates`` demonstrations on each side, with
    the best start's feature map held fixed (the polish solves Fig. 2 for that map)."""
    best: Solution | None = None
    for w0 in starts:
        solution = _alternate(build, w0, n_trusted, alpha, max_iter, tol)
        if best is None or solution.objective < best.objective - 1e-12:
            best = solution
    assert best is not None
    frozen: Builder = lambda w: (best.problem, best.feature_map)  # noqa: E731 - swaps keep the best map
    return _swap_search(frozen, best, n_trusted, alpha, max_iter, tol, n_swap_candidates)


def _swap_search(build: Builder, solution: Solution, n_trusted: float, alpha: float, max_iter: int, tol: float,
                 n_candidates: int) -> Solution:
    """First-improvement 1-swap search: trust one more of the best-explained untrusted
    demonstrations instead of one of the worst-explained trusted ones, while Λ falls."""
    total_iter = solution.n_iter
    improved = True
    while improved and n_candidates > 0:
        improved = False
        scores, w = solution.problem.demo_loglik(solution.lam), solution.weights
        trusted, untrusted = np.flatnonzero(w == 1.0), np.flatnonzero(w == 0.0)
        worst_in = trusted[np.argsort(scores[trusted], kind="stable")][:n_candidates]
        best_out = untrusted[np.argsort(-scores[untrusted], kind="stable")][:n_candidates]
        for i in worst_in:
            for j in best_out:
                swapped = w.copy()
                swapped[i], swapped[j] = 0.0, 1.0
                candidate = _alternate(build, swapped, n_trusted, alpha, max_iter, tol, solution.lam)
                total_iter += candidate.n_iter
                if candidate.objective < solution.objective - 1e-12:
                    solution, improved = candidate, True
                    break
            if improved:
                break
    return Solution(solution.lam, solution.weights, solution.objective, total_iter, solution.problem,
                    solution.feature_map)


def solve_sqp(build: Builder, n_demos: int, n_trusted: float, alpha: float, max_iter: int = 500,
              tol: float = 1e-10, max_rebuilds: int = 5) -> Solution:
    """SLSQP on x = [λ, w] with the bounds 0 ≤ w ≤ 1 and Σw = M (the paper's method).

    When the feature map depends on w, it is rebuilt from the solution's weights and the
    problem solved again from there, until the map stops changing.
    """
    w = np.full(n_demos, n_trusted / n_demos)
    problem, feature_map = build(w)
    total_iter = 0
    for rebuild in range(max_rebuilds):
        k = problem.n_features
        constraint = {"type": "eq", "fun": lambda x: np.sum(x[k:]) - n_trusted,
                      "jac": lambda x: np.r_[np.zeros(k), np.ones(n_demos)]}
        result = minimize(problem.joint_objective, np.r_[np.zeros(k), w], args=(n_trusted, alpha), jac=True,
                          method="SLSQP", bounds=[(None, None)] * k + [(0.0, 1.0)] * n_demos,
                          constraints=[constraint], options={"maxiter": max_iter, "ftol": tol})
        total_iter += int(result.nit)
        lam, w = result.x[:k], np.clip(result.x[k:], 0.0, 1.0)
        next_problem, next_map = build(w)
        if next_problem is problem or rebuild == max_rebuilds - 1:
            break
        problem, feature_map = next_problem, next_map
    return Solution(lam, w, problem.objective(lam, w, n_trusted, alpha), total_iter, problem, feature_map)
