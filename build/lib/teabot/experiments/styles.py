"""How the studies' figures draw a learner: one colour, marker and line style each, so that no
curve hides another, and the mean over seeds with ± one standard deviation shaded."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

STYLES: tuple[tuple[str, str, str], ...] = (
    ("tab:blue", "o", "-"), ("tab:orange", "s", "--"), ("tab:green", "^", "-."), ("tab:red", "D", ":"),
    ("tab:purple", "v", "-"), ("tab:brown", "P", "--"), ("tab:pink", "X", "-."), ("tab:grey", "*", ":"),
    ("tab:olive", "<", "-"), ("tab:cyan", ">", "--"), ("black", "h", "-."),
)


def plot_mean_band(ax: Any, xs: Sequence[float], per_x: Sequence[Sequence[float]], index: int, label: str,
                   scale: float = 1.0, dodge: float = 0.0) -> None:
    """The mean of each ``per_x`` list (NaNs left out) against ``xs``, ± one sd shaded, in style
    ``index``; ``dodge`` shifts the points sideways by that much per style index, so that learners
    with equal values stay visible side by side."""
    clean = [[v for v in values if not np.isnan(v)] for values in per_x]
    mean = scale * np.array([np.mean(v) if v else np.nan for v in clean])
    sd = scale * np.array([np.std(v) if v else np.nan for v in clean])
    colour, marker, line = STYLES[index % len(STYLES)]
    xs = np.asarray(xs, dtype=float) + dodge * index
    ax.plot(xs, mean, color=colour, marker=marker, linestyle=line, markersize=4, label=label)
    ax.fill_between(xs, mean - sd, mean + sd, color=colour, alpha=0.12, linewidth=0)


def wrapped(text: str, width: int) -> str:
    """``text`` broken into lines of at most ``width`` characters (a figure's title)."""
    import textwrap

    return "\n".join(textwrap.wrap(text, width))
