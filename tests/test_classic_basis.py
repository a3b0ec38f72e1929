"""The RBF state-action basis in the learners' feature-map protocol."""

import numpy as np
import pytest

from learners.basis import RBFFeatures


def _demos(seed=0):
    rng = np.random.default_rng(seed)
    return [(rng.normal(size=(30, 2)) * [1.0, 0.01], rng.integers(3, size=30)) for _ in range(4)]


def test_transform_is_state_features_crossed_with_one_hot_action():
    features = RBFFeatures(n_actions=3, n_centers=8).fit(_demos())
    states = np.random.default_rng(1).normal(size=(5, 2))
    f = features.transform(states)
    phi = features.state_features(states)
    assert f.shape == (5, 3, features.n_features_) and features.n_features_ == 3 * phi.shape[1]
    assert phi.shape[1] == 8 + 2 + 1  # bumps, standardised state, bias
    for a in range(3):
        block = f[:, a].reshape(5, 3, -1)
        np.testing.assert_allclose(block[:, a], phi)
        assert np.all(np.delete(block, a, axis=1) == 0)


def test_standardisation_weights_each_demo_equally_and_bumps_peak_at_centres():
    demos = [(np.zeros((10, 1)), np.zeros(10, int)), (np.full((90, 1), 2.0), np.zeros(90, int))]
    features = RBFFeatures(n_actions=1, n_centers=2).fit(demos)
    np.testing.assert_allclose(features.mean_, [1.0])  # not 1.8: each demonstration counts once
    features = RBFFeatures(n_actions=1, n_centers=2).fit(demos, weights=np.array([0.0, 1.0]))
    np.testing.assert_allclose(features.mean_, [2.0])
    centre = features.centers_[0] * features.scale_ + features.mean_
    assert features.state_features(centre[None])[0, 0] == pytest.approx(1.0)


def test_explicit_centres_and_bad_input():
    features = RBFFeatures(n_actions=3, centers=np.array([[0.0, 0.0], [1.0, 0.0]])).fit(_demos())
    assert features.centers_.shape == (2, 2)
    with pytest.raises(ValueError):
        features.transform(np.zeros((3, 5)))
    with pytest.raises(ValueError):
        RBFFeatures(n_actions=2).fit([])
    with pytest.raises(ValueError):
        RBFFeatures(n_actions=2, width=0)


def test_an_action_outside_the_map_is_an_error():
    with pytest.raises(ValueError, match="action index"):
        RBFFeatures(n_actions=2).fit(_demos())
