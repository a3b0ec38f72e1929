"""What the policy thought: the plan from the empty cup, π(a | s) at every decision, retries and why.

- ``decisions/plan`` (static ``TextDocument``): the learner's plan from the empty cup
  through the symbolic model, and whether it makes tea there;
- ``decisions/policy`` (``BarChart`` on the timeline): π(a | s) over the seven actions
  (:data:`tasks.task.ACTIONS` order) at each closed-loop decision (a bar chart view shows
  one chart, so the bars are not coloured by choice), and ``decisions/chosen``, a state lane
  of the chosen action (coloured as ``action/current``);
- ``decisions/pi/<action>``: the same probabilities as one time series per action, named;
- ``decisions/log`` (``TextLog``): the state, the chosen action with its probability, the
  runner-up; a retry with the reason the previous try failed, as a warning.

The chosen action is the policy's most likely one (ties: the lowest index), so the bars
and the action that ran agree by construction; the log says so when they do not.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from tasks.task import ACTIONS
from teabot.recording.buffers import TIMELINE, send_scalars
from teabot.recording.remote import RemoteStream, rerun_call

BAR_RGBA = 0x90A4AEFF


class DecisionLog:
    """Writes the plan, the decisions and the retries of an episode to ``stream``."""

    def __init__(self, stream: RemoteStream, action_colors: Sequence[int]) -> None:
        self.stream = stream
        self.action_colors = list(action_colors)
        self.styled = False  # the lanes' styles go out with the first decision: a demonstration has none
        self.failures: dict[str, Any] = {}  # action -> the outcome of its last failed try
        self.times: list[float] = []
        self.probabilities: list[np.ndarray] = []

    def plan(self, plan: Sequence[str], makes_tea: bool, start: Sequence[int]) -> None:
        verdict = "makes tea" if makes_tea else "does **not** make tea"
        steps = "\n".join(f"{i}. `{action}`" for i, action in enumerate(plan, 1)) or "(no action)"
        text = f"### Plan from {list(start)}\n\n{steps}\n\nIn the symbolic model it {verdict}."
        self.stream.log("decisions/plan", rerun_call.TextDocument(text, media_type=rerun_call.MediaType.MARKDOWN), static=True)

    def decision(self, t: float, state: Sequence[int], probabilities: np.ndarray, chosen: str) -> None:
        """π(a | ``state``) at simulated time ``t`` and the action the policy picked."""
        probabilities = np.asarray(probabilities, dtype=float).ravel()
        if probabilities.shape != (len(ACTIONS),):
            raise ValueError(f"π(a | s) needs {len(ACTIONS)} probabilities, got {probabilities.shape}")
        pick = ACTIONS.index(chosen)
        if not self.styled:
            self.styled = True
            self.stream.log("decisions/chosen", rerun_call.StateConfiguration(values=list(ACTIONS), colors=self.action_colors),
                            static=True)
            for action in ACTIONS:
                self.stream.log(f"decisions/pi/{action}", rerun_call.SeriesLines(names=[action]), static=True)
        self.stream.set_time(TIMELINE, duration=t)
        self.stream.log("decisions/policy", rerun_call.BarChart(probabilities, color=BAR_RGBA))
        self.stream.log("decisions/chosen", rerun_call.StateChange(state=chosen))
        order = np.argsort(-probabilities, kind="stable")
        runner_up = next(int(a) for a in order if a != pick)
        agrees = "" if int(order[0]) == pick else " (NOT the most likely action)"
        self.stream.log("decisions/log", rerun_call.TextLog(
            f"in {list(state)}: {chosen} (π = {probabilities[pick]:.3f}){agrees}; "
            f"next {ACTIONS[runner_up]} ({probabilities[runner_up]:.3f})", level=rerun_call.TextLogLevel.INFO))
        self.times.append(t)
        self.probabilities.append(probabilities)

    def started(self, t: float, action: str, attempt: int) -> None:
        if attempt > 1:
            last = self.failures.get(action)
            why = "it changed nothing" if last is None else last.reason + (f": {last.detail}" if last.detail else "")
            self.stream.set_time(TIMELINE, duration=t)
            self.stream.log("decisions/log", rerun_call.TextLog(f"retry {action} (attempt {attempt}): the last try failed, {why}",
                                                        level=rerun_call.TextLogLevel.WARN))

    def finished(self, action: str, outcome: Any) -> None:
        if outcome.ok:
            self.failures.pop(action, None)
        else:
            self.failures[action] = outcome

    def send(self) -> None:
        """The probabilities as one named time series per action."""
        if self.times:
            rows = np.asarray(self.probabilities)
            for a, action in enumerate(ACTIONS):
                send_scalars(self.stream, f"decisions/pi/{action}", self.times, rows[:, a])
        self.times, self.probabilities = [], []
