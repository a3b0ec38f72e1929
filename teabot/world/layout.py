"""Where the props stand: a nominal layout, its validation, and seeded jitter.

Each layout entry (a prop file, see :data:`teabot.props.PROP_FILES`) stands at a nominal
position (x, y) on the table top, inside the arms' workspace, and occupies a disc of
radius :data:`FOOTPRINT` around it. At every reset each entry is shifted by an offset drawn
uniformly from the square [-jitter, jitter]^2. A layout is *possible* when, for every shift
the jitter allows, no two footprints come closer than :data:`CLEARANCE` and every
footprint stays inside :data:`WORKSPACE`; this is checked once, from the nominal
positions and the jitter (worst case: two entries moving towards each other by
2·sqrt(2)·jitter), so a possible layout is possible for every seed.
"""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from teabot.props import PROP_FILES, PROPS, XY

# Nominal positions (m, world frame, table top z = 0) and the radius (m) of the disc each
# entry occupies on the table: the props' own (teabot.props.Prop.nominal, .footprint).
NOMINAL_POSITIONS: dict[str, XY] = {prop.name: prop.nominal for prop in PROPS}
FOOTPRINT: dict[str, float] = {prop.name: prop.footprint for prop in PROPS}
CLEARANCE = 0.01  # m between footprints, for a hand's fingers
WORKSPACE = ((0.20, 0.60), (-0.33, 0.33))  # (x range, y range) that footprints stay inside
DEFAULT_JITTER = 0.01  # m


def validate_layout(positions: Mapping[str, XY] | None, jitter: float) -> dict[str, XY]:
    """The nominal positions with ``positions`` overriding some, checked for every jitter.

    Raises ``ValueError`` naming the option (``positions`` or ``jitter``) and the entries
    at fault when an entry is unknown, the jitter is negative, two footprints may touch or
    one may leave the workspace.
    """
    if not (isinstance(jitter, (int, float)) and math.isfinite(jitter) and jitter >= 0):
        raise ValueError(f"option jitter must be a finite distance >= 0 in m, got {jitter!r}")
    layout = dict(NOMINAL_POSITIONS)
    for name, xy in (positions or {}).items():
        if name not in PROP_FILES:
            raise ValueError(f"option positions: unknown prop {name!r}; known: {', '.join(PROP_FILES)}")
        try:
            x, y = (float(v) for v in xy)
        except (TypeError, ValueError):
            raise ValueError(f"option positions: {name} must be an (x, y) pair in m, got {xy!r}") from None
        layout[name] = (x, y)
    blame = "positions" if positions else "jitter"
    (x_lo, x_hi), (y_lo, y_hi) = WORKSPACE
    for name, (x, y) in layout.items():
        reach = FOOTPRINT[name] + jitter
        if not (x_lo + reach <= x <= x_hi - reach and y_lo + reach <= y <= y_hi - reach):
            raise ValueError(
                f"option {blame}: {name} at ({x:.3f}, {y:.3f}) may leave the workspace "
                f"x {WORKSPACE[0]}, y {WORKSPACE[1]} with jitter {jitter} m"
            )
    names = list(layout)
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            gap = math.dist(layout[a], layout[b]) - FOOTPRINT[a] - FOOTPRINT[b] - 2 * math.sqrt(2) * jitter
            if gap < CLEARANCE:
                raise ValueError(
                    f"option {blame}: {a} and {b} may come within {max(gap, 0.0):.3f} m of each other "
                    f"(need {CLEARANCE} m) with jitter {jitter} m"
                )
    return layout


def sample_offsets(rng: np.random.Generator, jitter: float) -> dict[str, XY]:
    """One (dx, dy) per layout entry, uniform in [-jitter, jitter]^2, in PROP_FILES order."""
    draws = rng.uniform(-jitter, jitter, size=(len(PROP_FILES), 2))
    return {name: (float(dx), float(dy)) for name, (dx, dy) in zip(PROP_FILES, draws)}
