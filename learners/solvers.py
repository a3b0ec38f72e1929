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
  regression: Newton's method, L-BFGS for large K). Each half-step can only lower Λ and
  w takes finitely many values, so with a fixed feature map it stops at a point where
  neither block can improve —
  and at the global optimum w is such a vertex too (a linear function over a polytope
  attains its minimum at a vertex), so min over λ of [−(1/M)·(sum of the M largest
  ℓ_d(λ)) + (α/2)‖λ‖²] is the whole problem. It restarts from w ≡ M/D (the MaxEnt
  fit) and from random subsets, keeps the lowest Λ, and then searches the 1-swap
  neighbourhood (trust j instead of i): block-coordinate descent alone can stop one
  swap short of the optimum. Each swap is screened with a second-order model of its
  effect — at the λ-optimum ∇_λΛ = 0, so after the swap the gradient is
  g = (∇ℓ_i − ∇ℓ_j)/M and refitting λ gains about ½ gᵀH⁻¹g, for a predicted change
  ΔΛ ≈ (ℓ_i − ℓ_j)/M − ½ gᵀH⁻¹g — and only the most promising few are solved exactly
  (alternating again from each accepted swap). With a map rebuilt from w, Λ of
  different starts is compared across their maps: a heuristic, not a descent.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np
from scipy.linalg import cho_factor, cho_solve
from scipy.linalg.lapack import dposv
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


def _newton_step(hessian: np.ndarray, grad: np.ndarray) -> np.ndarray:
    """H⁻¹g by Cholesky (H is positive definite when α > 0), else by least squares."""
    try:
        return cho_solve(cho_factor(hessian), grad)
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(hessian, grad, rcond=1e-12)[0]


def _newton(problem: LogLinearProblem, w: np.ndarray, n_trusted: float, alpha: float, lam: np.ndarray,
            tol: float, max_iter: int) -> tuple[np.ndarray, int]:
    """Newton's method with backtracking (Armijo) line search until ‖∇Λ‖∞ < tol.

    The Hessian is singular along directions the policy ignores (a constant added to every
    action's logit) when α = 0; the least-squares step leaves those directions alone.
    With α > 0 the Hessian is positive definite and the step is a plain linear solve.
    Works on the states the trusted demonstrations visit only (v_u > 0: the others add
    nothing to Λ(·, w)), with the row weights v = Cᵀw computed once per call.
    """
    kernel = _Kernel(problem, w, n_trusted, alpha)
    value, grad, pi = kernel.evaluate(lam)
    for iteration in range(max_iter):
        if np.max(np.abs(grad)) < tol:
            return lam, iteration
        hessian = kernel.hessian(pi)
        if alpha > 0:
            _, step, info = dposv(hessian, grad)  # Cholesky solve in one LAPACK call
            if info != 0:
                step = _newton_step(hessian, grad)
        else:
            step = _newton_step(hessian, grad)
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


