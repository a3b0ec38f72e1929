"""The fast solver on the paper's faithful set-up (TPG features fitted once, every step counted)
against SLSQP and against brute force, on generated tea studies.

What was measured (fixed features, M = D − k known), and what these tests hold to:

* against SLSQP, 72 studies of 36 demonstrations (both kinds and spreads, seeds 0–5,
  k = 3, 9, 17): the fast solver's Λ is never above SLSQP's by more than 1e-9 but in two,
  cold water at k = 17, seed 1 (5.7e-4 and 7.5e-4 above: SLSQP ends in another basin; the
  fast solver's answer is 1-swap optimal there, and more random starts close the gap).
  Those two are strict xfails: they fail the suite once the solver finds SLSQP's answer.
* against every vertex w (all M-subsets, each with its exact λ-step), 216 studies of 8–10
  demonstrations (2 × 5, 3 × 3, 2 × 4; k = 1, 2, 3): the fast solver's answer is 1-swap
  optimal in all (no single swap, refitted exactly, lowers Λ) and the global minimum in
  213. The polish does not promise more: it alternates from the few most promising swaps
  of a round (``n_swap_tries``, 12), so even 1-swap optimality is measured, not proven, and a
  minimum two swaps away can stay out of reach. The three misses (systematic spread,
  seed 5; two of them here) are strict xfails of the global minimum and are held to 1-swap
  optimality like the rest.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import learners
from learners.demos import stack_demos
from learners.loglinear import LogLinearProblem
from learners.solvers import fit_lambda
from tasks import generate_study
from teabot.run.learning import demo_arrays, make_learner


def faithful(n_trusted: float, solver: str = "fast") -> learners.RMaxEnt:
    return make_learner("rmaxent", n_trusted=n_trusted, solver=solver, features="tpg", refit_features=False)


def known_miss(*values, reason: str):
    return pytest.param(*values, marks=pytest.mark.xfail(strict=True, reason=reason))


@pytest.mark.parametrize("kind, spread, seed, k", [
    ("missing", "random", 0, 6), ("missing", "systematic", 2, 9), ("missing", "random", 5, 17),
    ("cold", "random", 3, 12), ("cold", "systematic", 4, 3), ("cold", "systematic", 0, 9),
    known_miss("cold", "random", 1, 17, reason="measured: 5.7e-4 above SLSQP (another basin)"),
    known_miss("cold", "systematic", 1, 17, reason="measured: 7.5e-4 above SLSQP (another basin)"),
])
def test_fast_solver_is_never_worse_than_slsqp_on_the_faithful_problem(kind: str, spread: str, seed: int,
                                                                         k: int) -> None:
    demos = demo_arrays(generate_study(adversarial=k, kind=kind, spread=spread, seed=seed))
    n_trusted = float(len(demos) - k)
    fast = faithful(n_trusted).fit(demos)
    sqp = faithful(n_trusted, solver="sqp").fit(demos)
    assert fast.objective_ <= sqp.objective_ + 1e-9
    assert set(np.unique(fast.weights_)) <= {0.0, 1.0} and fast.weights_.sum() == n_trusted


def _faithful_problem(demos: list, n_actions: int) -> LogLinearProblem:
    """Fig. 2's problem as the faithful learner poses it: TPG features fitted on all demonstrations."""
    stacked = stack_demos(demos, n_actions)
    unique, index = LogLinearProblem.aggregate(stacked)
    return LogLinearProblem.from_steps(learners.TPGFeatures(n_actions).fit(demos).transform(unique), index, stacked)


def _vertex_objective(problem: LogLinearProblem, trusted, n_trusted: float, alpha: float) -> float:
    """min over λ of Λ(λ, w) at the vertex w = 1 on ``trusted`` (the exact, convex λ-step)."""
    w = np.zeros(problem.n_demos)
    w[list(trusted)] = 1.0
    lam, _ = fit_lambda(problem, w, n_trusted, alpha, tol=1e-10)
    return problem.objective(lam, w, n_trusted, alpha)


# the first eight need the swap polish (block-coordinate descent from the three starts stops
# 1e-4 to 9e-2 above the minimum), the last two do not
SMALL = [("missing", "random", 1, 3, 3, 2), ("missing", "random", 2, 2, 4, 3), ("missing", "systematic", 2, 2, 5, 3),
         ("missing", "systematic", 5, 3, 3, 3), ("cold", "random", 4, 2, 4, 3), ("cold", "random", 3, 3, 3, 2),
         ("cold", "systematic", 3, 2, 5, 2), ("cold", "systematic", 5, 3, 3, 3),
         ("missing", "random", 0, 2, 5, 2), ("cold", "systematic", 4, 2, 5, 2)]
SMALL_MISSES = [("missing", "systematic", 5, 2, 5, 2, "3.3e-3"), ("cold", "systematic", 5, 2, 5, 3, "1.5e-2")]


def _small_study(kind: str, spread: str, seed: int, participants: int, trials: int, k: int):
    """The fast solver's fit on a small study, the problem it solved, and M."""
    demos = demo_arrays(generate_study(participants=participants, trials=trials, adversarial=k, kind=kind,
                                       spread=spread, seed=seed))
    n_trusted = float(len(demos) - k)
    fast = faithful(n_trusted).fit(demos)
    problem = _faithful_problem(demos, fast.features.n_actions)
    # the same problem the learner solved
    assert problem.objective(fast.coef_, fast.weights_, n_trusted, fast.alpha) == pytest.approx(fast.objective_,
                                                                                              abs=1e-12)
    return fast, problem, n_trusted


@pytest.mark.parametrize("kind, spread, seed, participants, trials, k", SMALL + [case[:-1] for case in SMALL_MISSES])
def test_fast_solver_is_one_swap_optimal_on_small_studies(kind: str, spread: str, seed: int, participants: int,
                                                          trials: int, k: int) -> None:
    """No single swap (trust j instead of i), refitted exactly, lowers Λ: held in every case, the misses too."""
    fast, problem, n_trusted = _small_study(kind, spread, seed, participants, trials, k)
    trusted = np.flatnonzero(fast.weights_ == 1.0)
    assert len(trusted) == n_trusted and np.all((fast.weights_ == 0.0) | (fast.weights_ == 1.0))
    for i, j in itertools.product(trusted, np.flatnonzero(fast.weights_ == 0.0)):
        swapped = set(trusted) - {i} | {j}
        assert _vertex_objective(problem, swapped, n_trusted, fast.alpha) >= fast.objective_ - 1e-9, (i, j)


@pytest.mark.parametrize("kind, spread, seed, participants, trials, k", SMALL + [
    known_miss(*case[:-1], reason=f"measured: {case[-1]} above the global minimum") for case in SMALL_MISSES])
def test_fast_solver_reaches_the_brute_force_minimum_on_small_studies(kind: str, spread: str, seed: int,
                                                                       participants: int, trials: int,
                                                                       k: int) -> None:
    """The global minimum of Fig. 2, over every vertex w (Λ is linear in w: a minimum is at one)."""
    fast, problem, n_trusted = _small_study(kind, spread, seed, participants, trials, k)
    best = min(_vertex_objective(problem, subset, n_trusted, fast.alpha)
               for subset in itertools.combinations(range(problem.n_demos), int(n_trusted)))
    assert fast.objective_ >= best - 1e-9  # (the brute force is exact: nothing is below it)
    assert fast.objective_ <= best + 1e-9
