"""R-MaxEnt and MaxEnt: the Fig. 2 objective, both solvers, weights, M = "auto"."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import learners
from learners.loglinear import LogLinearProblem
from learners.rmaxent import count_within_tolerance
from learners.solvers import fit_lambda, top_weights
from test_learners_data import N_ACTIONS, chain_study


def random_problem(seed: int, n_demos: int = 8, n_actions: int = 3, n_dims: int = 2) -> list:
    """Continuous random states, actions from a random softmax policy (noisy: not separable)."""
    rng = np.random.default_rng(seed)
    truth = rng.normal(size=(n_actions, n_dims + 1))
    demos = []
    for _ in range(n_demos):
        states = rng.normal(size=(int(rng.integers(3, 8)), n_dims))
        logits = np.hstack([states, np.ones((len(states), 1))]) @ truth.T
        p = np.exp(logits - logits.max(axis=1, keepdims=True))
        p /= p.sum(axis=1, keepdims=True)
        demos.append((states, np.array([rng.choice(n_actions, p=row) for row in p])))
    return demos


def fixed_rmaxent(n_actions: int, n_trusted: float, solver: str, alpha: float = 1e-2, **options) -> learners.RMaxEnt:
    return learners.RMaxEnt(learners.StateActionFeatures(n_actions), n_trusted=n_trusted, solver=solver,
                            alpha=alpha, refit_features=False, **options)


def test_with_every_weight_one_the_policy_is_unpenalised_multinomial_logistic_regression() -> None:
    from sklearn.linear_model import LogisticRegression

    demos = random_problem(0, n_demos=10, n_dims=3)
    states = np.vstack([s for s, _ in demos])
    actions = np.concatenate([a for _, a in demos])
    per_step = np.concatenate([np.full(len(a), 1 / len(a)) for _, a in demos])  # p~(s, d) uniform over d's steps
    reference = LogisticRegression(C=np.inf, tol=1e-12, max_iter=100_000).fit(states, actions, sample_weight=per_step)
    probe = np.random.default_rng(1).normal(size=(50, 3))
    for model in (learners.MaxEnt(learners.StateActionFeatures(3), alpha=0.0, tol=1e-12),
                  fixed_rmaxent(3, n_trusted=10, solver="fast", alpha=0.0)):
        model.fit(demos)
        assert np.all(model.weights_ == 1.0)
        for x in (states, probe):
            assert np.max(np.abs(model.predict_proba(x) - reference.predict_proba(x))) < 1e-4


def test_joint_gradient_matches_finite_differences() -> None:
    demos = random_problem(2)
    stacked = learners.demos.stack_demos(demos, 3)
    unique, index = LogLinearProblem.aggregate(stacked)
    features = learners.StateActionFeatures(3).fit(demos)
    problem = LogLinearProblem.from_steps(features.transform(unique), index, stacked)
    rng = np.random.default_rng(0)
    x = np.r_[rng.normal(size=problem.n_features), rng.random(len(demos))]
    _, grad = problem.joint_objective(x, 5.0, 0.1)
    numeric = np.array([(problem.joint_objective(x + h, 5.0, 0.1)[0] - problem.joint_objective(x - h, 5.0, 0.1)[0])
                        / 2e-6 for h in np.eye(len(x)) * 1e-6])
    assert np.max(np.abs(grad - numeric)) < 1e-6


def test_top_weights_solve_the_lp_over_the_capped_simplex() -> None:
    scores = np.array([0.3, -1.0, 0.9, 0.3, -0.2])
    assert list(top_weights(scores, 3)) == [1, 0, 1, 1, 0]
    fractional = top_weights(scores, 2.5)
    assert list(fractional) == [1, 0, 1, 0.5, 0] and fractional.sum() == 2.5


@pytest.mark.parametrize("seed", range(12))
def test_fast_solver_is_never_worse_than_slsqp(seed: int) -> None:
    demos = random_problem(seed)
    fast = fixed_rmaxent(3, n_trusted=5, solver="fast").fit(demos)
    sqp = fixed_rmaxent(3, n_trusted=5, solver="sqp").fit(demos)
    assert fast.objective_ <= sqp.objective_ + 1e-7
    assert set(np.unique(fast.weights_)) <= {0.0, 1.0} and fast.weights_.sum() == 5


@pytest.mark.parametrize("seed", range(5))
def test_fast_solver_finds_the_brute_force_optimum(seed: int) -> None:
    demos = random_problem(seed + 10)
    stacked = learners.demos.stack_demos(demos, 3)
    unique, index = LogLinearProblem.aggregate(stacked)
    problem = LogLinearProblem.from_steps(learners.StateActionFeatures(3).fit(demos).transform(unique), index, stacked)
    best = np.inf
    for subset in itertools.combinations(range(len(demos)), 5):  # C(8, 5) = 56 convex problems
        w = np.zeros(len(demos))
        w[list(subset)] = 1.0
        lam, _ = fit_lambda(problem, w, 5, 1e-2, tol=1e-10)
        best = min(best, problem.objective(lam, w, 5, 1e-2))
    fast = fixed_rmaxent(3, n_trusted=5, solver="fast").fit(demos)
    assert fast.objective_ == pytest.approx(best, abs=1e-6)


def test_fractional_m_gives_one_fractional_weight() -> None:
    model = fixed_rmaxent(3, n_trusted=4.5, solver="fast").fit(random_problem(3))
    fractional = model.weights_[(model.weights_ > 0) & (model.weights_ < 1)]
    assert list(fractional) == [0.5] and model.weights_.sum() == pytest.approx(4.5)


@pytest.mark.parametrize("features", [learners.TPGFeatures, learners.PrecedenceFeatures])
@pytest.mark.parametrize("solver", ["fast", "sqp"])
def test_wrong_demonstrations_get_weight_zero(features, solver: str) -> None:
    demos, wrong = chain_study(12, 3, seed=1)
    model = learners.RMaxEnt(features(N_ACTIONS), n_trusted=12, solver=solver).fit(demos)
    assert list(model.weights_ < 0.5) == list(wrong)


def test_nothing_is_flagged_without_wrong_demonstrations() -> None:
    demos, _ = chain_study(24, 0, idle_rate=0.2, seed=2)
    for n_trusted in (24, "auto"):
        model = learners.RMaxEnt(learners.PrecedenceFeatures(N_ACTIONS), n_trusted=n_trusted,
                                 skip_idle_steps=True).fit(demos)
        assert np.all(model.weights_ >= 0.5) and model.n_trusted_ == 24


def test_auto_estimates_the_number_of_correct_demonstrations() -> None:
    # (With a dozen demonstrations a core of six can share an order by chance and "auto"
    # distrusts the others; see the report. Two dozen make that unlikely.)
    demos, wrong = chain_study(24, 6, idle_rate=0.1, seed=4)
    model = learners.RMaxEnt(learners.PrecedenceFeatures(N_ACTIONS), n_trusted="auto", skip_idle_steps=True).fit(demos)
    assert model.n_trusted_ == 24
    assert list(model.weights_ < 0.5) == list(wrong)


def test_count_within_tolerance_never_goes_below_the_core() -> None:
    scores = np.array([-1.0, -1.0, -1.1, -1.2, -3.0, -3.5])
    assert count_within_tolerance(scores, 3, 0.6) == 4
    assert count_within_tolerance(scores, 3, 0.0) == 3
    assert count_within_tolerance(scores, 3, 5.0) == 6


def test_estimators_report_their_fit() -> None:
    demos, _ = chain_study(6, 2)
    for model in (learners.RMaxEnt(learners.TPGFeatures(N_ACTIONS), n_trusted=6), learners.MaxEnt(
            learners.TPGFeatures(N_ACTIONS))):
        model.fit(demos)
        assert model.weights_.shape == (8,) and np.isfinite(model.objective_)
        assert model.n_iter_ >= 1 and model.fit_seconds_ > 0
        proba = model.predict_proba(demos[0][0])
        assert proba.shape == (len(demos[0][0]), N_ACTIONS) and np.allclose(proba.sum(axis=1), 1)
        assert np.array_equal(model.predict(demos[0][0]), np.argmax(proba, axis=1))


@pytest.mark.parametrize("n_trusted, message", [
    (0, "must be > 0"), (-2, "must be > 0"), (9, "exceeds the number of demonstrations D = 8"),
    ("most", "a number or 'auto'"), (True, "finite number"), (float("nan"), "finite number"),
])
def test_bad_n_trusted_is_a_value_error(n_trusted, message: str) -> None:
    demos, _ = chain_study(6, 2)
    with pytest.raises(ValueError, match=message):
        learners.RMaxEnt(learners.TPGFeatures(N_ACTIONS), n_trusted=n_trusted).fit(demos)


def test_bad_solver_and_bad_states_are_value_errors() -> None:
    demos, _ = chain_study(6, 2)
    with pytest.raises(ValueError, match="solver must be one of fast, sqp"):
        learners.RMaxEnt(learners.TPGFeatures(N_ACTIONS), n_trusted=4, solver="newton").fit(demos)
    model = learners.RMaxEnt(learners.TPGFeatures(N_ACTIONS), n_trusted=6).fit(demos)
    with pytest.raises(ValueError, match="length 3, expected 5"):
        model.predict_proba(np.zeros((1, 3)))
    with pytest.raises(ValueError, match="demonstration 0 has no steps"):
        model.fit([(np.zeros((0, 5)), np.zeros(0, dtype=int))])
