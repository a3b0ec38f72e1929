"""The robust-imitation peers (ILEED, the expert/adversary EM, segment filtering, ITLM) and
the estimator protocol that every learner follows (:mod:`learners.estimator`)."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.exceptions import NotFittedError

import learners
from tasks import ACTIONS, generate_study
from teabot.run.learning import demo_arrays, plan_makes_tea, plan_tea

N_ACTIONS = len(ACTIONS)
D = 36
# The tea set-up of the log-linear learners: precedence features, idle steps skipped, termination modelled.
TEA = dict(skip_idle_steps=True, model_termination=True)


def _peer(name: str, n_trusted: float | str = "auto", seed: int = 0) -> learners.DemoEstimator:
    features = learners.PrecedenceFeatures(N_ACTIONS)
    if name == "ileed":
        return learners.ILEED(features, random_state=seed, **TEA)
    if name == "mixture":
        return learners.ExpertAdversaryEM(features, n_trusted=n_trusted, random_state=seed, **TEA)
    if name == "segments":
        return learners.SegmentFilter(features, random_state=seed, **TEA)
    if name == "trimmed":
        return learners.TrimmedBC(features, n_trusted=n_trusted, random_state=seed, **TEA)
    raise AssertionError(name)


PEERS = ("ileed", "mixture", "segments", "trimmed")


def _study(adversarial: int, seed: int = 1000, kind: str = "missing"):
    demos = generate_study(participants=3, trials=12, adversarial=adversarial, kind=kind, spread="random", seed=seed)
    labels = np.array([d.label == "adversarial" for d in demos])
    return demo_arrays(demos), [d.participant for d in demos], labels


@pytest.fixture(scope="module")
def clean():
    return _study(0)


@pytest.fixture(scope="module")
def easy():
    return _study(6)


@pytest.mark.parametrize("name", PEERS)
def test_peer_recovers_the_clean_policy(name, clean):
    demos, groups, _ = clean
    model = _peer(name, n_trusted=D).fit(demos, groups)
    assert plan_makes_tea(plan_tea(model))
    states = np.vstack([s[:len(a)] for s, a in demos])
    proba = model.predict_proba(states)
    assert proba.shape == (len(states), N_ACTIONS)
    np.testing.assert_allclose(proba.sum(axis=1), 1.0)
    assert model.weights_.shape == (D,) and np.all((0 <= model.weights_) & (model.weights_ <= 1))
    assert model.fit_seconds_ > 0


@pytest.mark.parametrize("name", PEERS)
def test_peer_trusts_adversaries_less(name, easy):
    demos, groups, adversarial = easy
    model = _peer(name, n_trusted=D - 6).fit(demos, groups)
    assert model.weights_[adversarial].mean() < model.weights_[~adversarial].mean()


def test_mixture_ranks_every_adversary_below_every_correct_demonstration(easy):
    """Its posteriors all exceed 0.5 here (one wrong step does not make an adversary of a
    demonstration), but their order separates the two."""
    demos, groups, adversarial = easy
    weights = _peer("mixture", n_trusted=D - 6).fit(demos).weights_
    assert weights[adversarial].max() < weights[~adversarial].min()


def test_trimmed_with_m_known_flags_the_adversaries(easy):
    demos, _, adversarial = easy
    weights = _peer("trimmed", n_trusted=D - 6).fit(demos).weights_
    np.testing.assert_array_equal(weights < 0.5, adversarial)


def test_ileed_models_demonstrators_by_groups(easy):
    demos, groups, _ = easy
    by_participant = _peer("ileed").fit(demos, groups)
    assert by_participant.omega_.shape[0] == 3
    for participant in set(groups):  # one demonstrator index per participant
        assert len({g for g, p in zip(by_participant.groups_, groups) if p == participant}) == 1
    assert _peer("ileed").fit(demos).omega_.shape[0] == D  # without groups: one demonstrator per demonstration


@pytest.mark.parametrize("name", PEERS)
def test_peer_is_deterministic_for_a_seed(name, easy):
    demos, groups, _ = easy
    first = _peer(name, seed=3).fit(demos, groups)
    second = _peer(name, seed=3).fit(demos, groups)
    np.testing.assert_array_equal(first.weights_, second.weights_)
    np.testing.assert_array_equal(first.coef_, second.coef_)


def _all_estimators() -> list[learners.DemoEstimator]:
    return [*(_peer(name) for name in PEERS), learners.RMaxEnt(learners.PrecedenceFeatures(N_ACTIONS), **TEA),
            learners.MaxEnt(learners.StateActionFeatures(N_ACTIONS)),
            learners.BehaviorCloning(N_ACTIONS, hidden_layer_sizes=(8,), max_iter=50)]


@pytest.mark.parametrize("estimator", _all_estimators(), ids=lambda e: type(e).__name__)
def test_estimator_protocol(estimator, easy):
    demos, groups, _ = easy
    with pytest.raises(NotFittedError):
        estimator.predict_proba(demos[0][0])
    params = estimator.get_params()
    copy = clone(estimator)
    assert type(copy) is type(estimator) and copy is not estimator
    assert copy.get_params().keys() == params.keys()
    assert copy.set_params(**params).get_params() == params  # the round trip
    fitted = copy.fit(demos, groups)
    assert fitted is copy and fitted.predict(demos[0][0]).shape == (len(demos[0][0]),)
    assert fitted.weights_.shape == (D,) and 0 < fitted.fit_seconds_ < 60  # measured, not a default 0
    with pytest.raises(NotFittedError):  # cloning gives an unfitted copy
        clone(fitted).predict_proba(demos[0][0])


@pytest.mark.parametrize("name", PEERS)
def test_peer_rejects_bad_input(name):
    good = (np.zeros((3, 6)), np.array([0, 1]))
    with pytest.raises(ValueError, match="no demonstrations"):
        _peer(name).fit([])
    with pytest.raises(ValueError, match="action index 9"):
        _peer(name).fit([(np.zeros((3, 6)), np.array([0, 9]))])
    with pytest.raises(ValueError, match="states for"):
        _peer(name).fit([(np.zeros((5, 6)), np.array([0, 1]))])
    with pytest.raises(ValueError, match="alpha"):
        _peer(name).set_params(alpha=-1.0).fit([good, good])


@pytest.mark.parametrize("name", ["mixture", "trimmed"])
def test_peer_rejects_n_trusted_out_of_range(name):
    good = (np.zeros((3, 6)), np.array([0, 1]))
    with pytest.raises(ValueError, match="exceeds the number of demonstrations"):
        _peer(name, n_trusted=3).fit([good, good])
    with pytest.raises(ValueError, match="must be > 0"):
        _peer(name, n_trusted=0).fit([good, good])


def test_ileed_rejects_groups_of_the_wrong_length():
    good = (np.zeros((3, 6)), np.array([0, 1]))
    with pytest.raises(ValueError, match="one demonstrator per demonstration"):
        _peer("ileed").fit([good, good], groups=["p1"])


def test_behavior_cloning_checks_n_actions_in_fit():
    model = learners.BehaviorCloning(0)  # constructing stores, fit validates (clone must work)
    with pytest.raises(ValueError, match="n_actions"):
        model.fit([(np.zeros((2, 6)), np.array([0, 0]))])
