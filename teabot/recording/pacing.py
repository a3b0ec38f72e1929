"""The camera's pace: a frame now and then, many while something falls into (or past) the cup.

A reviewer wants to see the liquid and the ingredients on their way, not the arm's slow
approach. :class:`CameraPacer` takes frames at ``slow_hz`` and, while something is *in
flight* and for :data:`HOLD_SECONDS` after, at ``fast_hz``. In flight, read off the
physics: a water or milk particle, a sugar cube or the teabag moves faster than
:data:`FALLING_SPEED`. A hand carries a container at ≤ 0.25 m/s and turns it at ≤ 3 rad/s
(≤ 0.2 m/s at its rim), so only a pour's stream, a drop or a spill moves that fast: a
particle falling from rest passes 0.6 m/s after 2 cm. The test costs one gather of the
free joints' linear velocities (``qvel``), made only when a fast frame would be due.
"""

from __future__ import annotations

from typing import Sequence

import mujoco
import numpy as np

from teabot.recording.buffers import RateLimiter

FALLING_SPEED = 0.6  # m/s
HOLD_SECONDS = 0.5  # fast frames go on this long after the last thing in flight


def free_linear_dofs(model: mujoco.MjModel, bodies: Sequence[int]) -> np.ndarray:
    """(B, 3) ``qvel`` addresses of the linear velocity (world frame) of each body's free joint."""
    rows = []
    for body in bodies:
        joint = int(model.body_jntadr[body])
        if joint >= 0 and model.jnt_type[joint] == mujoco.mjtJoint.mjJNT_FREE:
            rows.append(int(model.jnt_dofadr[joint]) + np.arange(3))
    return np.array(rows, dtype=int).reshape(-1, 3)


def falling_bodies(model: mujoco.MjModel) -> np.ndarray:
    """The bodies whose speed says something is in flight: liquid particles, sugar cubes, the teabag."""
    from teabot.state.readout import particle_bodies
    from teabot.props import MILK_PREFIX, SUGAR_CUBES, TEABAG, WATER_PREFIX

    named = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name) for name in (*SUGAR_CUBES, TEABAG.name)]
    return np.concatenate([particle_bodies(model, WATER_PREFIX), particle_bodies(model, MILK_PREFIX),
                           np.array([b for b in named if b >= 0], dtype=int)])


class CameraPacer:
    """Says when a camera frame is due (see the module docstring); ``fast_hz`` = 0: never fast."""

    def __init__(self, model: mujoco.MjModel, slow_hz: float, fast_hz: float) -> None:
        self.slow = RateLimiter(slow_hz)
        self.fast = RateLimiter(fast_hz)
        self.dofs = free_linear_dofs(model, falling_bodies(model))
        self.fast_until = -np.inf

    def in_flight(self, data: mujoco.MjData) -> bool:
        if not len(self.dofs):
            return False
        velocities = data.qvel[self.dofs]
        return bool((np.einsum("ij,ij->i", velocities, velocities) > FALLING_SPEED**2).any())

    def due(self, t: float, data: mujoco.MjData) -> bool:
        slow = self.slow.due(t)
        if self.fast.due(t):
            if self.in_flight(data):
                self.fast_until = t + HOLD_SECONDS
            if t <= self.fast_until and not slow:
                return True
        return slow
