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

  What a candidate swap does is decided without fitting it to the tolerance: its λ-step
  and the w-step after it are certain as soon as the α-strong convexity of Λ(·, w)
  bounds them (:func:`_fit_swaps`); every other candidate is alternated exactly. Ties
  in ℓ_d (and in the screen) are ties to :data:`TIE_DECIMALS` decimals, broken by index:
  which of two equally well explained demonstrations is trusted does not depend on
  round-off.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache
from typing import Any, Callable, Sequence

import numpy as np
from scipy.linalg import cho_factor, cho_solve
from scipy.linalg.lapack import dposv, dpotrf, dpotri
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


# Scores (ℓ_d, and the predicted changes of swaps) that agree to this many decimals are
# ties, broken by index: demonstrations explained equally well in exact arithmetic differ
# by round-off, which must not decide which of them is trusted (it depends on the order
# of summation, and changed the path of the solver as its arithmetic was rearranged).
TIE_DECIMALS = 10


def top_weights(scores: np.ndarray, n_trusted: float) -> np.ndarray:
    """argmax_w w·scores over {Σw = M, 0 ≤ w ≤ 1}: 1 on the ⌊M⌋ highest scores, M − ⌊M⌋
    on the next; ties (:data:`TIE_DECIMALS`) go to the lower index."""
    order = np.argsort(-np.round(scores, TIE_DECIMALS), kind="stable")
    whole = int(np.floor(n_trusted + 1e-12))
    w = np.zeros(len(scores))
    w[order[:whole]] = 1.0
    if whole < len(scores):
        w[order[whole]] = n_trusted - whole
    return w


# Up to this many features the λ-step uses Newton's method (a K × K Hessian is cheap and it
# converges in a handful of steps); beyond it, L-BFGS.
NEWTON_MAX_FEATURES = 64


@dataclass(frozen=True)
class _LambdaFit:
    """λ = argmin Λ(·, w) as a λ-step found it: iterations, and (Newton) its kernel and the
    masses at λ, from which the Hessian at λ costs one more product."""

    lam: np.ndarray
    n_iter: int
    kernel: "_Kernel | None" = None
    mass: np.ndarray | None = None

    def hessian(self, problem: LogLinearProblem, w: np.ndarray, n_trusted: float, alpha: float) -> np.ndarray:
        """∇²_λ Λ(λ, w)."""
        if self.kernel is not None:
            return self.kernel.hessian(self.mass)
        return problem.lambda_hessian(self.lam, w, n_trusted, alpha)


def fit_lambda(problem: LogLinearProblem, w: np.ndarray, n_trusted: float, alpha: float,
               lam0: np.ndarray | None = None, tol: float = 1e-8, max_iter: int = 2000) -> tuple[np.ndarray, int]:
    """argmin_λ Λ(λ, w) (convex; strictly when α > 0): Newton for small K, else L-BFGS."""
    fit = _fit_lambda(problem, w, n_trusted, alpha, lam0, tol, max_iter)
    return fit.lam, fit.n_iter


def _fit_lambda(problem: LogLinearProblem, w: np.ndarray, n_trusted: float, alpha: float,
                lam0: np.ndarray | None = None, tol: float = 1e-8, max_iter: int = 2000) -> _LambdaFit:
    x0 = np.zeros(problem.n_features) if lam0 is None else lam0
    if problem.n_features <= NEWTON_MAX_FEATURES:
        return _newton(problem, w, n_trusted, alpha, x0, tol, max_iter)
    result = minimize(problem.lambda_objective, x0, args=(w, n_trusted, alpha), jac=True, method="L-BFGS-B",
                      options={"maxiter": max_iter, "gtol": tol, "ftol": tol * 1e-4})
    return _LambdaFit(result.x, int(result.nit))


def _newton_step(hessian: np.ndarray, grad: np.ndarray) -> np.ndarray:
    """H⁻¹g by Cholesky (H is positive definite when α > 0), else by least squares."""
    _, step, info = dposv(hessian, grad)  # Cholesky solve in one LAPACK call
    if info == 0:
        return step
    return np.linalg.lstsq(hessian, grad, rcond=1e-12)[0]


