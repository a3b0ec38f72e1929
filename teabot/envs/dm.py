"""The tea task as dm_control environments: a ``Physics`` over ``TeaEnv`` and a ``Task`` per level.

``TeaPhysics`` is a :class:`dm_control.mujoco.Physics` that wraps the very ``MjModel`` and
``MjData`` of a :class:`teabot.TeaEnv` (no copy, no second simulator) and steps through
``TeaEnv.step``, so that the kettle's heater, the particle temperatures and the stirring
tracker advance with the physics as everywhere else. Rendering, named indexing and the
``dm_env`` machinery are dm_control's (:class:`dm_control.rl.control.Environment`).

* :func:`task_environment` — an action is one of the seven primitives (``DiscreteArray(7)``,
  ``tasks.task.ACTIONS`` order), executed by the robot through
  :func:`teabot.run.execution.execute_action`, the path ``teabot execute`` takes; one
  environment step is one whole primitive (the dm Environment steps the physics 0 times
  itself: the primitive does, through ``TeaEnv.step``).
* :func:`control_environment` — an action is ``data.ctrl`` for one control tick (50 Hz):
  16 numbers, [7 left arm joint targets (rad), left finger gap (m), 7 right, right gap], the
  servo interface the primitives command; the grasp welds follow :class:`~teabot.envs.hand.GraspRule`.

Reward and termination are :class:`~teabot.envs.judge.TeaJudge`'s. ``dm_env`` semantics hold:
``discount`` 0 on termination, 1 on truncation at ``max_steps``; a ``step`` after the last
one starts a new episode (dm_env's contract; the Gymnasium envs refuse it instead).
"""

from __future__ import annotations

import os
from typing import Any, Mapping

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering unless the user chose a backend
from dm_control import mujoco as dm_mujoco  # noqa: E402 - after MUJOCO_GL
from dm_control.mujoco import wrapper
from dm_control.suite import base
from dm_control.rl import control
from dm_env import specs

from tasks.task import ACTIONS
from teabot.envs.hand import GraspRule
from teabot.envs.judge import WATER_HOT, TeaJudge
from teabot.envs.observe import ObservationOptions, Observer
from teabot.run.execution import execute_action
from teabot.world.env import TeaEnv, TeaOptions

TEA_OPTIONS = tuple(TeaOptions.__dataclass_fields__)
TASK_OPTIONS = ("noise", "max_steps", "proprioception", "camera", "image_size")
CONTROL_OPTIONS = ("max_steps", "camera", "image_size")
TASK_MAX_STEPS = 20  # primitives: a tea takes 6, a hesitant person a few more
CONTROL_MAX_STEPS = 6000  # control ticks: 120 simulated seconds (a robot's tea takes about 56)


class EnvOptionError(ValueError):
    """An option of a tea environment that does not exist or has a bad value."""


def split_options(options: Mapping[str, Any], own: tuple[str, ...], level: str) -> tuple[dict, dict]:
    """(the level's options, ``TeaEnv``'s options); an unknown name raises naming it."""
    known = (*own, *TEA_OPTIONS)
    for name in options:
        if name not in known:
            raise EnvOptionError(f"unknown {level} env option {name!r}; known: {', '.join(known)}")
    return ({k: v for k, v in options.items() if k in own}, {k: v for k, v in options.items() if k in TEA_OPTIONS})


