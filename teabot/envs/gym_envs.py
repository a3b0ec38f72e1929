"""The tea task as Gymnasium environments, over the dm_control environments of :mod:`teabot.envs.dm`.

Registered as ``teabot/Tea-v0`` (:class:`TeaGymEnv`, task level) and ``teabot/TeaControl-v0``
(:class:`TeaControlGymEnv`, control level) when ``teabot`` is imported.

Why not ``shimmy.DmControlCompatibilityV0``: its ``info`` is always empty (the task level's
``info["outcome"]``, the primitive's :class:`~teabot.primitives.outcome.Outcome`, would be
lost), and its ``reset(seed=...)`` reseeds only the wrapper's own generator, not the dm
task's, so seeded resets would not reproduce an episode. The adapter here is the same
conversion (dm specs to spaces, ``discount`` 0 → ``terminated``, 1 on the last step →
``truncated``) plus those two, and Gymnasium's rules on bad input: a ``step`` after the
episode ended raises instead of silently starting a new one.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from dm_env import specs

from teabot.envs import dm

RENDER_CAMERA = "front"
RENDER_SIZE = (240, 320)


def space_of(spec: Any) -> gym.Space:
    """The Gymnasium space of a dm_env spec (dicts of arrays, bounded arrays, discrete arrays)."""
    if isinstance(spec, dict):
        return gym.spaces.Dict({name: space_of(s) for name, s in spec.items()})
    if isinstance(spec, specs.DiscreteArray):
        return gym.spaces.Discrete(spec.num_values)
    if isinstance(spec, specs.BoundedArray):
        if spec.dtype == np.int8 and np.all(spec.minimum == 0) and np.all(spec.maximum == 1):
            return gym.spaces.MultiBinary(spec.shape[0] if len(spec.shape) == 1 else spec.shape)
        low = np.broadcast_to(spec.minimum, spec.shape).astype(spec.dtype)
        high = np.broadcast_to(spec.maximum, spec.shape).astype(spec.dtype)
        return gym.spaces.Box(low, high, spec.shape, spec.dtype)
    if isinstance(spec, specs.Array):
        return gym.spaces.Box(-np.inf, np.inf, spec.shape, spec.dtype)
    raise TypeError(f"no Gymnasium space for the dm_env spec {spec!r}")


class _TeaGym(gym.Env):
    """A dm_control tea environment behind Gymnasium's API (see the module docstring)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(self, environment: Any, render_mode: str | None = None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise dm.EnvOptionError(f"unknown render_mode {render_mode!r}; known: rgb_array")
        self.render_mode = render_mode
        self.dm_env = environment
        self.observation_space = space_of(environment.observation_spec())
        self.action_space = space_of(environment.action_spec())
        self._episode_over = True  # reset() first

    @property
    def tea(self) -> Any:
        """The :class:`teabot.TeaEnv` underneath (its model, data, state, ...)."""
        return self.dm_env.physics.tea

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        """A new episode. ``seed`` fixes the layout jitter and the motion noise; ``None`` draws
        the episode's seed from the env's generator (itself seeded by the first seeded reset)."""
        super().reset(seed=seed)
        if options:
            raise dm.EnvOptionError(f"unknown reset option {next(iter(options))!r}: the tea envs take none "
                                    f"(pass environment options to gymnasium.make)")
        task = self.dm_env.task
        task.next_seed = int(seed) if seed is not None else int(self.np_random.integers(2**31 - 1))
        timestep = self.dm_env.reset()
        self._episode_over = False
        return timestep.observation, dict(task.info)

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        if self._episode_over:
            raise RuntimeError("step() on an episode that has ended (terminated or truncated) or not begun: call reset() first")
        timestep = self.dm_env.step(action)  # the task raises ValueError for an action outside the space
        terminated = bool(timestep.last() and timestep.discount == 0.0)
        truncated = bool(timestep.last() and not terminated)
        self._episode_over = terminated or truncated
        return timestep.observation, float(timestep.reward), terminated, truncated, dict(self.dm_env.task.info)

    def render(self) -> np.ndarray | None:
        """An RGB image of the scene from the ``front`` camera (``render_mode="rgb_array"``)."""
        if self.render_mode is None:
            return None
        return self.dm_env.physics.render_camera(RENDER_CAMERA, RENDER_SIZE)

    def close(self) -> None:
        self.dm_env.close()


class TeaGymEnv(_TeaGym):
    """Task level: ``Discrete(7)`` primitives (``tasks.task.ACTIONS`` order), observation
    ``{"state": MultiBinary(6)}`` (+ ``joint_pos``, ``joint_vel``, ``camera`` on request);
    ``info["outcome"]`` is the primitive's Outcome. Options: :func:`teabot.envs.dm.task_environment`'s."""

    def __init__(self, render_mode: str | None = None, **options: Any) -> None:
        super().__init__(dm.task_environment(**options), render_mode)

    def set_listener(self, listener: Any) -> None:
        """Tell ``listener`` (a :class:`teabot.Recorder`) of every primitive, as ``teabot execute`` does."""
        self.dm_env.task.listener = listener


class TeaControlGymEnv(_TeaGym):
    """Control level: ``Box(16)`` = ``data.ctrl`` for one 20 ms tick (servo targets and finger
    gaps, the actuators' ranges), observation joints, TCPs, props and the six bits.
    Options: :func:`teabot.envs.dm.control_environment`'s."""

    def __init__(self, render_mode: str | None = None, **options: Any) -> None:
        super().__init__(dm.control_environment(**options), render_mode)
