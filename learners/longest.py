"""The step-counting baseline: trust the M longest demonstrations.

A demonstration that leaves steps out, or stops early, is shorter than a correct one; so trust
the M demonstrations of most steps T_d (ties to the lower index) and imitate them (MaxEnt on the
trusted). It cannot see a mistake that keeps the length (two steps swapped) and it trusts a step
done twice. ``scores_`` = −T_d (larger is more suspect), ``weights_`` 0/1, ``n_trusted_``,
``fit_seconds_``; with ``n_trusted="auto"``: the demonstrations at least as long as the median.
"""

from __future__ import annotations

import time
from typing import Any, Hashable, Sequence

import numpy as np

from learners.demos import Demo, stack_demos
from learners.rmaxent import check_n_trusted
from learners.trusted import TrustedMaxEnt, keep_lowest, n_to_keep


class LongestDemos(TrustedMaxEnt):
    """Parameters: ``features`` (the policy's map), ``n_trusted`` (M or ``"auto"``), ``alpha``,
    ``skip_idle_steps``, ``model_termination`` (for the policy, as :class:`learners.MaxEnt`)."""

    def __init__(self, features: Any, n_trusted: float | str = "auto", alpha: float = 1e-2,
                 skip_idle_steps: bool = False, model_termination: bool = False, random_state: int = 0) -> None:
        self.features = features
        self.n_trusted = n_trusted
        self.alpha = alpha
        self.skip_idle_steps = skip_idle_steps
        self.model_termination = model_termination
        self.random_state = random_state

    def fit(self, demos: Sequence[Demo], groups: Sequence[Hashable] | None = None) -> "LongestDemos":
        """Fit on ``demos``; ``groups`` is ignored."""
        started = time.perf_counter()
        lengths = stack_demos(demos, self.features.n_actions).lengths.astype(float)
        n_trusted = check_n_trusted(self.n_trusted, len(lengths))
        if n_trusted is None:
            trusted = lengths >= np.median(lengths)
        else:
            trusted = keep_lowest(-lengths, n_to_keep(n_trusted))
        self.weights_ = trusted.astype(float)
        self.scores_ = -lengths
        self.n_trusted_ = float(trusted.sum())
        self._fit_policy(demos, trusted)
        self.fit_seconds_ = time.perf_counter() - started
        return self