def _newton(problem: LogLinearProblem, w: np.ndarray, n_trusted: float, alpha: float, lam: np.ndarray,
            tol: float, max_iter: int) -> _LambdaFit:
    """Newton's method with backtracking (Armijo) line search until ‖∇Λ‖∞ < tol.

    The Hessian is singular along directions the policy ignores (a constant added to every
    action's logit) when α = 0; the least-squares step leaves those directions alone.
    With α > 0 the Hessian is positive definite and the step is a plain linear solve.
    The row weights v = Cᵀw are computed once per call (:class:`_Kernel`).
    """
    kernel = _Kernel(problem, w, n_trusted, alpha)
    value, grad, mass = kernel.evaluate(lam)
    for iteration in range(max_iter):
        if np.max(np.abs(grad)) < tol:
            return _LambdaFit(lam, iteration, kernel, mass)
        step = _newton_step(kernel.hessian(mass), grad)
        slope = grad @ step  # the squared Newton decrement: about twice the gain still possible
        if slope <= 1e-15 * (1.0 + abs(value)):  # below round-off: nothing left to gain
            return _LambdaFit(lam, iteration, kernel, mass)
        t = 1.0
        while True:
            candidate = lam - t * step
            new_value, new_grad, new_mass = kernel.evaluate(candidate)
            if new_value <= value - 1e-4 * t * slope or t < 1e-10:
                break
            t *= 0.5
        if t < 1e-10:
            return _LambdaFit(lam, iteration, kernel, mass)
        lam, value, grad, mass = candidate, new_value, new_grad, new_mass
    return _LambdaFit(lam, max_iter, kernel, mass)


class _Kernel:
    """Λ(·, w), its gradient and Hessian for one fixed w (the same numbers as
    :meth:`LogLinearProblem.lambda_objective` and ``lambda_hessian``, without their per-call
    set-up), on the problem's rows held action-major (:class:`_ActionMajor`): the per-state
    max and sum over the few actions are then reductions over the first axis, which numpy
    vectorises along the states (over a short last axis it is several times slower).

    With θ = Fλ (the logits), log z_u = log Σ_a exp θ_(a,u), v = Cᵀw/M and v_u = Σ_a v_(a,u):
    Λ = Σ_u v_u log z_u − pᵀλ + (α/2)‖λ‖², p = Σ_r v_r f_r fixed for the kernel, and
    ∇Λ = Σ_r m_r f_r − p + αλ with the masses m_(a,u) = v_u π(a|s_u), all a product or two.
    """

    def __init__(self, problem: LogLinearProblem, w: np.ndarray, n_trusted: float, alpha: float) -> None:
        row_weights = problem.row_weights(w)
        state_weights = row_weights.sum(axis=1)
        self.layout = layout = _action_major(problem, state_weights > 0)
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
class _ActionMajor:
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


def _action_major(problem: LogLinearProblem, visited: np.ndarray) -> _ActionMajor:
    """The layout of ``problem``'s features on all states, or on the ``visited`` ones when
    many are not (:data:`UNVISITED_SUBSET_MIN`); cached on the problem."""
    cache = problem.__dict__.setdefault("_action_major", {})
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
            cache[key] = _ActionMajor(features, flat, states, None, None)
        else:
            values = flat[rows, cols]
            row_start = np.cumsum(per_row) - per_row
            reach = per_row[rows]  # each non-zero pairs with every non-zero of its row
            left = np.repeat(np.arange(len(rows)), reach)
            right = row_start[rows[left]] + (np.arange(len(left)) - np.repeat(np.cumsum(reach) - reach, reach))
            cache[key] = _ActionMajor(features, flat, states, (rows, (rows % n_states) * k + cols, values),
                                      (rows[left], cols[left] * k + cols[right], values[left] * values[right]))
    return cache[key]


def random_starts(n_demos: int, n_trusted: float, n_random: int, rng: np.random.Generator) -> list[np.ndarray]:
    """w ≡ M/D, then ``n_random`` random vertices of the capped simplex."""
    starts = [np.full(n_demos, n_trusted / n_demos)]
    starts += [top_weights(rng.random(n_demos), n_trusted) for _ in range(n_random)]
    return starts


