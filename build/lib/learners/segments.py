"""Segment-level filtering, in the spirit of GiB ("Good in Bad", 2026).

A wrong demonstration is seldom wrong throughout: most of its subtasks are done as the
others do them. So instead of keeping or dropping whole demonstrations, each
demonstration is cut into *subtask segments* and only the bad segments are dropped.

* **Segments.** A segment ends at each step that changes the state (steps that change
  nothing, hesitations, join the segment of the next change); with termination modelled
  the stop step is a segment of its own. A subtask is one change of the world.
* **Score.** A segment's score is the mean log-likelihood ratio of its steps to the
  policy's favourite action, (1/|g|) Σ_{n∈g} [log π₋(a_n | s_n) − max_b log π₋(b | s_n)],
  under a policy π₋ *cross-fitted*: the demonstrations are split into ``n_folds`` folds
  (a seeded permutation) and each fold is scored by the policy fitted on the kept
  segments of the others, so a bad segment cannot explain itself. (The raw likelihood
  would mostly measure how many actions are allowed at a state — five allowed ones cost
  log 5 each — the ratio asks only whether the action taken is among the favoured ones.)
* **The good segments' distribution.** Most segments are good, so their scores are
  summarised robustly among the segments kept so far: the median m and the scaled
  median absolute deviation s = max(1.4826 · MAD, ``min_scale``). A segment is bad when
  its score is below m − ``z_threshold`` · s.
* **Refit.** Score, drop, and refit the cross-fitted policies on the kept segments, for
  ``n_rounds`` rounds; the final policy is fitted on every kept segment (a weighted
  logistic regression, :class:`learners.stepwise.StepProblem`).

A demonstration's trust (``weights_``) is the share of its segments kept.
"""

from __future__ import annotations

import time
from typing import Any, Hashable, Sequence

import numpy as np

from learners.demos import Demo
from learners.estimator import DemoEstimator
from learners.stepwise import StepProblem, check_alpha
from learners.threads import single_blas_thread

_MAD_TO_SIGMA = 1.4826  # the MAD of a normal distribution times this is its standard deviation


def segment_index(steps: StepProblem) -> np.ndarray:
    """Each step's segment (0 ... S − 1, in step order): a segment ends at a step that
    changes the state, at a stop step and at a demonstration's last step."""
    stacked = steps.stacked
    changes = ~stacked.has_next | np.any(stacked.next_states != stacked.states, axis=1)
    changes |= stacked.actions >= steps.n_actions  # a stop step
    last = np.zeros(len(changes), bool)
    last[np.cumsum(stacked.lengths) - 1] = True
    ends = changes | last
    return np.concatenate([[0], np.cumsum(ends)[:-1]])


class SegmentFilter(DemoEstimator):
    """Drop the bad subtask segments, keep the rest, refit (see the module docstring).

    Parameters: ``features`` (a feature map, copied), ``alpha`` (L2 on λ), ``n_folds``
    (cross-fitting folds, ≥ 2), ``z_threshold``, ``min_scale`` (nats), ``n_rounds``,
    ``skip_idle_steps``, ``model_termination`` (as for :class:`learners.RMaxEnt`),
    ``random_state`` (the folds).
    Attributes after ``fit``: ``coef_``, ``weights_``, ``segment_scores_`` (S,),
    ``segment_kept_`` (S,), ``segment_demo_`` (each segment's demonstration), ``fit_seconds_``.
    """

    def __init__(self, features: Any, alpha: float = 1e-2, n_folds: int = 3, z_threshold: float = 2.0,
                 min_scale: float = 0.5, n_rounds: int = 2, skip_idle_steps: bool = False,
                 model_termination: bool = False, random_state: int = 0) -> None:
        self.features = features
        self.alpha = alpha
        self.n_folds = n_folds
        self.z_threshold = z_threshold
        self.min_scale = min_scale
        self.n_rounds = n_rounds
        self.skip_idle_steps = skip_idle_steps
        self.model_termination = model_termination
        self.random_state = random_state

    def fit(self, demos: Sequence[Demo], groups: Sequence[Hashable] | None = None) -> "SegmentFilter":
        """Fit on ``demos``; ``groups`` is ignored."""
        started = time.perf_counter()
        alpha = check_alpha(self.alpha)
        for name in ("z_threshold", "min_scale"):
            check_alpha(getattr(self, name), name)
        if isinstance(self.n_rounds, bool) or not isinstance(self.n_rounds, (int, np.integer)) or self.n_rounds < 1:
            raise ValueError(f"n_rounds must be an integer >= 1, got {self.n_rounds!r}")
        steps = StepProblem.build(self.features, demos, self.skip_idle_steps, self.model_termination)
        n_demos = steps.stacked.n_demos
        if isinstance(self.n_folds, bool) or not isinstance(self.n_folds, (int, np.integer)) \
                or not 2 <= self.n_folds <= n_demos:
            raise ValueError(f"n_folds must be an integer in [2, D = {n_demos}], got {self.n_folds!r}")
        segment = segment_index(steps)
        n_segments = int(segment[-1]) + 1
        segment_length = np.bincount(segment, minlength=n_segments)
        segment_demo = np.zeros(n_segments, int)
        segment_demo[segment] = steps.stacked.demo_index
        fold_of_demo = np.random.default_rng(self.random_state).permutation(n_demos) % self.n_folds
        step_fold = fold_of_demo[steps.stacked.demo_index]
        kept = np.ones(n_segments, bool)
        scores = np.zeros(n_segments)
        with single_blas_thread():
            for _ in range(self.n_rounds):
                step_log = np.zeros(steps.n_steps)
                for fold in range(self.n_folds):
                    train = (step_fold != fold) & kept[segment]
                    log_taken, log_pi = steps.step_log_proba(steps.fit(train.astype(float), alpha))
                    ratio = log_taken - log_pi.max(axis=1)[steps.state_index]
                    step_log[step_fold == fold] = ratio[step_fold == fold]
                scores = np.bincount(segment, weights=step_log, minlength=n_segments) / segment_length
                good = scores[kept]
                centre = np.median(good)
                scale = max(_MAD_TO_SIGMA * np.median(np.abs(good - centre)), self.min_scale)
                new_kept = scores >= centre - self.z_threshold * scale
                if np.array_equal(new_kept, kept):
                    break
                kept = new_kept
            self.coef_ = steps.fit(kept[segment].astype(float), alpha)
        per_demo = np.bincount(segment_demo, minlength=n_demos)
        self.weights_ = np.bincount(segment_demo, weights=kept, minlength=n_demos) / per_demo
        self.segment_scores_ = scores
        self.segment_kept_ = kept
        self.segment_demo_ = segment_demo
        self.steps_ = steps
        self.fit_seconds_ = time.perf_counter() - started
        return self

    def _predict_proba(self, states: np.ndarray) -> np.ndarray:
        return self.steps_.predict_proba(self.coef_, states)
