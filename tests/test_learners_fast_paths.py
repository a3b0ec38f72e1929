"""The fast solver's shortcuts give what the plain computations give.

Each shortcut (stacked idle/stop steps, aggregation by lexsort, the visited-state kernel
with its sparse Hessian, the batched 1-swap fits, the vectorised precedence transform) is
checked against the straightforward computation it replaces.
"""

from __future__ import annotations

import numpy as np
import pytest

import learners
import learners.solvers as solvers
from learners.demos import drop_idle_steps, stack_demos
from learners.loglinear import LogLinearProblem
from learners.termination import with_stop_steps
from test_learners_data import N_ACTIONS, chain_study
from test_learners_rmaxent import fixed_rmaxent, random_problem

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


def test_aggregation_orders_states_as_np_unique() -> None:
    rng = np.random.default_rng(0)
    for trial in range(100):
        states = rng.integers(-1, 2, size=(int(rng.integers(1, 40)), int(rng.integers(1, 5)))) * 0.5
        if trial % 4 == 0:
            states = rng.normal(size=states.shape)
        stacked = stack_demos([(states, np.zeros(len(states), int))], 1)
        unique, index = LogLinearProblem.aggregate(stacked)
        expected, expected_index = np.unique(stacked.states, axis=0, return_inverse=True)
        assert np.array_equal(unique, expected) and np.array_equal(index, expected_index.ravel())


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
    kernel = solvers._Kernel(problem, w, 5.5, 0.03)
    value, grad, mass = kernel.evaluate(lam)
    expected_value, expected_grad = problem.lambda_objective(lam, w, 5.5, 0.03)
    assert value == pytest.approx(expected_value, rel=1e-12)
    np.testing.assert_allclose(grad, expected_grad, atol=1e-12)
    np.testing.assert_allclose(kernel.hessian(mass), problem.lambda_hessian(lam, w, 5.5, 0.03), atol=1e-12)


@pytest.mark.parametrize("seed", range(8))
def test_batched_swap_fits_change_nothing(seed: int, monkeypatch: pytest.MonkeyPatch) -> None:
    demos = random_problem(seed, n_demos=10)
    fast = fixed_rmaxent(3, n_trusted=7, solver="fast").fit(demos)
    # every candidate undecided: each is alternated exactly, as without the batched fits
    monkeypatch.setattr(solvers, "_fit_swaps", lambda solution, scores, pairs, *args: (
        np.repeat(solution.lam[None, :], len(pairs), axis=0), np.full(len(pairs), solvers.UNDECIDED)))
    plain = fixed_rmaxent(3, n_trusted=7, solver="fast").fit(demos)
    assert fast.objective_ == pytest.approx(plain.objective_, abs=1e-10)
    assert np.array_equal(fast.weights_, plain.weights_)


def _precedence_transform_by_loops(feature_map: learners.PrecedenceFeatures, states: np.ndarray) -> np.ndarray:
    bits = states > 0.5
    graph = feature_map.graph_
    out = np.zeros((len(bits), feature_map.n_actions, 5))
    for a, effect in enumerate(graph.effects):
        if effect < 0:
            out[:, a, 4] = 1.0
            continue
        progress = ~bits[:, effect]
        enabled = np.all(bits[:, [graph.effects[b] for b in graph.predecessors[a]]], axis=1)
        violation = np.any(bits[:, [graph.effects[c] for c in graph.successors[a]]], axis=1)
        out[:, a, :4] = np.column_stack([progress, enabled, progress & enabled, violation])
    return out


def test_precedence_transform_equals_the_per_action_loops() -> None:
    demos, _ = chain_study(5, 3, idle_rate=0.2, seed=3)
    rng = np.random.default_rng(5)
    states = (rng.random((40, 5)) < 0.5).astype(float)
    for min_support in (1.0, 0.6, 0.3):
        feature_map = learners.PrecedenceFeatures(N_ACTIONS, min_support=min_support).fit(
            demos, rng.random(len(demos)))
        assert np.array_equal(feature_map.transform(states), _precedence_transform_by_loops(feature_map, states))


def test_tpg_transform_equals_the_per_term_loop() -> None:
    demos, _ = chain_study(5, 3, idle_rate=0.2, seed=6)
    rng = np.random.default_rng(7)
    states = (rng.random((40, 5)) < 0.5).astype(float)
    for min_support in (0.9, 0.5, 0.3):
        feature_map = learners.TPGFeatures(N_ACTIONS, min_support=min_support).fit(demos, rng.random(len(demos)))
        expected = np.zeros((len(states), N_ACTIONS, feature_map.n_features_))
        for k, (a, coords) in enumerate(feature_map.terms_):
            expected[:, a, k] = np.all(states[:, list(coords)] > 0.5, axis=1)
        assert np.array_equal(feature_map.transform(states), expected)


@pytest.mark.parametrize("repeats", [10, 100])
def test_a_repeated_study_has_the_same_graph(repeats: int) -> None:
    """Weighted sums over many copies round either side of a threshold met exactly; the graph must not care."""
    demos, _ = chain_study(6, 2, idle_rate=0.2, seed=8)
    for features in (learners.TPGFeatures(N_ACTIONS), learners.PrecedenceFeatures(N_ACTIONS, min_support=0.5)):
        once = features.fit(demos, np.full(len(demos), 5 / 6)).graph_
        repeated = features.fit(demos * repeats, np.full(len(demos) * repeats, 5 / 6)).graph_
        assert (repeated.effects, repeated.predecessors) == (once.effects, once.predecessors)