@dataclass(frozen=True)
class _Step:
    """One λ-step and the w-step after it: λ = argmin Λ(·, w), ℓ(λ), top_weights(ℓ(λ))."""

    problem: LogLinearProblem
    fit: _LambdaFit
    scores: np.ndarray
    w_next: np.ndarray

    @property
    def lam(self) -> np.ndarray:
        return self.fit.lam


class _Fits:
    """The λ-steps solved so far, by (problem, w): with α > 0 each has a unique answer, so a
    start whose path meets another's (the same w on the same map) reuses its λ and w-step
    instead of solving them again. With α = 0 none is reused (where Newton starts may
    decide which minimiser it finds); the last one per key is kept all the same, for the
    Hessian at a solution (:meth:`hessian`)."""

    def __init__(self, alpha: float) -> None:
        self.enabled = alpha > 0
        self.known: dict[tuple[int, bytes], _Step] = {}

    def fit(self, problem: LogLinearProblem, w: np.ndarray, n_trusted: float, alpha: float,
            lam0: np.ndarray | None, tol: float) -> _Step:
        """λ = argmin Λ(·, w) and the w-step after it, top_weights(ℓ(λ))."""
        key = (id(problem), w.tobytes())
        hit = self.known.get(key) if self.enabled else None
        if hit is not None and hit.problem is problem:
            return hit
        fit = _fit_lambda(problem, w, n_trusted, alpha, lam0, tol)
        scores = problem.demo_loglik(fit.lam)
        step = _Step(problem, fit, scores, top_weights(scores, n_trusted))
        self.known[key] = step
        return step

    def step_of(self, solution: Solution) -> _Step | None:
        """The step that gave ``solution`` (its λ, on its problem, at its w), if kept."""
        step = self.known.get((id(solution.problem), solution.weights.tobytes()))
        return step if step is not None and step.problem is solution.problem and step.lam is solution.lam else None


def _objective(scores: np.ndarray, lam: np.ndarray, w: np.ndarray, n_trusted: float, alpha: float) -> float:
    """Λ(λ, w) from ℓ(λ) (:meth:`LogLinearProblem.objective`, without computing ℓ again)."""
    return float(-(w @ scores) / n_trusted + 0.5 * alpha * lam @ lam)


