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

Demo = tuple[np.ndarray, np.ndarray]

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
        states, state_weights = _pooled_states(demos, weights)
        total = state_weights.sum()
        self.mean_ = state_weights @ states / total
        spread = np.sqrt(state_weights @ (states - self.mean_) ** 2 / total)
        self.scale_ = np.where(spread > _MIN_SCALE, spread, 1.0)
        standardised = self._standardise(states)
        if self.centers is not None:
            self.centers_ = self._standardise(np.asarray(self.centers, dtype=float))
        else:
            self.centers_ = _kmeans_centers(standardised, state_weights, self.n_centers, self.seed)
        self.sigma_ = self.width * _median_nearest_distance(self.centers_)
        n_state = len(self.centers_) + (states.shape[1] if self.include_linear else 0) + 1
        self.n_features_ = self.n_actions * n_state
        return self

    def state_features(self, states: np.ndarray) -> np.ndarray:
        """The action-independent part ``[phi(s), z(s), 1]``, shape ``(N, K / n_actions)``."""
        z = self._standardise(np.atleast_2d(np.asarray(states, dtype=float)))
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
        if states.shape[-1] != len(self.mean_):
            raise ValueError(f"states have {states.shape[-1]} coordinates, the features were fit on {len(self.mean_)}")
        return (states - self.mean_) / self.scale_


def _pooled_states(demos: Sequence[Demo], weights: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """All demonstrated states, and a weight per state: w_d / T_d (each demonstration counts once)."""
    if len(demos) == 0:
        raise ValueError("no demonstrations to fit the features on")
    demo_weights = np.ones(len(demos)) if weights is None else np.asarray(weights, dtype=float)
    if demo_weights.shape != (len(demos),) or np.any(demo_weights < 0) or demo_weights.sum() <= 0:
        raise ValueError(f"weights must be {len(demos)} non-negative numbers, not all zero")
    states = [np.atleast_2d(np.asarray(s, dtype=float)) for s, _ in demos]
    if any(len(s) == 0 for s in states):
        raise ValueError("a demonstration has no states")
    per_state = [np.full(len(s), w / len(s)) for s, w in zip(states, demo_weights)]
    return np.concatenate(states), np.concatenate(per_state)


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
