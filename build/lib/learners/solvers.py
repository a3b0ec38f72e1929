"""Two solvers for the R-MaxEnt problem of Fig. 2 (see :mod:`learners.loglinear`).

Both receive ``build(w) -> (problem, fitted feature map)``: a feature map that depends on
the weights (a precedence graph of the trusted demonstrations) is rebuilt as w changes;
one that does not returns the same problem every time.

* :func:`solve_sqp` — the paper's method: SLSQP on (λ, w) jointly, analytic gradients,
  from λ = 0, w ≡ M/D. A local method on a non-convex problem.
* :func:`solve_alternating` — block-coordinate descent. Λ is linear in w, so for fixed λ
  the best w solves an LP over the capped simplex {Σw = M, 0 ≤ w ≤ 1}: weight 1 on the
  ⌊M⌋ best-explained demonstrations (largest ℓ_d), the remainder M − ⌊M⌋ on the next
  one (:func:`learners.alternation.top_weights`). For fixed w, Λ is convex in λ (weighted
  multinomial logistic regression: Newton's method, L-BFGS for large K). Each half-step can only lower Λ and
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
  ΔΛ ≈ (ℓ_i − ℓ_j)/M − ½ gᵀH⁻¹g — and only the most promising few are alternated
  from, exactly. With a map rebuilt from w, Λ of different starts is compared across
  their maps: a heuristic, not a descent. Not a global method either: measured on small
  tea studies (``tests/test_learners_faithful.py``) the answer is 1-swap optimal but a
  minimum two swaps away can stay out of reach.

  Ties in ℓ_d (and in the screen) are ties to
  :data:`learners.alternation.TIE_DECIMALS` decimals, broken by index: which of two
  equally well explained demonstrations is trusted does not depend on round-off.

The pieces: :mod:`learners.newton` (the λ-step), :mod:`learners.alternation` (the
alternation), :mod:`learners.swaps` (the 1-swap polish); this module puts them together.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
from scipy.optimize import minimize

from learners.alternation import Builder, Solution, alternate, top_weights
from learners.newton import fit_lambda
from learners.swaps import swap_search

__all__ = ["Builder", "Solution", "fit_lambda", "random_starts", "solve_alternating", "solve_sqp", "top_weights"]


def random_starts(n_demos: int, n_trusted: float, n_random: int, rng: np.random.Generator) -> list[np.ndarray]:
    """w ≡ M/D, then ``n_random`` random vertices of the capped simplex."""
    starts = [np.full(n_demos, n_trusted / n_demos)]
    starts += [top_weights(rng.random(n_demos), n_trusted) for _ in range(n_random)]
    return starts



def solve_alternating(build: Builder, starts: Sequence[np.ndarray], n_trusted: float, alpha: float,
                      max_iter: int = 50, tol: float = 1e-8, n_swap_tries: int = 12) -> Solution:
    """Alternate the LP in w and the logistic regression in λ from each start, keep the best,
    then polish it by screened 1-swaps, with the best start's feature map held fixed (the
    polish solves Fig. 2 for that map); ``n_swap_tries`` swaps are solved per round.
    Each later start's first λ-step begins at the best solution's λ so far, where its map is the same."""
    best: Solution | None = None
    for w0 in starts:
        solution = alternate(build, w0, n_trusted, alpha, max_iter, tol, warm_from=best)
        if best is None or solution.objective < best.objective - 1e-12:
            best = solution
    assert best is not None
    return swap_search(best, n_trusted, alpha, max_iter, tol, n_swap_tries)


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