def _alternate(build: Builder, w: np.ndarray, n_trusted: float, alpha: float, max_iter: int,
               tol: float, lam0: np.ndarray | None = None, warm_from: Solution | _Step | None = None,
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
    step = fits.fit(problem, w, n_trusted, alpha, lam0, tol)
    seen = {w.tobytes()}
    n_iter = 0
    while n_iter < max_iter:
        n_iter += 1
        if step.w_next.tobytes() in seen:
            break
        w = step.w_next
        seen.add(w.tobytes())
        next_problem, feature_map = build(w)
        warm = step.lam if next_problem is problem or _can_warm(problem, next_problem, alpha) else None
        problem = next_problem
        step = fits.fit(problem, w, n_trusted, alpha, warm, tol)
    return Solution(step.lam, w, _objective(step.scores, step.lam, w, n_trusted, alpha), n_iter, problem,
                    feature_map)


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
    polish solves Fig. 2 for that map); ``n_swap_tries`` swaps are solved per round.

    With α > 0 each later start's first λ-step begins at the first start's (w ≡ M/D, the
    mean of the random vertices: on the tea study 3.0 Newton iterations a start against
    4.5 from the best solution's λ, which is a vertex among them); with α = 0, where the
    start may decide the minimiser, at the best solution's λ."""
    best: Solution | None = None
    fits = _Fits(alpha)
    centre: _Step | None = None  # the first start's first λ-step
    for w0 in starts:
        warm_from = centre if alpha > 0 and centre is not None else best
        solution = _alternate(build, w0, n_trusted, alpha, max_iter, tol, warm_from=warm_from, fits=fits)
        if centre is None:
            centre = fits.known.get((id(build(w0)[0]), w0.tobytes()))
        if best is None or solution.objective < best.objective - 1e-12:
            best = solution
    assert best is not None
    return _swap_search(best, n_trusted, alpha, max_iter, tol, n_swap_tries, fits)


# The 1-swap screen looks at this many worst-explained trusted and best-explained untrusted
# demonstrations (all pairs of them), which bounds its memory at large D.
SWAP_SCREEN = 64


def _predicted_swap_changes(solution: Solution, scores: np.ndarray, n_trusted: float, hessian: np.ndarray,
                            inverse: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Candidate pairs (i trusted → out, j untrusted → in) and their predicted ΔΛ (see the module docstring),
    from ``scores`` = ℓ(λ) and ``hessian`` = ∇²_λ Λ at the solution (``inverse``: its inverse, when known).

    With g_ij = (a_i − b_j)/M (a_i = ∇ℓ_i, b_j = ∇ℓ_j),
    gᵀH⁻¹g = (a_iᵀH⁻¹a_i − 2 a_iᵀH⁻¹b_j + b_jᵀH⁻¹b_j)/M²: one solve per demonstration, not per pair."""
    problem, lam, w = solution.problem, solution.lam, solution.weights
    trusted, untrusted = np.flatnonzero(w == 1.0), np.flatnonzero(w == 0.0)
    rounded = np.round(scores, TIE_DECIMALS)
    trusted = trusted[np.argsort(rounded[trusted], kind="stable")][:SWAP_SCREEN]
    untrusted = untrusted[np.argsort(-rounded[untrusted], kind="stable")][:SWAP_SCREEN]
    if len(trusted) == 0 or len(untrusted) == 0:
        return trusted, untrusted, np.zeros((len(trusted), len(untrusted)))
    grads = problem.demo_loglik_grad(lam, np.concatenate((trusted, untrusted)))  # (I + J, K)
    if inverse is not None:
        h_inv_grads = grads @ inverse
    else:
        try:
            h_inv_grads = cho_solve(cho_factor(hessian), grads.T).T
        except np.linalg.LinAlgError:
            h_inv_grads = np.linalg.lstsq(hessian, grads.T, rcond=1e-12)[0].T
    quadratic = np.einsum("dk,dk->d", grads, h_inv_grads)
    n_out = len(trusted)
    cross = h_inv_grads[:n_out] @ grads[n_out:].T  # a_iᵀH⁻¹b_j, (I, J)
    gain = (quadratic[:n_out, None] - 2.0 * cross + quadratic[None, n_out:]) / n_trusted ** 2
    change = (scores[trusted][:, None] - scores[untrusted][None, :]) / n_trusted - 0.5 * gain
    return trusted, untrusted, change


def _swap_search(solution: Solution, n_trusted: float, alpha: float, max_iter: int, tol: float,
                 n_tries: int, fits: _Fits | None = None) -> Solution:
    """First-improvement 1-swap search over the screened pairs, while Λ falls.

    The λ-steps of one round's ``n_tries`` candidates are solved together
    (:func:`_fit_swaps`); a candidate whose alternation provably cannot beat the current
    solution (its w-step keeps it, or goes back to the current fixed point, whose λ is
    unique when α > 0) is dropped without alternating, any other is alternated exactly as
    before, in screen order.
    """
    frozen: Builder = lambda w: (solution.problem, solution.feature_map)  # noqa: E731 - the best map, fixed
    problem = solution.problem
    fits = _Fits(alpha) if fits is None else fits
    total_iter = solution.n_iter
    improved = True
    while improved and n_tries > 0:
        improved = False
        step = fits.step_of(solution)
        if step is not None:
            scores, hessian = step.scores, step.fit.hessian(problem, solution.weights, n_trusted, alpha)
        else:
            scores = problem.demo_loglik(solution.lam)
            hessian = problem.lambda_hessian(solution.lam, solution.weights, n_trusted, alpha)
        inverse = _inverse(hessian) if alpha > 0 else None
        trusted, untrusted, change = _predicted_swap_changes(solution, scores, n_trusted, hessian, inverse)
        if change.size == 0:
            break
        order = np.argsort(np.round(change, TIE_DECIMALS), axis=None, kind="stable")[:n_tries]
        pairs = [(trusted[flat // len(untrusted)], untrusted[flat % len(untrusted)]) for flat in order]
        at_fixed_point = np.array_equal(top_weights(scores, n_trusted), solution.weights)
        if inverse is not None:
            starts, outcomes = _fit_swaps(solution, scores, pairs, n_trusted, alpha, tol, inverse, at_fixed_point)
        else:
            starts, outcomes = np.repeat(solution.lam[None, :], len(pairs), axis=0), np.full(len(pairs), UNDECIDED)
        for k, (i, j) in enumerate(pairs):
            if outcomes[k] == STAYS:  # the alternation would stop at the swap, no better
                total_iter += 1
                continue
            if outcomes[k] == GOES_BACK:  # ... or go back to the current solution
                total_iter += 2
                continue
            swapped = solution.weights.copy()
            swapped[i], swapped[j] = 0.0, 1.0
            candidate = _alternate(frozen, swapped, n_trusted, alpha, max_iter, tol, starts[k], fits=fits)
            total_iter += candidate.n_iter
            if candidate.objective < solution.objective - 1e-12:
                solution, improved = candidate, True
                break
    return Solution(solution.lam, solution.weights, solution.objective, total_iter, solution.problem,
                    solution.feature_map)


def _inverse(hessian: np.ndarray) -> np.ndarray | None:
    """H⁻¹ by Cholesky (LAPACK potrf, potri), or ``None`` when H is not positive definite."""
    factor, info = dpotrf(hessian)  # (a NaN pivot fails too)
    if info != 0:
        return None
    inverse, info = dpotri(factor)  # H⁻¹ in the upper triangle, the factor still below it
    if info != 0:
        return None
    lower = _strictly_lower(len(inverse))
    inverse[lower] = inverse.T[lower]
    return inverse


@lru_cache(maxsize=8)
def _strictly_lower(n: int) -> tuple[np.ndarray, np.ndarray]:
    """The indices of an n × n matrix's strictly lower triangle (``np.tril_indices``, kept)."""
    return np.tril_indices(n, -1)


# What the batched fits of :func:`_fit_swaps` establish about a swap candidate: nothing
# (alternate it from the current λ), that its alternation stops at the swap or goes back
# to the current solution with no lower Λ (drop it), or neither (alternate it from its λ).
UNDECIDED, STAYS, GOES_BACK, ALTERNATE = range(4)


class _ChordFits:
    """λ-steps of one problem for S weight vectors at once, by chord-Newton iterations
    λ_s ← λ_s − P∇Λ(λ_s, w_s) with one fixed P = H⁻¹, the inverse Hessian of a nearby
    λ-step: for the fits whose minimiser λ_s* is not wanted itself, only what it decides.

    What each iterate tells about λ_s*: Λ(·, w_s) is α-strongly convex, so with
    g = ∇Λ(λ_s, w_s), ‖λ_s − λ_s*‖ ≤ ‖g‖/α, Λ(λ_s*, w_s) ≥ Λ(λ_s, w_s) − ‖g‖²/(2α), and
    |ℓ_d(λ_s) − ℓ_d(λ_s*)| ≤ ε_s = G‖g‖/α for every d, G ≥ ‖∇ℓ_d‖ everywhere
    (:attr:`_ActionMajor.gradient_bound`). Logits are taken relative to the largest per
    state at the first λ (a fixed shift instead of a max per step: no overflow near it,
    and a fit that runs away shows as non-finite).
    """

    def __init__(self, problem: LogLinearProblem, row_weights: np.ndarray, lam: np.ndarray, inverse: np.ndarray,
                 n_trusted: float, alpha: float) -> None:
        """``row_weights``: v = Cᵀw_s of each fit, (S, U·A); ``lam``: the first λ, (K,)."""
        n_fits = len(row_weights)
        self.layout = layout = _action_major(problem, np.ones(problem.n_states, bool))  # rows (a, u), all states
        self.n_actions, self.n_states, _ = layout.features.shape
        self.row_weights = row_weights.reshape(n_fits, self.n_states, self.n_actions).transpose(0, 2, 1) / n_trusted
        self.state_weights = self.row_weights.sum(axis=1, keepdims=True)  # (S, 1, U)
        self.pull = self.row_weights.reshape(n_fits, -1) @ layout.flat  # Σ_r v_r f_r / M: ∇Λ's constant part
        self.shift = np.tile((layout.flat @ lam).reshape(self.n_actions, self.n_states).max(axis=0), self.n_actions)
        self.lam = np.repeat(lam[None, :], n_fits, axis=0)
        self.inverse, self.alpha = inverse, alpha
        self.error_per_gradient = layout.gradient_bound / alpha
        counts = problem.counts
        self._counts = counts
        self._entry_rows = (counts.row % self.n_actions) * self.n_states + counts.row // self.n_actions

    def gradient(self) -> tuple[np.ndarray, np.ndarray]:
        """∇Λ(λ_s, w_s) (S, K) and its norms (S,), at the current iterates."""
        logits = (self.lam @ self.layout.flat_t - self.shift).reshape(len(self.lam), self.n_actions, self.n_states)
        with np.errstate(over="ignore", invalid="ignore"):  # a runaway fit overflows: its norm is not finite
            exp = np.exp(logits)
            self._logits, self._total = logits, exp.sum(axis=1, keepdims=True)
            grad = (exp * (self.state_weights / self._total)).reshape(len(self.lam), -1) @ self.layout.flat
            grad += self.alpha * self.lam - self.pull
            return grad, np.sqrt(np.einsum("sk,sk->s", grad, grad))

    def values(self) -> np.ndarray:
        """Λ(λ_s, w_s) (S,), at the iterates of the last :meth:`gradient`."""
        self._log_pi = self._logits - np.log(self._total)
        return -np.einsum("sau,sau->s", self.row_weights, self._log_pi) + 0.5 * self.alpha * np.einsum(
            "sk,sk->s", self.lam, self.lam)

    def scores(self) -> np.ndarray:
        """ℓ(λ_s) (S, D), at the iterates of the last :meth:`values`."""
        counts = self._counts
        return np.add.reduceat(self._log_pi.reshape(len(self.lam), -1)[:, self._entry_rows] * counts.value,
                               counts.starts, axis=1)

    def move(self, grad: np.ndarray, still: np.ndarray) -> None:
        """One chord step for every fit but those ``still`` (S,)."""
        grad[still] = 0.0
        self.lam -= grad @ self.inverse


def _fit_swaps(solution: Solution, scores: np.ndarray, pairs: Sequence[tuple[int, int]], n_trusted: float,
               alpha: float, tol: float, inverse: np.ndarray, at_fixed_point: bool,
               max_steps: int = 40) -> tuple[np.ndarray, np.ndarray]:
    """What each swap (i out, j in) of the current solution (``scores``: its ℓ) does at its
    λ-step, for all at once: returns the λ reached (S, K) and the outcome (S,)
    (:data:`UNDECIDED` ... :data:`ALTERNATE`).

    The λ-steps λ_ij = argmin_λ Λ(λ, w_ij) are chord iterations from the current λ with the
    current solution's inverse Hessian (``inverse``; a swap changes two of the M trusted
    demonstrations, so H barely changes), :class:`_ChordFits`. A candidate is decided as
    soon as its outcome is certain: Λ(λ_ij, w_ij) < Λ now (it improves: alternate), or
    Λ(λ_ij, w_ij) ≥ Λ now and its w-step top_weights(ℓ(λ_ij)) known
    (:func:`_certain_w_steps`): it stays at w_ij, goes back to the current w (a fixed point when ``at_fixed_point``),
    or goes elsewhere (alternate). A candidate whose ‖∇Λ‖ falls below ``tol`` is decided
    on its numbers as they are, as the λ-steps are; one whose ‖∇Λ‖ stalls is left
    undecided. The tests cost as much as a step; they are made when some candidate's ε has
    fallen below half its gap between the M-th and (M+1)-th ℓ_d (at first: the current
    solution's gap), and at the end.
    """
    problem, w = solution.problem, solution.weights
    n_pairs = len(pairs)
    out, into = [i for i, _ in pairs], [j for _, j in pairs]
    row_weights = problem.row_weights(w).reshape(1, -1) + problem.counts.rows_difference(into, out)  # v of each w_ij
    fits = _ChordFits(problem, row_weights, solution.lam, inverse, n_trusted, alpha)
    swapped = np.repeat(w[None, :], n_pairs, axis=0)  # w_ij, (S, D)
    swapped[np.arange(n_pairs), out], swapped[np.arange(n_pairs), into] = 0.0, 1.0
    whole = int(np.floor(n_trusted + 1e-12))
    integral = n_trusted == whole and 0 < whole < problem.n_demos
    ranked_now = np.sort(scores)
    test_below = np.full(n_pairs, 0.5 * (ranked_now[-whole] - ranked_now[-whole - 1]) if integral else np.inf)
    threshold = solution.objective - 1e-12  # a λ-step below it improves on the current solution
    outcome = np.full(n_pairs, UNDECIDED)
    open_ = np.ones(n_pairs, bool)  # undecided, and converging
    two_steps_ago, last_step = np.full(n_pairs, np.inf), np.full(n_pairs, np.inf)
    for step in range(max_steps + 1):
        grad, grad_norm = fits.gradient()
        open_ &= np.isfinite(grad_norm)  # a fit that ran away is left undecided, to an exact alternation
        # a fit whose ‖∇Λ‖ has not fallen by a tenth in two steps is not converging (H is too far
        # from its own, e.g. for a swap bringing in states the current trusted set never visits):
        # it is left undecided, to an exact alternation
        open_ &= ~((grad_norm > 0.9 * two_steps_ago) & (grad_norm >= tol))
        two_steps_ago, last_step = last_step, grad_norm.copy()
        if not open_.any():
            break
        if (step == max_steps or not np.all(fits.error_per_gradient * grad_norm[open_] >= test_below[open_])
                or np.any(grad_norm[open_] < tol)):
            if not np.all(np.isfinite(grad_norm)):
                break
            exact = grad_norm < tol
            grad_norm[exact] = 0.0
            value = fits.values()
            outcome[open_ & (value < threshold)] = ALTERNATE
            no_better = open_ & (value - grad_norm ** 2 / (2 * alpha) >= threshold)
            if no_better.any():
                swap_scores = fits.scores()
                w_next, known, gap = _certain_w_steps(swap_scores, fits.error_per_gradient * grad_norm, exact,
                                                      whole, n_trusted, integral)
                stays = np.all(w_next == swapped, axis=1)
                back = at_fixed_point & ~stays & np.all(w_next == w, axis=1)
                decided = no_better & known
                outcome[decided] = np.where(stays[decided], STAYS, np.where(back[decided], GOES_BACK, ALTERNATE))
                test_below = 0.5 * gap
            open_ &= outcome == UNDECIDED
            if not open_.any():
                break
        fits.move(grad, ~open_)
    lam = fits.lam
    lam[outcome == UNDECIDED] = solution.lam  # not decided: alternated from the current λ, as without the fits
    return lam, outcome


def _certain_w_steps(scores: np.ndarray, error: np.ndarray, exact: np.ndarray, whole: int, n_trusted: float,
                     integral: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each row of ``scores`` (S, D): top_weights of it (S, D); whether that is also
    top_weights of every ℓ with |ℓ_d − scores_d| ≤ ``error`` for all d (S,) — for an integer
    M = ``whole``, the M-th and (M+1)-th largest scores more than 2·error apart, and more
    than ties are (:data:`TIE_DECIMALS`); rows ``exact`` are taken as they are; a fractional
    M is known only when exact —; and that gap (S,) (infinite for a fractional M). Rows
    neither known nor exact get zeros."""
    known = exact.copy()
    w_next = np.zeros(scores.shape)
    if integral:
        ranked = np.sort(scores, axis=1)
        kth, next_ = ranked[:, -whole], ranked[:, -whole - 1]
        gap = kth - next_
        apart = gap > 2.0 * error + 2.0 * 10.0 ** -TIE_DECIMALS
        known |= apart
        w_next[apart] = scores[apart] >= kth[apart, None]  # the M apart from the rest: top_weights's
        by_top_weights = known & ~apart  # exact rows (nearly) tied at the boundary
    else:
        gap, by_top_weights = np.full(len(scores), np.inf), known
    for s in np.flatnonzero(by_top_weights):
        w_next[s] = top_weights(scores[s], n_trusted)
    return w_next, known, gap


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
