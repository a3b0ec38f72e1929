"""What the recorder samples during an episode, kept until it is sent in column batches.

Everything is on one timeline, ``sim_time`` (simulated seconds). :class:`RateLimiter` says
when a sample is due; :class:`PoseBuffer`, :class:`JointBuffer` and :class:`ScalarBuffer`
keep the samples and send them as ``send_columns`` batches (:func:`send_scalars`).
"""

from __future__ import annotations

from typing import Sequence

import mujoco
import numpy as np

from teabot import robot
from teabot.recording.remote import TIMELINE, RemoteStream, rerun_call

MOVED_METRES = 1e-5  # a body whose position and orientation changed less than this is not logged again
MOVED_QUAT = 1e-5
SIDES: dict[str, str] = {"l": "left", "r": "right"}


class RateLimiter:
    """Says yes at most ``hz`` times per simulated second (``hz`` = 0: never)."""

    def __init__(self, hz: float) -> None:
        if hz < 0:
            raise ValueError(f"a recording rate must be >= 0 Hz, got {hz}")
        self.period = 1.0 / hz if hz > 0 else float("inf")
        self.next_time = 0.0 if hz > 0 else float("inf")

    def due(self, t: float) -> bool:
        if t + 1e-9 < self.next_time:
            return False
        # Keep to the grid, so 25 Hz on 50 Hz ticks stays 25 Hz; after a gap, restart from t.
        self.next_time += self.period
        if self.next_time <= t:
            self.next_time = t + self.period
        return True


class PoseBuffer:
    """Body world poses sampled over time, each body kept only when it moved.

    Rows are appended as they are sampled; :meth:`drain` returns, per body, the times and
    poses at which it moved by more than ``MOVED_METRES`` (any coordinate) or ``MOVED_QUAT``
    (any quaternion component) since the last pose kept for it — so a resting body costs
    one row, not one per frame, and a slow drift is kept once it adds up.

    A pose is stored as one row ``(x, y, z, qw, qx, qy, qz)`` per body, so a sample is a
    handful of numpy operations on one ``(bodies, 7)`` array whatever the number of bodies.
    """

    def __init__(self, bodies: Sequence[int]) -> None:
        self.bodies = np.asarray(bodies, dtype=int)
        self.tolerance = np.array([MOVED_METRES] * 3 + [MOVED_QUAT] * 4)
        self.times: list[float] = []
        self.poses: list[np.ndarray] = []
        self.moved: list[np.ndarray] = []
        self.last_kept = np.full((len(self.bodies), 7), np.inf)  # inf: the first sample is always kept

    def sample(self, t: float, xpos: np.ndarray, xquat: np.ndarray) -> None:
        pose = np.concatenate((xpos.take(self.bodies, axis=0), xquat.take(self.bodies, axis=0)), axis=1)
        moved = (np.abs(pose - self.last_kept) > self.tolerance).any(axis=1)
        self.last_kept[moved] = pose[moved]
        self.times.append(t)
        self.poses.append(pose)
        self.moved.append(moved)

    def __len__(self) -> int:
        return len(self.times)

    def drain(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(times (F,), positions (F, B, 3), quaternions (F, B, 4) wxyz, moved (F, B))``; empties the buffer."""
        poses = np.asarray(self.poses).reshape(len(self.times), len(self.bodies), 7)
        arrays = (np.asarray(self.times), poses[..., :3], poses[..., 3:], np.asarray(self.moved))
        self.times, self.poses, self.moved = [], [], []
        return arrays


def send_scalars(stream: RemoteStream, entity: str, times: Sequence[float], values: np.ndarray) -> None:
    """One column batch of ``values`` (F, width) at ``times`` (F,): a row of ``width`` scalars per time.

    Times and row lengths go to the SDK as numpy arrays: from Python lists it converts them
    element by element, ten times slower (≈4 ms for a minute of joint samples).
    """
    times = np.asarray(times, dtype=float)
    values = np.asarray(values, dtype=float).reshape(len(times), -1)
    scalars = rerun_call.Scalars.columns(scalars=values.ravel()).partition(np.full(len(times), values.shape[1]))
    stream.send_columns(entity, indexes=[rerun_call.TimeColumn(TIMELINE, duration=times)], columns=scalars)


class ScalarBuffer:
    """Samples of one plotted entity (``width`` series side by side), sent as one column batch."""

    def __init__(self, entity: str, width: int) -> None:
        self.entity = entity
        self.width = width
        self.times: list[float] = []
        self.values: list[np.ndarray | float] = []

    def append(self, t: float, values: np.ndarray | float) -> None:
        self.times.append(t)
        self.values.append(values)

    def send(self, stream: RemoteStream) -> None:
        """Send what is buffered (one row per sample, ``width`` scalars per row) and empty the buffer."""
        if self.times:
            send_scalars(stream, self.entity, self.times, np.asarray(self.values).reshape(len(self.times), self.width))
        self.times, self.values = [], []


class JointBuffer:
    """Joint positions of several plotted groups, sampled with one gather from ``qpos``.

    ``groups`` maps an entity to qpos addresses of shape (series, k): the entity plots
    ``series`` lines, each the sum of its ``k`` joint positions (k = 1 for an arm's joint,
    2 for a gripper's opening, the sum of its two fingers). The sums are taken when sent.
    """

    def __init__(self, groups: dict[str, np.ndarray]) -> None:
        self.groups = groups
        self.addresses = np.concatenate([a.ravel() for a in groups.values()]) if groups else np.zeros(0, dtype=int)
        self.times: list[float] = []
        self.rows: list[np.ndarray] = []

    def sample(self, t: float, qpos: np.ndarray) -> None:
        self.times.append(t)
        self.rows.append(qpos.take(self.addresses))

    def send(self, stream: RemoteStream) -> None:
        """Send each group's buffered series as one column batch and empty the buffer."""
        if self.times and self.groups:
            rows = np.asarray(self.rows)
            start = 0
            for entity, addresses in self.groups.items():
                series, k = addresses.shape
                block = rows[:, start : start + series * k].reshape(len(self.times), series, k)
                send_scalars(stream, entity, self.times, block.sum(axis=2))
                start += series * k
        self.times, self.rows = [], []


def joint_groups(model: mujoco.MjModel, stream: RemoteStream) -> dict[str, np.ndarray]:
    """Plotted entity -> ``qpos`` addresses (series, k) of ``model``; a series is the sum over k.

    The arms plot each joint (k = 1); a gripper's opening is the sum of its two fingers.
    Groups whose joints the model lacks are left out, so any model can be recorded.
    """

    def address(name: str) -> int | None:
        joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        return int(model.jnt_qposadr[joint]) if joint >= 0 else None

    groups: dict[str, np.ndarray] = {}
    for suffix, side in SIDES.items():
        arm = [address(name) for name in robot.arm_joint_names(suffix)]
        if None not in arm:
            groups[f"robot/joints/{side}"] = np.array(arm)[:, None]
            names = [f"joint_{k}" for k in robot.CHAIN]
            stream.log(f"robot/joints/{side}", rerun_call.SeriesLines(names=names), static=True)
    fingers = [[address(name) for name in robot.finger_joint_names(suffix)] for suffix in SIDES]
    if all(None not in pair for pair in fingers):
        groups["robot/gripper_opening"] = np.array(fingers)
        stream.log("robot/gripper_opening", rerun_call.SeriesLines(names=list(SIDES.values())), static=True)
    return groups