def _positive_int(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise EnvOptionError(f"option {name} must be a whole number >= 1, got {value!r}")
    return int(value)


class TeaPhysics(dm_mujoco.Physics):
    """dm_control's Physics over a ``TeaEnv``'s own model and data; stepping is ``TeaEnv.step``."""

    tea: TeaEnv

    @classmethod
    def of(cls, tea: TeaEnv) -> TeaPhysics:
        physics = cls(wrapper.MjData(tea.data))  # wraps tea.data itself (dm_control copies nothing)
        physics.tea = tea
        return physics

    def step(self, nstep: int = 1) -> None:
        """``nstep`` physics steps through ``TeaEnv.step`` (ticks, heater, temperatures, stirring)."""
        self.tea.step(nstep)

    def reset(self, keyframe_id: int | None = None) -> None:
        """Left to the task's ``initialize_episode`` (``TeaEnv.reset``: keyframe, jittered layout)."""

    def render_camera(self, camera: str, size: tuple[int, int]) -> np.ndarray:
        """An RGB image (H, W, 3) from a named camera of the scene."""
        return self.render(height=size[0], width=size[1], camera_id=camera)


class _TeaTask(base.Task):
    """What both levels share: seeding, the observation and the judge."""

    def __init__(self, observer: Observer, max_steps: int, random: Any = None) -> None:
        super().__init__(random=random)
        self.observer = observer
        self.max_steps = max_steps
        self.judge = TeaJudge()
        self.next_seed: int | None = None  # the Gymnasium env sets it before a seeded reset
        self.seed: int | None = None
        self.steps = 0
        self.info: dict[str, Any] = {}
        self._observation: Any = None  # taken in after_step (the judge reads its bits), handed out once

    def initialize_episode(self, physics: TeaPhysics) -> None:
        seed = self.next_seed if self.next_seed is not None else int(self.random.randint(2**31 - 1))
        self.next_seed = None
        self.seed = seed
        physics.tea.reset(seed)
        self.judge.reset(physics.tea.state())
        self.steps = 0
        self.info = {"seed": seed}

    def get_observation(self, physics: TeaPhysics) -> Any:
        observation, self._observation = self._observation, None
        return observation if observation is not None else self.observe(physics)

    def observe(self, physics: TeaPhysics) -> Any:
        return self.observer.observe(physics.tea, physics.render_camera)

    def observation_spec(self, physics: TeaPhysics) -> Any:
        return self.observer.spec()

    def get_reward(self, physics: TeaPhysics) -> float:
        return self.judge.reward

    def get_termination(self, physics: TeaPhysics) -> float | None:
        if self.judge.terminated:
            return 0.0
        if self.steps >= self.max_steps:
            return 1.0  # truncated: the episode could have gone on
        return None

    def _finish_step(self) -> None:
        self.steps += 1
        self.info["state"] = self.judge.state
        self.info["terminal_reason"] = self.judge.reason()


class PrimitiveTask(_TeaTask):
    """Task level: one primitive per step, the robot performs it."""

    def __init__(self, observer: Observer, max_steps: int, noise: float, random: Any = None) -> None:
        super().__init__(observer, max_steps, random)
        self.noise = noise
        self.listener: Any = None  # an ActionListener (a Rerun Recorder), told of every primitive

    def action_spec(self, physics: TeaPhysics) -> specs.DiscreteArray:
        return specs.DiscreteArray(len(ACTIONS), dtype=np.int64, name="primitive")

    def before_step(self, action: Any, physics: TeaPhysics) -> None:
        index = primitive_index(action)
        hot_before = self.judge.state[WATER_HOT]  # the judge holds the bits of the last step (nothing moved since)
        outcome = execute_action(physics.tea, ACTIONS[index], self.noise, self.listener)
        self._observation = self.observe(physics)  # its bits are env.state(), read once per step
        self.judge.update(tuple(self._observation["state"]), water_hot_before=hot_before, stuck=outcome.stuck)
        self.info = {"seed": self.seed, "action": ACTIONS[index], "outcome": outcome}
        self._finish_step()


class ServoTask(_TeaTask):
    """Control level: servo targets and finger gaps for one control tick."""

    def __init__(self, observer: Observer, max_steps: int, model: Any, random: Any = None) -> None:
        super().__init__(observer, max_steps, random)
        self.hand = GraspRule(model)
        low, high = model.actuator_ctrlrange[:, 0].copy(), model.actuator_ctrlrange[:, 1].copy()
        self._spec = specs.BoundedArray((model.nu,), np.float64, low, high, name="servo_targets")

    def initialize_episode(self, physics: TeaPhysics) -> None:
        super().initialize_episode(physics)
        self.hand.reset()

    def action_spec(self, physics: TeaPhysics) -> specs.BoundedArray:
        return self._spec

    def before_step(self, action: Any, physics: TeaPhysics) -> None:
        command = servo_command(action, self._spec)
        data = physics.tea.data
        self.hand.before_tick(data, command)
        data.ctrl[:] = command

    def after_step(self, physics: TeaPhysics) -> None:
        self.hand.after_tick(physics.tea.data)
        self._observation = self.observe(physics)  # its bits are env.state(), read once per tick
        self.judge.update(tuple(self._observation["state"]))
        self.info = {"seed": self.seed, "sim_time": physics.tea.sim_time, "held": dict(self.hand.held)}
        self._finish_step()


def primitive_index(action: Any) -> int:
    """The primitive an action names: an integer 0..6 (a 0-d array of one is fine)."""
    value = np.asarray(action)
    if value.shape != () or not np.issubdtype(value.dtype, np.integer) or not 0 <= int(value) < len(ACTIONS):
        raise ValueError(f"action must be an integer 0..{len(ACTIONS) - 1} (one of {', '.join(ACTIONS)}), got {action!r}")
    return int(value)


def servo_command(action: Any, spec: specs.BoundedArray) -> np.ndarray:
    """An action as ``data.ctrl``: 16 finite numbers within the actuators' control ranges."""
    try:
        value = np.asarray(action)
    except (TypeError, ValueError):
        value = None
    if value is None or value.shape != spec.shape or value.dtype.kind not in "biuf":
        raise ValueError(f"action must be {spec.shape[0]} numbers (servo targets and finger gaps), got {action!r}")
    value = value.astype(np.float64, copy=False)
    if not ((value >= spec.minimum) & (value <= spec.maximum)).all():  # NaN fails both comparisons
        i = int(np.flatnonzero(~((value >= spec.minimum) & (value <= spec.maximum)))[0])
        raise ValueError(f"action[{i}] = {float(value[i])} is outside [{spec.minimum[i]}, {spec.maximum[i]}] "
                         f"(the control range of actuator {i})")
    return value


def task_environment(seed: int | None = None, **options: Any) -> control.Environment:
    """The task level as a dm_env: options ``noise`` (motion noise scale, default 0: the clean
    script), ``max_steps`` (default 20), ``proprioception`` (bool), ``camera`` (a scene camera
    name), ``image_size`` ((H, W)) and ``TeaEnv``'s own (``jitter``, ``positions``, ``sleep``,
    ``robot_pose``). ``seed`` seeds the episode seeds (a reset draws one per episode)."""
    own, tea_options = split_options(options, TASK_OPTIONS, "task-level")
    noise = own.get("noise", 0.0)
    if isinstance(noise, bool) or not isinstance(noise, (int, float)) or not (0 <= noise < float("inf")):
        raise EnvOptionError(f"option noise must be a number >= 0, got {noise!r}")
    proprioception = own.get("proprioception", False)
    if not isinstance(proprioception, bool):
        raise EnvOptionError(f"option proprioception must be True or False, got {proprioception!r}")
    observe = _observation_options(own, proprioception=proprioception, poses=False)
    tea = TeaEnv(seed=0, **tea_options)
    task = PrimitiveTask(Observer(tea.model, observe), _positive_int("max_steps", own.get("max_steps", TASK_MAX_STEPS)),
                         float(noise), random=seed)
    return control.Environment(TeaPhysics.of(tea), task, n_sub_steps=0)


def control_environment(seed: int | None = None, **options: Any) -> control.Environment:
    """The control level as a dm_env (one step = one 20 ms control tick): options
    ``max_steps`` (default 6000 ticks), ``camera``, ``image_size`` and ``TeaEnv``'s own."""
    own, tea_options = split_options(options, CONTROL_OPTIONS, "control-level")
    observe = _observation_options(own, proprioception=True, poses=True)
    tea = TeaEnv(seed=0, **tea_options)
    task = ServoTask(Observer(tea.model, observe), _positive_int("max_steps", own.get("max_steps", CONTROL_MAX_STEPS)),
                     tea.model, random=seed)
    return control.Environment(TeaPhysics.of(tea), task, n_sub_steps=tea.steps_per_tick)


def _observation_options(own: Mapping[str, Any], *, proprioception: bool, poses: bool) -> ObservationOptions:
    size = own.get("image_size", (120, 160))
    try:
        size = tuple(size)
    except TypeError:
        raise EnvOptionError(f"option image_size must be (height, width), got {size!r}") from None
    try:
        return ObservationOptions(proprioception=proprioception, poses=poses, camera=own.get("camera"), image_size=size)
    except ValueError as error:
        raise EnvOptionError(str(error)) from None
