"""Radial-basis features for continuous states, in the learners' feature-map protocol.

A feature map turns states into one feature vector per action: ``transform(states)`` is
``(N, n_actions, K)``. Here the state part is a set of Gaussian bumps over the
*standardised* state ``z = (s - mean) / scale``,

    phi_j(s) = exp(-||z(s) - c_j||^2 / (2 sigma^2)),   j = 1 ... n_centers,

optionally followed by ``z`` itself (so the basis contains the linear one) and a constant
1, and the state-action feature is the outer product with the one-hot action:

    f(s, a) = e_a ⊗ [phi(s), z(s), 1]        (K = n_actions * (n_centers + d + 1)).

A policy exp(lambda · f(s, a)) / Z(s) is then a softmax whose per-action logit is a
smooth, local function of the state, not just a linear one.

The centres ``c_j`` are k-means centroids of the demonstrated states (so the bumps sit
where the demonstrations go, in any dimension), or given explicitly; the width ``sigma``
is ``width`` times the median distance from a centre to its nearest neighbour. The
standardisation and the k-means both weight every demonstration equally (a state of a
demonstration of length T counts 1 / T, times the demonstration's weight), matching the
per-demonstration state distribution p~(s, d) of the paper.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from learners.demos import Demo, check_demo_weights, check_states, stack_demos

# A standard deviation below this is a constant coordinate: scale it by 1, not by ~0.
_MIN_SCALE = 1e-8


class RBFFeatures:
    """Gaussian radial-basis state features crossed with a one-hot action.

    Parameters
    ----------
    n_actions:
        Number of discrete actions.
    n_centers:
        Number of Gaussian bumps (k-means centroids of the demonstrated states). Ignored
        when ``centers`` is given.
    width:
        Bump width ``sigma`` in units of the median nearest-centre distance.
    centers:
        Optional explicit centres, ``(n_centers, d)`` in *raw* state coordinates.
    include_linear:
        Also append the standardised state ``z`` (the basis then contains the plain
        state ⊗ one-hot-action features).
    seed:
        Seed of the k-means initialisation.

    Attributes (after ``fit``)
    --------------------------
    n_state_dims_ : int, d.
    mean_, scale_ : (d,) standardisation of the states.
    centers_ : (n_centers, d) centres in standardised coordinates.
    sigma_ : float, the bump width in standardised coordinates.
    n_features_ : int, K.
    """

    def __init__(
        self,
        n_actions: int,
        n_centers: int = 32,
        width: float = 1.0,
        centers: np.ndarray | None = None,
        include_linear: bool = True,
        seed: int = 0,
    ) -> None:
        if n_actions < 1:
            raise ValueError(f"n_actions must be >= 1, got {n_actions}")
        if centers is None and n_centers < 1:
            raise ValueError(f"n_centers must be >= 1, got {n_centers}")
        if width <= 0:
            raise ValueError(f"width must be > 0, got {width}")
        self.n_actions = n_actions
        self.n_centers = n_centers
        self.width = width
        self.centers = centers
        self.include_linear = include_linear
        self.seed = seed

    def fit(self, demos: Sequence[Demo], weights: np.ndarray | None = None) -> "RBFFeatures":
        """Standardise the states and place the centres, from the (weighted) demonstrations."""
        stacked = stack_demos(demos, self.n_actions)
        demo_weights = check_demo_weights(weights, stacked.n_demos)
        if demo_weights.sum() <= 0:
            raise ValueError("at least one demonstration needs a positive weight")
        states = stacked.states
        state_weights = (demo_weights / stacked.lengths)[stacked.demo_index]  # w_d / T_d per state
        self.n_state_dims_ = stacked.n_state_dims
        total = state_weights.sum()
        self.mean_ = state_weights @ states / total
        spread = np.sqrt(state_weights @ (states - self.mean_) ** 2 / total)
        self.scale_ = np.where(spread > _MIN_SCALE, spread, 1.0)
        standardised = self._standardise(states)
        if self.centers is not None:
            self.centers_ = self._standardise(check_states(self.centers, self.n_state_dims_, what="centers"))
        else:
            self.centers_ = _kmeans_centers(standardised, state_weights, self.n_centers, self.seed)
        self.sigma_ = self.width * _median_nearest_distance(self.centers_)
        n_state = len(self.centers_) + (self.n_state_dims_ if self.include_linear else 0) + 1
        self.n_features_ = self.n_actions * n_state
        return self

    def state_features(self, states: np.ndarray) -> np.ndarray:
        """The action-independent part ``[phi(s), z(s), 1]``, shape ``(N, K / n_actions)``."""
        z = self._standardise(check_states(states, self.n_state_dims_))
        squared = ((z[:, None, :] - self.centers_[None, :, :]) ** 2).sum(axis=2)
        parts = [np.exp(-squared / (2.0 * self.sigma_**2))]
        if self.include_linear:
            parts.append(z)
        parts.append(np.ones((len(z), 1)))
        return np.concatenate(parts, axis=1)

    def transform(self, states: np.ndarray) -> np.ndarray:
        """``f(s, a) = e_a ⊗ state_features(s)``, shape ``(N, n_actions, K)``."""
        phi = self.state_features(states)
        eye = np.eye(self.n_actions)
        return (eye[None, :, :, None] * phi[:, None, None, :]).reshape(len(phi), self.n_actions, -1)

    def _standardise(self, states: np.ndarray) -> np.ndarray:
        return (states - self.mean_) / self.scale_


def _kmeans_centers(points: np.ndarray, weights: np.ndarray, n_centers: int, seed: int) -> np.ndarray:
    """Weighted k-means centroids; fewer distinct points than centres gives the points themselves."""
    from sklearn.cluster import KMeans

    distinct = np.unique(points[weights > 0], axis=0)
    if len(distinct) <= n_centers:
        return distinct
    kmeans = KMeans(n_clusters=n_centers, n_init=3, random_state=seed)
    return kmeans.fit(points, sample_weight=weights).cluster_centers_


def _median_nearest_distance(centers: np.ndarray) -> float:
    """Median distance from a centre to its nearest other centre (1 for a single centre)."""
    if len(centers) < 2:
        return 1.0
    distances = np.sqrt(((centers[:, None, :] - centers[None, :, :]) ** 2).sum(axis=2))
    np.fill_diagonal(distances, np.inf)
    return float(np.median(distances.min(axis=1)))
