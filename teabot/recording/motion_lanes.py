"""Where each hand was sent and where it went: TCP trails, IK targets and waypoints, servo tracking.

Sampled with the body poses (:class:`MotionLanes.sample`) and sent with them in column batches:

- ``world/tcp/{left,right}/trail``: the TCP's path (``LineStrips3D``) since the current action
  started, one point per :data:`TRAIL_EVERY` pose samples and the TCP itself last, re-logged
  every :data:`TRAIL_PERIOD` simulated seconds, so at any time the strip ends where the
  hand is (at most a period ago). Drawing the path of the action, not of the whole episode,
  keeps the data linear in an action's length per re-log and the picture readable;
- ``world/tcp/{left,right}/ik_target``: the IK's current TCP target (the point of the
  Cartesian path the reference is being pulled to), logged when it moved; a joint-space move
  (to and from the ``work`` pose) has no TCP target, and the point stays at the last one;
- ``world/tcp/{left,right}/waypoints``: the goal of every Cartesian move of the action so far;
- ``robot/commanded/{left,right}``: the servo targets handed to the seven joint servos
  (``data.ctrl``: the reference plus the velocity lead, see :mod:`teabot.robot.motion.servo`),
  and ``robot/tracking_error/{left,right}``: commanded minus measured (rad), which the
  lead makes zero on average while a joint moves steadily.

The IK target and the goals are read off the motion layer of the robot acting in the scene
(``env.actor``, a :class:`teabot.primitives.Robot`: its ``motion``); before its first action there is none.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from teabot import robot
from teabot.recording.buffers import SIDES, TIMELINE, send_scalars
from teabot.recording.recordable import RecordableEnv
from teabot.recording.remote import Call, RemoteStream, rerun_call

TRAIL_EVERY = 2  # pose samples per trail point (12.5 Hz at the recorder's 25 Hz)
TRAIL_PERIOD = 0.5  # s between two re-logs of a trail
TRAIL_RGBA = {"l": 0x1E88E5FF, "r": 0xFB8C00FF}
TARGET_RGBA, WAYPOINT_RGBA = 0xFFFFFFFF, 0xFDD835FF
MOVED = 1e-4  # m: an IK target closer than this to the last one logged is not logged again


class MotionLanes:
    """Samples the TCPs, the IK targets and the servo targets of both arms (see the module docstring)."""

    def __init__(self, model: mujoco.MjModel, env: RecordableEnv, stream: RemoteStream) -> None:
        self.env = env
        self.arms = [arm for arm in robot.ARMS if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE,
                                                                    robot.tcp_site_name(arm)) >= 0]
        self.sites = {arm: model.site(robot.tcp_site_name(arm)).id for arm in self.arms}
        index = {arm: robot.ArmIndex.from_model(model, arm) for arm in self.arms}
        # One gather per sample: the servo targets of both arms, then their measured joints.
        self.ctrl_ids = np.concatenate([index[arm].actuators for arm in self.arms]).astype(int)
        self.qpos_ids = np.concatenate([index[arm].qpos for arm in self.arms]).astype(int)
        self.site_ids = np.array([self.sites[arm] for arm in self.arms], dtype=int)
        self.times: list[float] = []
        self.servo_rows: list[np.ndarray] = []
        names = [f"joint_{k}" for k in robot.CHAIN]
        for arm in self.arms:
            for entity in (f"robot/commanded/{SIDES[arm]}", f"robot/tracking_error/{SIDES[arm]}"):
                stream.log(entity, rerun_call.SeriesLines(names=names), static=True)
            path = f"world/tcp/{SIDES[arm]}"
            stream.log(f"{path}/trail", rerun_call.LineStrips3D.from_fields(colors=TRAIL_RGBA[arm], radii=0.002), static=True)
            stream.log(f"{path}/ik_target", rerun_call.Points3D.from_fields(colors=TARGET_RGBA, radii=0.006), static=True)
            stream.log(f"{path}/waypoints", rerun_call.Points3D.from_fields(colors=WAYPOINT_RGBA, radii=0.008), static=True)
        self.trail: dict[str, list[np.ndarray]] = {arm: [] for arm in self.arms}
        self.trail_rows: dict[str, list[tuple[float, np.ndarray]]] = {arm: [] for arm in self.arms}
        self.targets: dict[str, list[tuple[float, np.ndarray]]] = {arm: [] for arm in self.arms}
        self.waypoints: dict[str, list[np.ndarray]] = {arm: [] for arm in self.arms}
        self.waypoint_rows: dict[str, list[tuple[float, np.ndarray]]] = {arm: [] for arm in self.arms}
        self.last_goal: dict[str, Any] = {}
        self.last_target: dict[str, np.ndarray] = {}  # across sends, so a batch never repeats an unmoved target
        self.samples = 0
        self.next_trail = 0.0

    def start_action(self, t: float) -> None:
        """A new action: its trails and waypoints start afresh (logged at once, so the last one clears)."""
        for arm in self.arms:
            self.trail[arm] = [self.env.data.site_xpos[self.sites[arm]].copy()]
            self.waypoints[arm] = []
            self.trail_rows[arm].append((t, np.asarray(self.trail[arm])))
            self.waypoint_rows[arm].append((t, np.zeros((0, 3))))
        self.next_trail = t + TRAIL_PERIOD

    def finish_action(self, t: float) -> None:
        """The action ended: its whole trail, to the hand, logged now (a next action's restarts it)."""
        for arm, here in zip(self.arms, self.env.data.site_xpos.take(self.site_ids, axis=0)):
            self.trail_rows[arm].append((t, np.vstack([*self.trail[arm], here])))

    def sample(self, t: float, force_trail: bool = False) -> None:
        """One pose sample at simulated time ``t`` (``force_trail``: re-log the trails now, e.g. at close)."""
        data = self.env.data
        self.times.append(t)
        self.servo_rows.append(np.concatenate((data.ctrl.take(self.ctrl_ids), data.qpos.take(self.qpos_ids))))
        sparse = self.samples % TRAIL_EVERY == 0
        self.samples += 1
        if sparse:
            for arm, here in zip(self.arms, data.site_xpos.take(self.site_ids, axis=0)):
                self.trail[arm].append(here)
            self._sample_motion(t)
        if force_trail or t + 1e-9 >= self.next_trail:
            self.next_trail = t + TRAIL_PERIOD
            for arm, here in zip(self.arms, data.site_xpos.take(self.site_ids, axis=0)):
                self.trail_rows[arm].append((t, np.vstack([*self.trail[arm], here])))

    def _sample_motion(self, t: float) -> None:
        """The IK targets and the move goals (every :data:`TRAIL_EVERY` samples)."""
        motion = getattr(self.env.actor, "motion", None)  # None: no robot yet, or one that has not moved
        if motion is None:
            return
        for arm in self.arms:
            pose = motion.ik.frame_tasks[arm].transform_target_to_world  # None before the first target
            target = None if pose is None else np.asarray(pose.translation())
            last = self.last_target.get(arm)
            if target is not None and (last is None or np.max(np.abs(last - target)) > MOVED):
                self.targets[arm].append((t, target))
                self.last_target[arm] = target
            goal = motion.goals.get(arm)
            if goal is not None and goal is not self.last_goal.get(arm):
                self.last_goal[arm] = goal
                self.waypoints[arm].append(np.asarray(goal.translation()))
                self.waypoint_rows[arm].append((t, np.asarray(self.waypoints[arm])))

    def send(self, stream: RemoteStream) -> None:
        """Send what is buffered as column batches and empty the buffers."""
        if self.times:
            rows = np.asarray(self.servo_rows)
            n = robot.N_ARM_JOINTS
            commanded, measured = rows[:, : len(self.ctrl_ids)], rows[:, len(self.ctrl_ids) :]
            for i, arm in enumerate(self.arms):
                joints = slice(i * n, (i + 1) * n)
                send_scalars(stream, f"robot/commanded/{SIDES[arm]}", self.times, commanded[:, joints])
                send_scalars(stream, f"robot/tracking_error/{SIDES[arm]}", self.times,
                             commanded[:, joints] - measured[:, joints])
        self.times, self.servo_rows = [], []
        for arm in self.arms:
            path = f"world/tcp/{SIDES[arm]}"
            rows = self.trail_rows[arm]
            if rows:
                stream.send_columns(f"{path}/trail", indexes=[_times(rows)],
                                    columns=rerun_call.LineStrips3D.columns(strips=[strip for _, strip in rows]))
            for entity, batches in ((f"{path}/ik_target", [(t, p[None]) for t, p in self.targets[arm]]),
                                    (f"{path}/waypoints", self.waypoint_rows[arm])):
                if batches:
                    points = np.concatenate([p for _, p in batches]).reshape(-1, 3)
                    lengths = np.array([len(p) for _, p in batches])
                    stream.send_columns(entity, indexes=[_times(batches)],
                                        columns=rerun_call.Points3D.columns(positions=points).partition(lengths))
            self.trail_rows[arm], self.targets[arm], self.waypoint_rows[arm] = [], [], []


def _times(rows: list[tuple[float, np.ndarray]]) -> Call:
    return rerun_call.TimeColumn(TIMELINE, duration=np.array([t for t, _ in rows]))
