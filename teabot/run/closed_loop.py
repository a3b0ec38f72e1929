"""Closed-loop execution of a policy on the simulated YuMi.

The loop is the one a robot runs: read the task state off the physics, ask the policy
for the next action in that state, execute the action's primitive, and read the state
again. Nothing is assumed about what an action did — a failed or partial primitive
simply leaves the physics in some state, and the policy is asked again from there:

- the same state comes back (the action did nothing): the policy picks the same action
  again, which is a *retry*;
- a different state comes back (the action did part of its job, or knocked something):
  the policy picks whatever it wants from there, which is a *replan*.

Both are bounded: a (state, action) pair may be tried at most ``max_attempts`` times,
and an episode has at most ``max_steps`` actions. An action whose outcome is ``stuck``
(the robot could not recover from its failure: no later action can start) or ``unstable``
(MuJoCo warned: nothing the physics shows can be trusted) ends the episode at once. The episode succeeds when the physics
says the tea is made (``[1,1,1,1,1,1]``), the water was hot when it was poured, and it is
still hot in the cup (at least :data:`HOT_WATER_C`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from tasks.task import TEA_MADE, State, water_was_hot
from teabot.run.execution import ActionListener, ExecutingEnv, execute_action

Policy = Callable[[State], str]

TEA_MADE_REASON = "tea made"
HOT_WATER_C = 60.0  # the water in the cup must be at least this hot: poured at >= 90 °C, it cools slowly


@dataclass(frozen=True)
class ExecutedStep:
    """One executed primitive: which action, its attempt number in that state, and its outcome."""

    action: str
    attempt: int
    outcome: Any  # teabot.primitives.outcome.Outcome

    def to_dict(self) -> dict[str, Any]:
        """The ``executed`` entry of a report, as ``teabot execute`` writes it, plus ``attempt``."""
        return {"action": self.action, "attempt": self.attempt, **self.outcome.to_dict()}


@dataclass
class ClosedLoopEpisode:
    """What a closed-loop run did."""

    steps: list[ExecutedStep] = field(default_factory=list)
    final_state: tuple[int, ...] = ()
    water_temperature: float | None = None
    success: bool = False
    stop_reason: str = ""

    @property
    def retries(self) -> int:
        return sum(step.attempt > 1 for step in self.steps)


class ClosedLoopExecutor:
    """Runs ``policy`` on an environment until the tea is made or the bounds are hit.

    Parameters
    ----------
    policy: maps the six bits read off the physics to the name of the next action.
    max_attempts: how often one action may be tried from one state before giving up.
    max_steps: how many actions an episode may execute in all.
    noise: the motion noise handed to every primitive (``None``: the clean script).
    """

    def __init__(self, policy: Policy, *, max_attempts: int = 3, max_steps: int = 20, noise: Any = None) -> None:
        for name, bound in (("max_attempts", max_attempts), ("max_steps", max_steps)):
            if bound < 1:
                raise ValueError(f"{name} must be >= 1, got {bound}")
        self.policy, self.noise = policy, noise
        self.max_attempts, self.max_steps = max_attempts, max_steps

    def run(
        self,
        env: ExecutingEnv,
        *,
        listener: ActionListener | None = None,
        on_step: Callable[[ExecutedStep], None] | None = None,
    ) -> ClosedLoopEpisode:
        """Execute until done; ``listener`` hears each action start and end, ``on_step`` gets each step."""
        episode = ClosedLoopEpisode()
        attempts: dict[tuple[State, str], int] = {}
        state: State = tuple(env.state())  # type: ignore[assignment]
        while True:
            if state == TEA_MADE:
                episode.stop_reason = TEA_MADE_REASON
                break
            if len(episode.steps) >= self.max_steps:
                episode.stop_reason = f"step limit: {self.max_steps} actions without making tea"
                break
            action = self.policy(state)
            attempt = attempts.get((state, action), 0) + 1
            if attempt > self.max_attempts:
                last = next(step for step in reversed(episode.steps) if step.action == action)
                why = last.outcome.reason or "it changed nothing"
                episode.stop_reason = (
                    f"gave up: {action} tried {self.max_attempts} times in state {list(state)} ({why})"
                )
                break
            attempts[(state, action)] = attempt
            outcome = execute_action(env, action, self.noise, listener, attempt)
            step = ExecutedStep(action, attempt, outcome)
            episode.steps.append(step)
            if on_step is not None:
                on_step(step)
            state = tuple(env.state())  # type: ignore[assignment]  # the physics, not the outcome, decides
            if getattr(outcome, "stuck", False):
                episode.stop_reason = f"stuck: {action} failed and the robot could not recover ({outcome.detail})"
                break
            if getattr(outcome, "unstable", False):
                episode.stop_reason = f"unstable: the simulation warned during {action} ({outcome.detail})"
                break
        episode.final_state = state
        episode.water_temperature = env.water_temperature()
        episode.success, why_not = _made_tea(episode)
        if state == TEA_MADE and not episode.success:
            episode.stop_reason = why_not
        return episode


def _made_tea(episode: ClosedLoopEpisode) -> tuple[bool, str]:
    """Whether the episode made tea, and if every bit is set but it did not, why not.

    Tea: all six bits set, the water poured only once the kettle had boiled (every pour
    counts, failed ones too: a failed pour may still have put cold water in), and the water
    in the cup still at least :data:`HOT_WATER_C`.
    """
    if episode.final_state != TEA_MADE:
        return False, ""
    if not water_was_hot([s.outcome.state_before for s in episode.steps], [s.action for s in episode.steps]):
        return False, "all bits set, but the water was poured before the kettle boiled"
    if episode.water_temperature is None or episode.water_temperature < HOT_WATER_C:
        return False, f"all bits set, but the water in the cup is at {episode.water_temperature} °C"
    return True, ""
