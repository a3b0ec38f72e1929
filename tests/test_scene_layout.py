"""The layout: validated once for the worst case of the jitter, so every seed's draw is valid."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from teabot.world.layout import CLEARANCE, DEFAULT_JITTER, FOOTPRINT, NOMINAL_POSITIONS, WORKSPACE, sample_offsets, validate_layout
from teabot.props import PROP_FILES


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), jitter=st.floats(0.0, DEFAULT_JITTER))
def test_every_draw_of_a_valid_layout_keeps_props_apart_and_in_the_workspace(seed: int, jitter: float) -> None:
    layout = validate_layout(None, jitter)
    offsets = sample_offsets(np.random.default_rng(seed), jitter)
    placed = {name: (layout[name][0] + dx, layout[name][1] + dy) for name, (dx, dy) in offsets.items()}
    (x_lo, x_hi), (y_lo, y_hi) = WORKSPACE
    for name, (x, y) in placed.items():
        assert abs(offsets[name][0]) <= jitter and abs(offsets[name][1]) <= jitter
        assert x_lo <= x - FOOTPRINT[name] and x + FOOTPRINT[name] <= x_hi
        assert y_lo <= y - FOOTPRINT[name] and y + FOOTPRINT[name] <= y_hi
    for i, a in enumerate(PROP_FILES):
        for b in PROP_FILES[i + 1 :]:
            assert math.dist(placed[a], placed[b]) - FOOTPRINT[a] - FOOTPRINT[b] >= CLEARANCE


def test_overrides_move_only_the_named_entries() -> None:
    layout = validate_layout({"cup": (0.41, 0.01)}, DEFAULT_JITTER)
    assert layout["cup"] == (0.41, 0.01)
    assert all(layout[name] == NOMINAL_POSITIONS[name] for name in PROP_FILES if name != "cup")


def test_a_jitter_that_could_make_props_touch_is_rejected() -> None:
    with pytest.raises(ValueError, match="option jitter: .* may come within"):
        validate_layout(None, 0.03)
    with pytest.raises(ValueError, match="option jitter must be a finite distance"):
        validate_layout(None, float("nan"))
