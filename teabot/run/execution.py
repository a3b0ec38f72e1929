"""One action executed on an environment, with whoever listens told: the step every runner shares.

``teabot execute``, the closed loop (:mod:`teabot.run.closed_loop`) and the demonstrations
performed by the robot (:mod:`teabot.run.sim_demonstrations`) all run actions the same
way: tell the listener (the Rerun recorder, when there is one) that the action starts,
``env.execute`` it, tell the listener how it ended. A ``TeaEnv`` executes through the robot
acting in it (``env.actor``); one that has none yet gets its :class:`teabot.primitives.Robot`
here, so every runner takes a plain ``TeaEnv``.
"""

from __future__ import annotations

from typing import Any, Protocol


class ExecutingEnv(Protocol):
    """What a runner needs of an environment (``teabot.TeaEnv`` provides it)."""

    def state(self) -> tuple[int, ...]: ...

    def water_temperature(self) -> float | None: ...

    def execute(self, action: str, noise: Any = None) -> Any: ...


class ActionListener(Protocol):
    """Told about every action as it starts and ends (the Rerun recorder is one)."""

    def action_started(self, action: str, attempt: int = 1) -> None: ...

    def action_finished(self, action: str, outcome: Any) -> None: ...


def execute_action(
    env: ExecutingEnv, action: str, noise: Any = None, listener: ActionListener | None = None, attempt: int = 1
) -> Any:
    """``env.execute(action, noise)``, the listener told before and after; returns the outcome
    (a :class:`teabot.primitives.outcome.Outcome`)."""
    if getattr(env, "actor", False) is None:  # a TeaEnv with no robot yet (a stand-in executes itself)
        from teabot.primitives import Robot

        Robot(env)  # type: ignore[arg-type]
    if listener is not None:
        listener.action_started(action, attempt)
    outcome = env.execute(action, noise=noise)
    if listener is not None:
        listener.action_finished(action, outcome)
    return outcome
