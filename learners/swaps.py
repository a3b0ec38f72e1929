"""The fast solver's polish: a first-improvement search over 1-swaps (trust j instead of i).

Block-coordinate descent can stop one swap short of the optimum. Each candidate swap is
screened with a second-order model of its effect (:func:`predicted_swap_changes`), the most
promising few are fitted together by chord-Newton iterations that stop as soon as what the
swap does is certain (:func:`fit_swaps`), and any candidate still undecided is alternated
exactly (:func:`learners.alternation.alternate`). See :mod:`learners.solvers` for the maths.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Sequence

import numpy as np
from scipy.linalg import cho_factor, cho_solve
from scipy.linalg.lapack import dpotrf, dpotri

from learners.alternation import TIE_DECIMALS, Builder, Fits, Solution, alternate, top_weights
from learners.loglinear import LogLinearProblem
from learners.newton import action_major


# The 1-swap screen looks at this many worst-explained trusted and best-explained untrusted
# demonstrations (all pairs of them), which bounds its memory at large D.
SWAP_SCREEN = 64


def predicted_swap_changes(solution: Solution, scores: np.ndarray, n_trusted: float, hessian: np.ndarray,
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


def swap_search(solution: Solution, n_trusted: float, alpha: float, max_iter: int, tol: float,
                 n_tries: int, fits: Fits | None = None) -> Solution:
    """First-improvement 1-swap search over the screened pairs, while Λ falls.

    The λ-steps of one round's ``n_tries`` candidates are solved together
    (:func:`fit_swaps`); a candidate whose alternation provably cannot beat the current
    solution (its w-step keeps it, or goes back to the current fixed point, whose λ is
    unique when α > 0) is dropped without alternating, any other is alternated exactly as
    before, in screen order.
    """
    frozen: Builder = lambda w: (solution.problem, solution.feature_map)  # noqa: E731 - the best map, fixed
    problem = solution.problem
    fits = Fits(alpha) if fits is None else fits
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
        inverse = cholesky_inverse(hessian) if alpha > 0 else None
        trusted, untrusted, change = predicted_swap_changes(solution, scores, n_trusted, hessian, inverse)
        if change.size == 0:
            break
        order = np.argsort(np.round(change, TIE_DECIMALS), axis=None, kind="stable")[:n_tries]
        pairs = [(trusted[flat // len(untrusted)], untrusted[flat % len(untrusted)]) for flat in order]
        at_fixed_point = np.array_equal(top_weights(scores, n_trusted), solution.weights)
        if inverse is not None:
            starts, outcomes = fit_swaps(solution, scores, pairs, n_trusted, alpha, tol, inverse, at_fixed_point)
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
            candidate = alternate(frozen, swapped, n_trusted, alpha, max_iter, tol, starts[k], fits=fits)
            total_iter += candidate.n_iter
            if candidate.objective < solution.objective - 1e-12:
                solution, improved = candidate, True
                break
    return Solution(solution.lam, solution.weights, solution.objective, total_iter, solution.problem,
                    solution.feature_map)


def cholesky_inverse(hessian: np.ndarray) -> np.ndarray | None:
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


# What the batched fits of :func:`fit_swaps` establish about a swap candidate: nothing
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
    (:attr:`ActionMajor.gradient_bound`). Logits are taken relative to the largest per
    state at the first λ (a fixed shift instead of a max per step: no overflow near it,
    and a fit that runs away shows as non-finite).
    """

    def __init__(self, problem: LogLinearProblem, row_weights: np.ndarray, lam: np.ndarray, inverse: np.ndarray,
                 n_trusted: float, alpha: float) -> None:
        """``row_weights``: v = Cᵀw_s of each fit, (S, U·A); ``lam``: the first λ, (K,)."""
        n_fits = len(row_weights)
        self.layout = layout = action_major(problem, np.ones(problem.n_states, bool))  # rows (a, u), all states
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


def fit_swaps(solution: Solution, scores: np.ndarray, pairs: Sequence[tuple[int, int]], n_trusted: float,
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

