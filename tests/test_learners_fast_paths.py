"""The fast solver's shortcuts give what the plain computations give.

Each shortcut (stacked idle/stop steps, the Newton kernel) and the count matrix are
checked against the straightforward computations.
"""

from __future__ import annotations

import numpy as np
import pytest

import learners
import learners.alternation as alternation
import learners.loglinear as loglinear
import learners.newton as newton
from learners.demos import drop_idle_steps, stack_demos
from learners.loglinear import LogLinearProblem
from learners.termination import with_stop_steps
from test_learners_data import N_ACTIONS, chain_study

FIELDS = ("states", "actions", "demo_index", "lengths", "next_states", "has_next")


@pytest.mark.parametrize("skip_idle_steps, model_termination", [(True, True), (True, False), (False, True)])
def test_stacked_idle_and_stop_steps_equal_the_list_path(skip_idle_steps: bool, model_termination: bool) -> None:
    demos, _ = chain_study(6, 3, idle_rate=0.3, seed=4)
    demos.append((np.zeros((3, 5)), np.array([5, 5])))  # nothing changes: every step is kept
    model = learners.RMaxEnt(learners.PrecedenceFeatures(N_ACTIONS), skip_idle_steps=skip_idle_steps,
                             model_termination=model_termination)
    _, fast = model._prepare(demos)
    expected = drop_idle_steps(demos) if skip_idle_steps else demos
    n_actions = N_ACTIONS
    if model_termination:
        expected, n_actions = with_stop_steps(expected, N_ACTIONS), N_ACTIONS + 1
    plain = stack_demos(expected, n_actions)
    for field in FIELDS:
        assert np.array_equal(getattr(fast, field), getattr(plain, field)), field


def test_count_matrix_is_the_per_step_construction_and_keeps_ties() -> None:
    demos, _ = chain_study(6, 3, idle_rate=0.3, seed=5)
    demos = demos + demos[:2]  # two identical pairs: their ℓ must tie exactly
    stacked = stack_demos(demos, N_ACTIONS)
    unique, index = LogLinearProblem.aggregate(stacked)
    problem = LogLinearProblem.from_steps(learners.TPGFeatures(N_ACTIONS).fit(demos).transform(unique), index, stacked)
    rows = index * N_ACTIONS + stacked.actions  # the plain construction of C, by scipy
    from scipy import sparse
    plain = sparse.csr_matrix((1.0 / stacked.lengths[stacked.demo_index], (stacked.demo_index, rows)),
                              shape=problem.counts.shape)
    np.testing.assert_allclose(problem.counts.toarray(), plain.toarray(), rtol=1e-15)
    ell = problem.demo_loglik(np.random.default_rng(0).normal(size=problem.n_features))
    assert ell[-2] == ell[0] and ell[-1] == ell[1]


@pytest.mark.parametrize("features", ["state-action", "tpg"])
def test_kernel_matches_the_problem_objective_and_hessian(features: str) -> None:
    demos, _ = chain_study(6, 2, idle_rate=0.2, seed=1)
    feature_map = (learners.StateActionFeatures(N_ACTIONS) if features == "state-action"
                   else learners.TPGFeatures(N_ACTIONS)).fit(demos)
    stacked = stack_demos(demos, N_ACTIONS)
    unique, index = LogLinearProblem.aggregate(stacked)
    problem = LogLinearProblem.from_steps(feature_map.transform(unique), index, stacked)
    rng = np.random.default_rng(2)
    w = np.r_[np.ones(5), 0.5, 0.0, 0.0]  # some states unvisited, one fractional weight
    lam = rng.normal(size=problem.n_features)
    kernel = newton.Kernel(problem, w, 5.5, 0.03)
    value, grad, pi = kernel.evaluate(lam)
    expected_value, expected_grad = problem.lambda_objective(lam, w, 5.5, 0.03)
    assert value == pytest.approx(expected_value, rel=1e-12)
    np.testing.assert_allclose(grad, expected_grad, atol=1e-12)
    np.testing.assert_allclose(kernel.hessian(pi), problem.lambda_hessian(lam, w, 5.5, 0.03), atol=1e-12)


def test_sparse_feature_rows_give_what_dense_rows_give(monkeypatch: pytest.MonkeyPatch) -> None:
    """Per-action TPG features kept as CSR (as at 30 steps): the same log-policy, objective,
    gradients and Hessian as dense rows, and identical demonstrations still tie exactly."""
    demos, _ = chain_study(6, 3, idle_rate=0.3, seed=5)
    demos = demos + demos[:2]
    feature_map = learners.TPGFeatures(N_ACTIONS).fit(demos)
    stacked = stack_demos(demos, N_ACTIONS)
    unique, index = LogLinearProblem.aggregate(stacked)
    tensor = feature_map.transform(unique)
    dense = LogLinearProblem.from_steps(tensor, index, stacked)
    monkeypatch.setattr(loglinear, "SPARSE_MIN_ENTRIES", 1)  # this small problem goes sparse too
    sparse_rows = LogLinearProblem.from_steps(tensor, index, stacked)
    assert sparse_rows.is_sparse and not dense.is_sparse
    np.testing.assert_array_equal(sparse_rows.features, tensor)
    rng = np.random.default_rng(3)
    lam, w = rng.normal(size=dense.n_features), rng.uniform(size=dense.n_demos)
    np.testing.assert_allclose(sparse_rows.log_policy(lam), dense.log_policy(lam), atol=1e-12)
    np.testing.assert_allclose(sparse_rows.demo_loglik_grad(lam), dense.demo_loglik_grad(lam), atol=1e-12)
    for got, expected in zip(sparse_rows.lambda_objective(lam, w, 5.0, 0.1), dense.lambda_objective(lam, w, 5.0, 0.1)):
        np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(sparse_rows.lambda_hessian(lam, w, 5.0, 0.1), dense.lambda_hessian(lam, w, 5.0, 0.1),
                               atol=1e-12)
    ell = sparse_rows.demo_loglik(lam)
    assert ell[-2] == ell[0] and ell[-1] == ell[1]


def test_near_ties_are_broken_by_index() -> None:
    """Scores equal but for round-off: the lower index is trusted, whichever is larger by 1e-16."""
    scores = np.array([-0.7, -0.3 + 1e-16, -0.3, -0.3 - 2e-16, -0.9])
    assert list(alternation.top_weights(scores, 2)) == [0, 1, 1, 0, 0]
    assert list(alternation.top_weights(scores[::-1], 2)) == [0, 1, 1, 0, 0]


@pytest.mark.parametrize("repeats", [10, 100])
def test_a_repeated_study_has_the_same_graph(repeats: int) -> None:
    """Weighted sums over many copies round either side of a threshold met exactly; the graph must not care."""
    demos, _ = chain_study(6, 2, idle_rate=0.2, seed=8)
    for features in (learners.TPGFeatures(N_ACTIONS), learners.PrecedenceFeatures(N_ACTIONS, min_support=0.5)):
        once = features.fit(demos, np.full(len(demos), 5 / 6)).graph_
        repeated = features.fit(demos * repeats, np.full(len(demos) * repeats, 5 / 6)).graph_
        assert (repeated.effects, repeated.predecessors) == (once.effects, once.predecessors)
