"""The fast solver's polish: a first-improvement search over 1-swaps (trust j instead of i).

Block-coordinate descent can stop one swap short of the optimum. Each candidate swap is
screened with a second-order model of its effect (:func:`predicted_swap_changes`) and the
most promising few are alternated exactly (:func:`learners.alternation.alternate`). See
:mod:`learners.solvers` for the maths.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import cho_factor, cho_solve

from learners.alternation import TIE_DECIMALS, Builder, Solution, alternate


# The 1-swap screen looks at this many worst-explained trusted and best-explained untrusted
# demonstrations (all pairs of them), which bounds its memory at large D.
SWAP_SCREEN = 64


def predicted_swap_changes(solution: Solution, scores: np.ndarray, n_trusted: float,
                           hessian: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Candidate pairs (i trusted → out, j untrusted → in) and their predicted ΔΛ (see
    :mod:`learners.solvers`), from ``scores`` = ℓ(λ) and ``hessian`` = ∇²_λ Λ at the solution.

    With g_ij = (a_i − b_j)/M (a_i = ∇ℓ_i, b_j = ∇ℓ_j),
    gᵀH⁻¹g = (a_iᵀH⁻¹a_i − 2 a_iᵀH⁻¹b_j + b_jᵀH⁻¹b_j)/M²: one solve per demonstration, not per pair."""
    problem, lam, w = solution.problem, solution.lam, solution.weights
    trusted, untrusted = np.flatnonzero(w == 1.0), np.flatnonzero(w == 0.0)
    rounded = np.round(scores, TIE_DECIMALS)
    trusted = trusted[np.argsort(rounded[trusted], kind="stable")][:SWAP_SCREEN]
    untrusted = untrusted[np.argsort(-rounded[untrusted], kind="stable")][:SWAP_SCREEN]
    if len(trusted) == 0 or len(untrusted) == 0:
        return trusted, untrusted, np.zeros((len(trusted), len(untrusted)))
    grads = problem.demo_loglik_grad(lam)[np.concatenate((trusted, untrusted))]  # (I + J, K)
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
                n_tries: int) -> Solution:
    """First-improvement 1-swap search while Λ falls: each round alternates, in screen order,
    from the ``n_tries`` most promising swaps of the current solution, and moves to the
    first that ends lower. With α > 0 a swap whose alternation comes back to the current
    solution stops there: Λ(λ', w') ≥ Λ(λ', w) ≥ Λ(λ, w), λ' its last λ-step and λ the
    current one, the minimiser at w (with α = 0 there may be none: λ runs off as Λ falls)."""
    frozen: Builder = lambda w: (solution.problem, solution.feature_map)  # noqa: E731 - the best map, fixed
    problem = solution.problem
    total_iter = solution.n_iter
    improved = True
    while improved and n_tries > 0:
        improved = False
        scores = problem.demo_loglik(solution.lam)
        hessian = problem.lambda_hessian(solution.lam, solution.weights, n_trusted, alpha)
        trusted, untrusted, change = predicted_swap_changes(solution, scores, n_trusted, hessian)
        if change.size == 0:
            break
        order = np.argsort(np.round(change, TIE_DECIMALS), axis=None, kind="stable")[:n_tries]
        for flat in order:
            i, j = trusted[flat // len(untrusted)], untrusted[flat % len(untrusted)]
            swapped = solution.weights.copy()
            swapped[i], swapped[j] = 0.0, 1.0
            candidate = alternate(frozen, swapped, n_trusted, alpha, max_iter, tol, solution.lam,
                                  known=solution.weights if alpha > 0 else None)
            total_iter += candidate.n_iter
            if candidate.objective < solution.objective - 1e-12:
                solution, improved = candidate, True
                break
    return Solution(solution.lam, solution.weights, solution.objective, total_iter, solution.problem,
                    solution.feature_map)
