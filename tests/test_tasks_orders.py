"""The Mallows model of a person's preferred order."""

from __future__ import annotations

import itertools
from collections import Counter

import numpy as np
import pytest
from scipy.stats import chisquare

from tasks import MallowsOrder, kendall_distance

ITEMS = ("a", "b", "c", "d")


def test_kendall_distance_counts_discordant_pairs() -> None:
    assert kendall_distance(ITEMS, ITEMS) == 0
    assert kendall_distance(("b", "a", "c", "d"), ITEMS) == 1
    assert kendall_distance(tuple(reversed(ITEMS)), ITEMS) == 6
    with pytest.raises(ValueError, match="not a permutation"):
        kendall_distance(("a", "b", "c"), ITEMS)


@pytest.mark.parametrize("dispersion", [0.0, 0.3, 1.0])
def test_the_probabilities_sum_to_one(dispersion: float) -> None:
    model = MallowsOrder(ITEMS, dispersion)
    total = sum(model.probability(o) for o in itertools.permutations(ITEMS))
    assert total == pytest.approx(1.0)


def test_dispersion_zero_is_always_the_favourite() -> None:
    rng = np.random.default_rng(0)
    assert {MallowsOrder(ITEMS, 0.0).sample(rng) for _ in range(50)} == {ITEMS}


@pytest.mark.parametrize("dispersion", [0.25, 0.6, 1.0])
def test_repeated_insertion_samples_the_mallows_distribution(dispersion: float) -> None:
    """Chi-square goodness of fit of 6000 draws against the exact pmf over all 24 orders."""
    model = MallowsOrder(ITEMS, dispersion)
    rng = np.random.default_rng(1)
    n = 6000
    counts = Counter(model.sample(rng) for _ in range(n))
    orders = list(itertools.permutations(ITEMS))
    expected = np.array([n * model.probability(o) for o in orders])
    observed = np.array([counts[o] for o in orders])
    keep = expected >= 5  # pool the rare orders into one cell, as chi-square needs
    observed = np.append(observed[keep], observed[~keep].sum())
    expected = np.append(expected[keep], expected[~keep].sum())
    if expected[-1] == 0:
        observed, expected = observed[:-1], expected[:-1]
    assert chisquare(observed, expected).pvalue > 1e-3


def test_a_bad_model_is_refused() -> None:
    with pytest.raises(ValueError, match="dispersion"):
        MallowsOrder(ITEMS, 1.5)
    with pytest.raises(ValueError, match="repeat"):
        MallowsOrder(("a", "a"), 0.5)
