"""Detection by cross-fitted surprise: trust the demonstrations the others explain best.

Each demonstration d gets a score, the summed surprise of the order rules it breaks under the
*other* demonstrations (:mod:`learners.order_rules`, leave-one-out, so a mistake cannot explain
itself):

    S_d = max_r [d breaks r] · (−log p_{-d}(r))  (+ 0.01 × the sum, to break ties):

the worst rule broken, not the sum (a correct demonstration in a rare but legal order breaks
many habits, each a little; a wrong one breaks one rule every other keeps).

The M demonstrations of least S_d are trusted; then, ``n_refits`` times, the chances are
re-estimated from the trusted ones only (still leaving d out) and the M least surprising are
trusted again, so that k wrong demonstrations near or above D/2 — each wrong in its own way —
no longer water down the rules they break. With ``n_trusted="auto"``: every demonstration is
trusted whose worst broken rule is one the (trusted) others break at most ``rare`` of the time.
The policy is MaxEnt on the trusted demonstrations (:class:`learners.MaxEnt`).

After ``fit``: ``weights_`` (0/1), ``scores_`` (S_d; larger is more suspect), ``wrong_steps_``
(per demonstration the step index that makes it wrong, its length when it only ends wrong,
``None`` when trusted), ``rules_``, ``n_trusted_``, ``fit_seconds_``.
"""

from __future__ import annotations

import math
import time
from typing import Any, Hashable, Sequence

import numpy as np

from learners.demos import Demo, stack_demos
from learners.order_rules import OrderRules, first_wrong_steps
from learners.rmaxent import check_n_trusted
from learners.trusted import TrustedMaxEnt, keep_lowest, n_to_keep


# The score is the worst broken rule's surprise; the summed surprise, scaled by this, breaks ties.
TIE_BREAK = 1e-2


class SurpriseDetector(TrustedMaxEnt):
    """Parameters: ``features`` (the policy's map, copied), ``n_trusted`` (M or ``"auto"``),
    ``n_refits``, ``rare`` (the ``auto`` bar), ``alpha``, ``skip_idle_steps``,
    ``model_termination`` (for the policy, as :class:`learners.MaxEnt`), ``random_state`` (unused:
    deterministic, ties in score go to the lower index)."""

    def __init__(self, features: Any, n_trusted: float | str = "auto", n_refits: int = 3, rare: float = 0.1,
                 alpha: float = 1e-2, skip_idle_steps: bool = False, model_termination: bool = False,
                 random_state: int = 0) -> None:
        self.features = features
        self.n_trusted = n_trusted
        self.n_refits = n_refits
        self.rare = rare
        self.alpha = alpha
        self.skip_idle_steps = skip_idle_steps
        self.model_termination = model_termination
        self.random_state = random_state

    def fit(self, demos: Sequence[Demo], groups: Sequence[Hashable] | None = None) -> "SurpriseDetector":
        """Fit on ``demos`` (each with its final state); ``groups`` is ignored."""
        started = time.perf_counter()
        if not (isinstance(self.n_refits, int) and self.n_refits >= 0):
            raise ValueError(f"n_refits must be an integer >= 0, got {self.n_refits!r}")
        if not 0.0 < self.rare < 1.0:
            raise ValueError(f"rare must be in (0, 1), got {self.rare!r}")
        stacked = stack_demos(demos, self.features.n_actions)
        table = OrderRules.from_stacked(stacked, self.features.n_actions)
        n_demos = stacked.n_demos
        n_trusted = check_n_trusted(self.n_trusted, n_demos)
        trusted = np.ones(n_demos)
        for _ in range(self.n_refits + 1):
            surprise = table.surprise(trusted)
            worst = surprise.max(axis=1, initial=0.0)
            scores = worst + TIE_BREAK * surprise.sum(axis=1)
            if n_trusted is None:
                new = (worst < -math.log(self.rare)).astype(float)
            else:
                new = keep_lowest(scores, n_to_keep(n_trusted)).astype(float)
            if np.array_equal(new, trusted):
                break
            trusted = new
        if not trusted.any():
            trusted[int(np.argmin(scores))] = 1.0
        self.weights_ = trusted
        self.scores_ = scores
        self.rules_ = table.rules
        named = first_wrong_steps(surprise, table.at)
        self.wrong_steps_ = [None if w >= 0.5 else n for w, n in zip(trusted, named)]
        self.n_trusted_ = float(trusted.sum())
        self._fit_policy(demos, trusted)
        self.fit_seconds_ = time.perf_counter() - started
        return self


def wrong_steps(demos: Sequence[Demo], weights: np.ndarray | Sequence[float], n_actions: int,
                threshold: float = 0.5) -> list[int | None]:
    """For any learner's weights: per flagged demonstration (weight below ``threshold``), the step
    index that makes it wrong under the rules of the trusted ones (its length when it only ends
    wrong); ``None`` for the trusted. The model is the trusted demonstrations' rules with support
    (:mod:`learners.order_rules`), weighted by ``weights``."""
    stacked = stack_demos(demos, n_actions)
    w = np.asarray(weights, dtype=float)
    if w.shape != (stacked.n_demos,):
        raise ValueError(f"weights must have one entry per demonstration ({stacked.n_demos}), got shape {w.shape}")
    table = OrderRules.from_stacked(stacked, n_actions)
    named = first_wrong_steps(table.surprise(w), table.at)
    return [n if weight < threshold else None for weight, n in zip(w, named)]