class _Kernel:
    """Λ(·, w), its gradient and Hessian for one fixed w, on the visited states only
    (the same numbers as :meth:`LogLinearProblem.lambda_objective` and ``lambda_hessian``,
    without their per-call set-up). Rows are held action-major, (A, U): the per-state max
    and sum over the few actions are then reductions over the first axis, which numpy
    vectorises along the states (over a short last axis it is several times slower).
    Sparse features (a precedence graph's: a few non-zeros per row) get the Hessian's
    second moment Σ_r m_r f_r f_rᵀ from the products of each row's non-zeros, summed by
    ``bincount`` (:func:`_action_major`)."""

    def __init__(self, problem: LogLinearProblem, w: np.ndarray, n_trusted: float, alpha: float) -> None:
        row_weights = problem.row_weights(w)
        state_weights = row_weights.sum(axis=1)
        visited = state_weights > 0
        self.features, self.products = _action_major(problem, visited)  # (A, U, K)
        self.n_actions, self.n_states, self.n_features = self.features.shape
        self.flat = self.features.reshape(-1, self.n_features)
        if not visited.all():
            row_weights, state_weights = row_weights[visited], state_weights[visited]
        self.row_weights, self.state_weights = np.ascontiguousarray(row_weights.T), state_weights
        self.n_trusted, self.alpha = n_trusted, alpha
        self.identity_alpha = alpha * np.eye(self.n_features)

    def evaluate(self, lam: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """Λ(λ, w), ∇_λ Λ and π_λ (A, U)."""
        logits = (self.flat @ lam).reshape(self.n_actions, self.n_states)
        logits -= logits.max(axis=0)
        exp = np.exp(logits)
        total = exp.sum(axis=0)
        log_pi = logits - np.log(total)
        value = -np.vdot(self.row_weights, log_pi) / self.n_trusted + 0.5 * self.alpha * (lam @ lam)
        pi = exp / total
        residual = self.row_weights - self.state_weights * pi
        grad = -(residual.reshape(-1) @ self.flat) / self.n_trusted + self.alpha * lam
        return float(value), grad, pi

    def hessian(self, pi: np.ndarray) -> np.ndarray:
        mass = (self.state_weights * pi).reshape(-1)
        k = self.n_features
        if self.products is None:
            second = (self.flat * mass[:, None]).T @ self.flat
        else:
            rows, index, values = self.products
            second = np.bincount(index, weights=mass[rows] * values, minlength=k * k).reshape(k, k)
        mean = (pi[:, :, None] * self.features).sum(axis=0)  # E_π[f(s_u, ·)], (U, K)
        hessian = (second - (mean * self.state_weights[:, None]).T @ mean) / self.n_trusted
        return hessian + self.identity_alpha


# The sparse second moment is used while the rows' non-zero products number at most this
# fraction of the dense product's R·K² (beyond it BLAS is faster).
SPARSE_PRODUCTS_MAX = 0.125


def _action_major(problem: LogLinearProblem, visited: np.ndarray) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
    """The visited states' features action-major, (A, U_visited, K), and for their rows
    (a, u) every pair of non-zeros f_rp, f_rq of a row as (r, p·K + q, f_rp f_rq), or
    ``None`` for the pairs when the features are too dense for them. Cached on the problem
    per visited set."""
    cache = problem.__dict__.setdefault("_action_major", {})
    key = visited.tobytes()
    if key not in cache:
        features = problem.features if visited.all() else problem.features[visited]
        features = np.ascontiguousarray(features.transpose(1, 0, 2))
        flat = features.reshape(-1, problem.n_features)
        rows, cols = np.nonzero(flat)
        per_row = np.bincount(rows, minlength=len(flat))
        n_products = int(per_row @ per_row)
        if n_products > SPARSE_PRODUCTS_MAX * flat.size * problem.n_features:
            cache[key] = features, None
        else:
            row_start = np.cumsum(per_row) - per_row
            reach = per_row[rows]  # each non-zero pairs with every non-zero of its row
            left = np.repeat(np.arange(len(rows)), reach)
            right = row_start[rows[left]] + (np.arange(len(left)) - np.repeat(np.cumsum(reach) - reach, reach))
            values = flat[rows, cols]
            cache[key] = features, (rows[left], cols[left] * problem.n_features + cols[right],
                                    values[left] * values[right])
    return cache[key]


def random_starts(n_demos: int, n_trusted: float, n_random: int, rng: np.random.Generator) -> list[np.ndarray]:
    """w ≡ M/D, then ``n_random`` random vertices of the capped simplex."""
    starts = [np.full(n_demos, n_trusted / n_demos)]
    starts += [top_weights(rng.random(n_demos), n_trusted) for _ in range(n_random)]
    return starts


class _Fits:
    """The λ-steps solved so far, by (problem, w): with α > 0 each has a unique answer, so a
    start whose path meets another's (the same w on the same map) reuses its λ and w-step
    instead of solving them again. With α = 0 nothing is kept (where Newton starts may
    decide which minimiser it finds)."""

    def __init__(self, alpha: float) -> None:
        self.enabled = alpha > 0
        self.known: dict[tuple[int, bytes], tuple[LogLinearProblem, np.ndarray, np.ndarray]] = {}

    def fit(self, problem: LogLinearProblem, w: np.ndarray, n_trusted: float, alpha: float,
            lam0: np.ndarray | None, tol: float) -> tuple[np.ndarray, np.ndarray]:
        """λ = argmin Λ(·, w) and the w-step after it, top_weights(ℓ(λ))."""
        key = (id(problem), w.tobytes())
        hit = self.known.get(key) if self.enabled else None
        if hit is not None and hit[0] is problem:
            return hit[1], hit[2]
        lam, _ = fit_lambda(problem, w, n_trusted, alpha, lam0, tol)
        w_next = top_weights(problem.demo_loglik(lam), n_trusted)
        if self.enabled:
            self.known[key] = (problem, lam, w_next)
        return lam, w_next


def _alternate(build: Builder, w: np.ndarray, n_trusted: float, alpha: float, max_iter: int,
               tol: float, lam0: np.ndarray | None = None, warm_from: Solution | None = None,
               fits: _Fits | None = None) -> Solution:
    """Block-coordinate descent from ``w``: λ-step, w-step, until w repeats.

    With a fixed feature map Λ falls at every step and the loop ends at a fixed point
    (w is the best response to λ and λ to w). A map rebuilt from w can make the path
    cycle (the graph changes w, w changes the graph back); a w seen before ends it there.
    ``lam0`` warm-starts the first λ-step (it must fit ``build(w)``'s features); so does
    ``warm_from``'s λ where :func:`_can_warm` allows (where Newton starts then only changes
    how fast it gets to the unique minimiser); a rebuilt map's λ-step starts from the
    previous λ likewise.
    """
    problem, feature_map = build(w)
    if lam0 is None and warm_from is not None and _can_warm(warm_from.problem, problem, alpha):
        lam0 = warm_from.lam
    fits = _Fits(alpha) if fits is None else fits
    lam, w_next = fits.fit(problem, w, n_trusted, alpha, lam0, tol)
    seen = {w.tobytes()}
    n_iter = 0
    while n_iter < max_iter:
        n_iter += 1
        if w_next.tobytes() in seen:
            break
        w = w_next
        seen.add(w.tobytes())
        next_problem, feature_map = build(w)
        warm = lam if next_problem is problem or _can_warm(problem, next_problem, alpha) else None
        problem = next_problem
        lam, w_next = fits.fit(problem, w, n_trusted, alpha, warm, tol)
    return Solution(lam, w, problem.objective(lam, w, n_trusted, alpha), n_iter, problem, feature_map)


def _can_warm(previous: LogLinearProblem, problem: LogLinearProblem, alpha: float) -> bool:
    """Whether λ of ``previous`` may start Newton on ``problem``: the same problem, or (α > 0:
    a strictly convex λ-problem whose unique minimiser Newton finds from anywhere) features
    of the same length, whose λ is a better guess than 0 (a graph rebuilt from nearby
    weights gives nearly the same features)."""
    return previous is problem or (alpha > 0 and previous.n_features == problem.n_features)


def solve_alternating(build: Builder, starts: Sequence[np.ndarray], n_trusted: float, alpha: float,
                      max_iter: int = 50, tol: float = 1e-8, n_swap_tries: int = 12) -> Solution:
    """Alternate the LP in w and the logistic regression in λ from each start, keep the best,
    then polish it by screened 1-swaps, with the best start's feature map held fixed (the
    polish solves Fig. 2 for that map); ``n_swap_tries`` swaps are solved per round."""
    best: Solution | None = None
    fits = _Fits(alpha)
    for w0 in starts:
        solution = _alternate(build, w0, n_trusted, alpha, max_iter, tol, warm_from=best, fits=fits)
        if best is None or solution.objective < best.objective - 1e-12:
            best = solution
    assert best is not None
    return _swap_search(best, n_trusted, alpha, max_iter, tol, n_swap_tries)


# The 1-swap screen looks at this many worst-explained trusted and best-explained untrusted
# demonstrations (all pairs of them), which bounds its memory at large D.
SWAP_SCREEN = 64


def _predicted_swap_changes(solution: Solution, n_trusted: float, alpha: float, hessian: np.ndarray | None = None,
                            inverse: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Candidate pairs (i trusted → out, j untrusted → in) and their predicted ΔΛ (see the module docstring);
    ``hessian``: ∇²_λ Λ at the solution, and ``inverse`` its inverse, when the caller has them."""
    problem, lam, w = solution.problem, solution.lam, solution.weights
    scores = problem.demo_loglik(lam)
    trusted, untrusted = np.flatnonzero(w == 1.0), np.flatnonzero(w == 0.0)
    trusted = trusted[np.argsort(scores[trusted], kind="stable")][:SWAP_SCREEN]
    untrusted = untrusted[np.argsort(-scores[untrusted], kind="stable")][:SWAP_SCREEN]
    grads = problem.demo_loglik_grad(lam)
    g = (grads[trusted][:, None, :] - grads[untrusted][None, :, :]) / n_trusted  # (I, J, K)
    if hessian is None:
        hessian = problem.lambda_hessian(lam, w, n_trusted, alpha)
    rhs = g.reshape(-1, problem.n_features).T
    if inverse is not None:
        h_inv_g = (inverse @ rhs).T.reshape(g.shape)
    else:
        try:
            h_inv_g = cho_solve(cho_factor(hessian), rhs).T.reshape(g.shape)
        except np.linalg.LinAlgError:
            h_inv_g = np.linalg.lstsq(hessian, rhs, rcond=1e-12)[0].T.reshape(g.shape)
    change = (scores[trusted][:, None] - scores[untrusted][None, :]) / n_trusted - 0.5 * np.sum(g * h_inv_g, axis=2)
    return trusted, untrusted, change


def _swap_search(solution: Solution, n_trusted: float, alpha: float, max_iter: int, tol: float,
                 n_tries: int) -> Solution:
    """First-improvement 1-swap search over the screened pairs, while Λ falls.

    The λ-steps of one round's ``n_tries`` candidates are solved together
    (:func:`_fit_swaps`); a candidate whose alternation provably cannot beat the current
    solution (its w-step keeps it, or goes back to the current fixed point, whose λ is
    unique when α > 0) is dropped without alternating, any other is alternated exactly as
    before, in screen order.
    """
    frozen: Builder = lambda w: (solution.problem, solution.feature_map)  # noqa: E731 - the best map, fixed
    problem = solution.problem
    total_iter = solution.n_iter
    improved = True
    while improved and n_tries > 0:
        improved = False
        hessian = problem.lambda_hessian(solution.lam, solution.weights, n_trusted, alpha)
        inverse = _inverse(hessian) if alpha > 0 else None
        trusted, untrusted, change = _predicted_swap_changes(solution, n_trusted, alpha, hessian, inverse)
        if change.size == 0:
            break
        order = np.argsort(change, axis=None, kind="stable")[:n_tries]
        pairs = [(trusted[flat // len(untrusted)], untrusted[flat % len(untrusted)]) for flat in order]
        fitted = _fit_swaps(solution, pairs, n_trusted, alpha, tol, inverse) if inverse is not None else None
        at_fixed_point = fitted is not None and np.array_equal(
            top_weights(problem.demo_loglik(solution.lam), n_trusted), solution.weights)
        for k, (i, j) in enumerate(pairs):
            swapped = solution.weights.copy()
            swapped[i], swapped[j] = 0.0, 1.0
            lam0 = solution.lam
            if fitted is not None and fitted[1][k]:
                lam_k, objective_k = fitted[0][k], fitted[2][k]
                lam0 = lam_k
                if objective_k >= solution.objective - 1e-12:
                    w_next = top_weights(fitted[3][k], n_trusted)
                    if np.array_equal(w_next, swapped):  # the alternation stops here, no better
                        total_iter += 1
                        continue
                    if at_fixed_point and np.array_equal(w_next, solution.weights):  # back to the current one
                        total_iter += 2
                        continue
            candidate = _alternate(frozen, swapped, n_trusted, alpha, max_iter, tol, lam0)
            total_iter += candidate.n_iter
            if candidate.objective < solution.objective - 1e-12:
                solution, improved = candidate, True
                break
    return Solution(solution.lam, solution.weights, solution.objective, total_iter, solution.problem,
                    solution.feature_map)


def _inverse(hessian: np.ndarray) -> np.ndarray | None:
    """H⁻¹ by Cholesky, or ``None`` when H is not positive definite."""
    try:
        return cho_solve(cho_factor(hessian), np.eye(len(hessian)))
    except np.linalg.LinAlgError:
        return None


def _fit_swaps(solution: Solution, pairs: Sequence[tuple[int, int]], n_trusted: float, alpha: float, tol: float,
               inverse: np.ndarray, max_steps: int = 40) -> tuple[np.ndarray, ...]:
    """argmin_λ Λ(λ, w_ij) for every swap (i out, j in) at once: chord-Newton iterations
    λ ← λ − H⁻¹∇Λ(λ, w_ij) with the Hessian H of the current solution, inverted once
    (``inverse``; a swap changes two of the M trusted demonstrations, so H barely changes),
    until ‖∇Λ‖∞ < tol. Returns λ (S, K), which converged (S,), Λ at them (S,) and ℓ_d at them (S, D)."""
    problem, w = solution.problem, solution.weights
    n_states, n_actions, n_features = problem.features.shape
    features, _ = _action_major(problem, np.ones(n_states, bool))
    flat_t = features.reshape(-1, n_features).T.copy()  # (K, A·U), rows (a, u)
    counts = problem.counts
    out_rows = counts.rows([i for i, _ in pairs])
    in_rows = counts.rows([j for _, j in pairs])
    row_weights = problem.row_weights(w).reshape(1, -1) - out_rows + in_rows  # (S, U·A)
    row_weights = row_weights.reshape(len(pairs), n_states, n_actions).transpose(0, 2, 1).copy()  # (S, A, U)
    state_weights = row_weights.sum(axis=1)[:, None, :]
    lam = np.repeat(solution.lam[None, :], len(pairs), axis=0)
    converged = np.zeros(len(pairs), bool)
    for _ in range(max_steps + 1):
        logits = (lam @ flat_t).reshape(len(pairs), n_actions, n_states)
        logits -= logits.max(axis=1, keepdims=True)
        exp = np.exp(logits)
        total = exp.sum(axis=1, keepdims=True)
        residual = row_weights - state_weights * (exp / total)
        grad = -(residual.reshape(len(pairs), -1) @ flat_t.T) / n_trusted + alpha * lam
        converged = np.max(np.abs(grad), axis=1) < tol
        if converged.all():
            break
        if not np.all(np.isfinite(grad)):
            break
        grad[converged] = 0.0
        lam = lam - grad @ inverse
    log_pi = logits - np.log(total)
    objective = (-np.sum(row_weights * log_pi, axis=(1, 2)) / n_trusted
                 + 0.5 * alpha * np.einsum("sk,sk->s", lam, lam))
    scores = counts.times(log_pi.transpose(2, 1, 0).reshape(n_states * n_actions, len(pairs))).T
    return lam, converged, objective, scores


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
