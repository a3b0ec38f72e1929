"""The primitives as a source of control-level actions: every tick's servo command, recorded.

A primitive commands the arms by writing ``data.ctrl`` (the servo targets with their velocity
lead, and the finger gaps) and stepping ``TeaEnv`` one control tick at a time. A
:class:`TickRecorder` is a ``TeaEnv`` observer: at the end of every tick it keeps the command
that tick ran under (the control level's action) and, on request, the control level's
observation after it. :func:`script_episode` performs a sequence of actions with the robot
and returns that record; replayed through ``teabot/TeaControl-v0`` from the same seed, the
commands drive the robot along the same motion (the grasp welds follow the same rule, see
:mod:`teabot.envs.hand`), which is how the tests show that the control level can make tea.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable, Protocol, Sequence

import numpy as np

from teabot.envs.observe import ObservationOptions, ObservedEnv, Observer
from teabot.run.execution import ActionListener, execute_action

if TYPE_CHECKING:
    from teabot.world.env import TeaEnv

CONTROL_OBSERVATION = ObservationOptions(proprioception=True, poses=True)


class TickingEnv(ObservedEnv, Protocol):
    """An environment that calls its observers every control tick (``teabot.TeaEnv`` is one)."""

    def add_observer(self, callback: Callable[..., None]) -> None: ...

    def remove_observer(self, callback: Callable[..., None]) -> None: ...


class TickRecorder:
    """Keeps, at every control tick of a ``TeaEnv``, ``data.ctrl`` (clipped to the control
    ranges, as MuJoCo applies it) and optionally the observation after the tick."""

    def __init__(self, env: TickingEnv, observer: Observer | None = None, render: Any = None) -> None:
        self.env = env
        self.observer = observer
        self.render = render  # render(camera, (H, W)) for an observer with a camera
        self._low, self._high = env.model.actuator_ctrlrange[:, 0], env.model.actuator_ctrlrange[:, 1]
        self.commands: list[np.ndarray] = []
        self.observations: list[dict[str, np.ndarray]] = []
        if observer is not None:
            self.observations.append(observer.observe(env, render))  # before the first tick
        env.add_observer(self)

    def __call__(self, env: TickingEnv) -> None:
        self.commands.append(np.clip(env.data.ctrl, self._low, self._high))
        if self.observer is not None:
            self.observations.append(self.observer.observe(env, self.render))

    def close(self) -> None:
        """Stop recording."""
        self.env.remove_observer(self)

    @property
    def ticks(self) -> int:
        return len(self.commands)


class TickCamera:
    """Renders a scene camera of ``env`` for a :class:`TickRecorder` (``render(camera, (H, W))``),
    without shadows: with software rendering (EGL on the CPU) the shadow maps are four fifths of
    a frame's time (about 270 ms against 55 ms a frame on two loaded cores), and a recording
    renders every tick. ``close()`` frees the GL context."""

    def __init__(self, env: Any, size: tuple[int, int]) -> None:
        import mujoco

        self.env = env
        self._renderer = mujoco.Renderer(env.model, *size)
        self._shadow = mujoco.mjtRndFlag.mjRND_SHADOW

    def __call__(self, camera: str, size: tuple[int, int]) -> np.ndarray:
        self._renderer.update_scene(self.env.data, camera=camera)
        self._renderer.scene.flags[self._shadow] = False
        return self._renderer.render()

    def close(self) -> None:
        self._renderer.close()


@dataclass
class ScriptedEpisode:
    """What the robot did: the commands of every tick, the observations (if kept), per-primitive
    outcomes and the tick at which each primitive ended."""

    seed: int
    actions: tuple[str, ...]
    commands: np.ndarray  # (ticks, 16)
    observations: list[dict[str, np.ndarray]] = field(default_factory=list)  # ticks + 1, or empty
    outcomes: list[Any] = field(default_factory=list)
    action_end_ticks: list[int] = field(default_factory=list)
    final_state: tuple[int, ...] = ()


def script_episode(actions: Sequence[str], seed: int, noise: float | None = None, *, observe: bool = False,
                   env: TeaEnv | None = None, listener: ActionListener | None = None) -> ScriptedEpisode:
    """Perform ``actions`` with the robot in ``env`` (default a fresh ``TeaEnv(seed=seed)``) and
    record every tick's command (and, with ``observe``, the control level's observation)."""
    if env is None:
        from teabot.world.env import TeaEnv

        env = TeaEnv(seed=seed)
    recorder = TickRecorder(env, Observer(env.model, CONTROL_OBSERVATION) if observe else None)
    outcomes, ends = [], []
    try:
        for action in actions:
            outcomes.append(execute_action(env, action, noise, listener))
            ends.append(recorder.ticks)
    finally:
        recorder.close()
    commands = np.array(recorder.commands).reshape(-1, env.model.nu)
    return ScriptedEpisode(seed, tuple(actions), commands, recorder.observations, outcomes, ends, env.state())
