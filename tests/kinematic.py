"""Scripted motion of a prop without the robot: for tests and checks of the scene physics.

A free body is *driven* along a path of poses: before each physics step its free joint is
set to the pose at t and its velocity to the one that reaches the pose at t + dt
(``mj_differentiatePos``), so that everything it touches (particles inside a kettle, a cup
it bumps) feels a body moving at that velocity; gravity and contacts act on it for one step
and are overruled at the next. Nothing here sets a task bit: the readout has to see what
the motion did.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Callable

import mujoco
import numpy as np

from teabot.props import CUP_RIM_HEIGHT

if TYPE_CHECKING:
    from teabot.world.env import TeaEnv

Pose = tuple[np.ndarray, np.ndarray]  # position (3,), quaternion (w, x, y, z)
UPRIGHT = np.array([1.0, 0.0, 0.0, 0.0])


def place(env: TeaEnv, body: str, position: np.ndarray, quat: np.ndarray = UPRIGHT) -> None:
    """Set free body ``body`` (its free joint has the body's name) at rest at a pose."""
    adr, dof = env.joint_qpos_address(body), env.joint_dof_address(body)
    env.data.qpos[adr : adr + 7] = np.r_[position, quat]
    env.data.qvel[dof : dof + 6] = 0


def drive(env: TeaEnv, body: str, pose_at: Callable[[float], Pose], duration: float) -> None:
    """Move free body ``body`` along ``pose_at(t)`` for ``duration`` s (t from 0), through ``env.step``."""
    adr, dof = env.joint_qpos_address(body), env.joint_dof_address(body)
    dt = env.model.opt.timestep
    velocity = np.zeros(env.model.nv)
    now, after = env.data.qpos.copy(), env.data.qpos.copy()
    for i in range(round(duration / dt)):
        now[:] = after[:] = env.data.qpos
        now[adr : adr + 7] = np.r_[pose_at(i * dt)]
        after[adr : adr + 7] = np.r_[pose_at((i + 1) * dt)]
        mujoco.mj_differentiatePos(env.model, velocity, dt, now, after)
        env.data.qpos[adr : adr + 7] = now[adr : adr + 7]
        env.data.qvel[dof : dof + 6] = velocity[dof : dof + 6]
        env.step(1)


def water_in_kettle(env: TeaEnv) -> np.ndarray:
    """Boolean mask over the water particles: in the kettle (its body or its spout), one
    volume at a time (the survey of ``env.step`` tests them all at once)."""
    body, spout = env.readout.kettle
    points = env.data.xipos[env.readout.water]
    return body.contains(env.data, points) | spout.contains(env.data, points)


def _matrix(quat: np.ndarray) -> np.ndarray:
    matrix = np.empty(9)
    mujoco.mju_quat2Mat(matrix, quat)
    return matrix.reshape(3, 3)


def pour(
    env: TeaEnv,
    container: str,
    spout: str,
    tilt_deg: float = 100.0,
    move: float = 1.0,
    tilt: float = 1.5,
    hold: float = 1.0,
    put_back: bool = False,
) -> None:
    """Pour from ``container`` into the cup, by driving the container alone.

    In ``move`` s the container rises (cosine profile) until its spout site is over the
    cup's centre and its base 1 cm above the rim; in ``tilt`` s it tips forward about the
    spout site's horizontal axis across the spout (the container's y axis) by ``tilt_deg``,
    the spout tip staying put; then it holds for ``hold`` s. With ``put_back`` it then goes
    the same way back (without the hold) and is set down where it stood.
    """
    start, quat0 = env.body_pose(container)
    tip0, _ = env.site_pose(spout)
    axis = _matrix(quat0)[:, 1]
    cup, _ = env.body_pose("cup")
    tip = np.array([cup[0], cup[1], cup[2] + CUP_RIM_HEIGHT + 0.01 + tip0[2] - start[2]])
    lifted = start + tip - tip0
    arm = tip0 - start  # container origin -> spout tip, world frame

    def pose_at(t: float) -> Pose:
        if t < move:
            s = 0.5 - 0.5 * math.cos(math.pi * t / move)
            return start + s * (lifted - start), quat0
        tilt_quat = np.empty(4)
        mujoco.mju_axisAngle2Quat(tilt_quat, axis, math.radians(tilt_deg) * min(1.0, (t - move) / tilt))
        quat = np.empty(4)
        mujoco.mju_mulQuat(quat, tilt_quat, quat0)
        return tip - _matrix(tilt_quat) @ arm, quat

    drive(env, container, pose_at, move + tilt + hold)
    if put_back:
        drive(env, container, lambda t: pose_at(move + tilt - t), move + tilt)
        place(env, container, start, quat0)
