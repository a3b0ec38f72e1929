"""Figures like the paper's Fig. 3: return (and accuracy) vs adversarial demonstrations, and fit times."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np


def _by_learner(rows: Sequence[dict], column: str, robust: bool) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """learner -> (numbers of adversarial demos, centre, (2, n) error bar lengths below/above).

    The centre is the mean over seeds with ± one standard deviation, or (``robust``) the
    median with the interquartile range: fit times are skewed and shown on a log scale.
    """
    curves = {}
    for learner in dict.fromkeys(row["learner"] for row in rows):
        ks = sorted({row["n_adversarial"] for row in rows if row["learner"] == learner})
        values = [np.array([row[column] for row in rows if row["learner"] == learner and row["n_adversarial"] == k])
                  for k in ks]
        if robust:
            low, centre, high = np.array([np.percentile(v, [25, 50, 75]) for v in values]).T
        else:
            centre = np.array([v.mean() for v in values])
            spread = np.array([v.std() for v in values])
            low, high = centre - spread, centre + spread
        curves[learner] = (np.array(ks), centre, np.vstack([centre - low, high - centre]))
    return curves


def _plot_curves(axes, rows: Sequence[dict], column: str, robust: bool = False) -> None:
    from teabot.experiments.styles import STYLES

    for n, (learner, (ks, centre, error)) in enumerate(_by_learner(rows, column, robust).items()):
        colour, marker, line = STYLES[n % len(STYLES)]
        axes.plot(ks, centre, color=colour, marker=marker, linestyle=line, label=learner)
        axes.fill_between(ks, centre - error[0], centre + error[1], color=colour, alpha=0.15, linewidth=0)
    axes.set_xlabel("number of adversarial demonstrations (of 6; at 6 R-MaxEnt trusts M = 1)")
    axes.grid(alpha=0.3)


def _title(rows: Sequence[dict], what: str) -> str:
    seeds = len({row["seed"] for row in rows})
    return f"{rows[0]['env']}: {what} ({seeds} seeds; R-MaxEnt given M = 6 − k)"


def plot_returns(rows: Sequence[dict], path: Path) -> None:
    """Fig. 3(a-b): mean return and held-out accuracy vs the number of adversarial demonstrations.

    Expert and random returns (means over seeds) are the dashed reference lines.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (returns, accuracy) = plt.subplots(1, 2, figsize=(11, 4.2))
    _plot_curves(returns, rows, "return_mean")
    for column, style in (("expert_return", "k--"), ("random_return", "k:")):
        returns.axhline(np.mean([row[column] for row in rows]), color=style[0], linestyle=style[1:],
                        label=column.replace("_return", ""))
    returns.set_ylabel("average return (mean, ± sd shaded)")
    returns.set_title(_title(rows, "return"), fontsize=10)
    _plot_curves(accuracy, rows, "accuracy")
    accuracy.set_ylabel("accuracy on held-out expert states")
    accuracy.set_ylim(-0.02, 1.02)
    accuracy.set_title(_title(rows, "accuracy"), fontsize=10)
    handles, names = returns.get_legend_handles_labels()
    fig.legend(handles, names, loc="lower center", ncol=len(names), fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_fit_times(rows: Sequence[dict], path: Path) -> None:
    """Fig. 3(c): time to fit each learner vs the number of adversarial demonstrations (log scale)."""
    import matplotlib
    import matplotlib.ticker

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(figsize=(5.5, 4.2))
    _plot_curves(axes, rows, "fit_seconds", robust=True)
    axes.set_yscale("log")
    # labelled decades and no labels on the minor ticks (they overlapped)
    axes.yaxis.set_major_locator(matplotlib.ticker.LogLocator(base=10))
    axes.yaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
    axes.yaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    axes.set_ylabel("fit time [s] (median, quartiles shaded)")
    axes.set_title(_title(rows, "time to fit"), fontsize=10)
    axes.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
