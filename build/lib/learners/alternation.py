"""Block-coordinate descent on Fig. 2: the λ-step and the w-step in turn (see :mod:`learners.solvers`).

For fixed λ the best w keeps the M best-explained demonstrations (:func:`top_weights`); for
fixed w the best λ is the convex λ-step (:mod:`learners.newton`). :func:`alternate` takes the
two in turn until w repeats.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from learners.loglinear import LogLinearProblem
from learners.newton import fit_lambda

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


def alternate(build: Builder, w: np.ndarray, n_trusted: float, alpha: float, max_iter: int,
              tol: float, lam0: np.ndarray | None = None, warm_from: Solution | None = None,
              known: np.ndarray | None = None) -> Solution:
    """Block-coordinate descent from ``w``: λ-step, w-step, until w repeats.

    With a fixed feature map Λ falls at every step and the loop ends at a fixed point
    (w is the best response to λ and λ to w). A map rebuilt from w can make the path
    cycle (the graph changes w, w changes the graph back); a w seen before ends it there.
    ``lam0`` warm-starts the first λ-step (it must fit ``build(w)``'s features); so does
    ``warm_from``'s λ when it is of the same problem, and each later λ-step starts from the
    previous λ on an unchanged map. (With α > 0 the λ-step's minimiser is unique and the
    start only decides how fast Newton gets there; with α = 0 it may decide which one.)
    ``known``: a fixed point already solved (the swap polish's current solution); a path
    that reaches it stops before it, at a Λ no lower than the fixed point's.
    """
    problem, feature_map = build(w)
    if lam0 is None and warm_from is not None and warm_from.problem is problem:
        lam0 = warm_from.lam
    lam, _ = fit_lambda(problem, w, n_trusted, alpha, lam0, tol)
    scores = problem.demo_loglik(lam)
    seen = {w.tobytes()} | (set() if known is None else {known.tobytes()})
    n_iter = 0
    while n_iter < max_iter:
        n_iter += 1
        w_next = top_weights(scores, n_trusted)
        if w_next.tobytes() in seen:
            break
        w = w_next
        seen.add(w.tobytes())
        next_problem, feature_map = build(w)
        warm = lam if next_problem is problem else None
        problem = next_problem
        lam, _ = fit_lambda(problem, w, n_trusted, alpha, warm, tol)
        scores = problem.demo_loglik(lam)
    objective = float(-(w @ scores) / n_trusted + 0.5 * alpha * lam @ lam)  # Λ(λ, w), ℓ already known
    return Solution(lam, w, objective, n_iter, problem, feature_map)
