"""What the environments observe, read off ``TeaEnv``'s physics, and its dm_env specs.

Entries (each optional but ``state``):

* ``state`` — the six task bits (``tasks.task.BITS`` order), int8 0/1, from ``env.state()``;
* ``joint_pos`` (16,) — the seven arm joints of the left arm (chain order), the left finger
  gap (m), then the same for the right arm: the layout of ``data.ctrl``, so a position
  target and what it aims at share an index;
* ``joint_vel`` (16,) — their rates (rad/s; the gap's is the sum of both fingers' speeds);
* ``tcp_pose`` (2, 7) — left and right TCP: world position (m) and quaternion (w, x, y, z);
* ``prop_pose`` (N, 7) — the props' bodies (:data:`PROP_BODIES`), the same layout;
* ``camera`` (H, W, 3) uint8 — an image from a named camera of the scene.

The task level observes ``state`` (plus ``joint_pos``/``joint_vel`` with
``proprioception=True``, plus ``camera``); the control level everything but the camera by
default.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass
from typing import Any, Protocol

import mujoco
import numpy as np
from dm_env import specs

from teabot.robot.model import ARMS, ArmIndex, finger_joint_names
from teabot.props import GRASPABLE


class ObservedEnv(Protocol):
    """What an observation is read from (``teabot.TeaEnv`` is one)."""

    model: mujoco.MjModel
    data: mujoco.MjData

    def state(self) -> tuple[int, ...]: ...

# The props whose poses the control level observes (free bodies a hand moves or that hold the tea).
PROP_BODIES: tuple[str, ...] = ("cup", *GRASPABLE, "sugar_bowl")
CAMERAS: tuple[str, ...] = ("front", "overview", "top", "left")
N_JOINTS = 16  # 7 arm joints and a finger gap per arm, the data.ctrl layout


@dataclass(frozen=True)
class ObservationOptions:
    """Which entries to observe besides the six bits (always there: the judge reads them);
    ``camera`` is a camera name or ``None``, ``image_size`` (H, W)."""

    proprioception: bool = False
    poses: bool = False
    camera: str | None = None
    image_size: tuple[int, int] = (120, 160)

    def __post_init__(self) -> None:
        if self.camera is not None and self.camera not in CAMERAS:
            raise ValueError(f"option camera: unknown camera {self.camera!r}; known: {', '.join(CAMERAS)}")
        height, width = self.image_size
        if not (isinstance(height, int) and isinstance(width, int) and 8 <= height <= 1080 and 8 <= width <= 1920):
            raise ValueError(f"option image_size must be (height, width) in pixels, 8..1080 x 8..1920, got {self.image_size!r}")


class Observer:
    """Builds the observation of ``options`` from a model and data (addresses looked up once)."""

    def __init__(self, model: mujoco.MjModel, options: ObservationOptions) -> None:
        self.options = options
        self._arms = [ArmIndex.from_model(model, arm) for arm in ARMS]
        # In the data.ctrl layout [arm l (7), gap l, arm r (7), gap r]: the qpos / qvel address
        # of each slot (a gap's main finger), and of the mirrored finger added to the gap slots.
        qpos, dof, mirror_qpos, mirror_dof = [], [], [], []
        for index in self._arms:
            main, mirror = (model.joint(n) for n in finger_joint_names(index.arm))  # for their dof addresses
            qpos.extend([*index.qpos, int(index.fingers_qpos[0])])
            dof.extend([*index.dof, int(main.dofadr[0])])
            mirror_qpos.append(int(index.fingers_qpos[1]))
            mirror_dof.append(int(mirror.dofadr[0]))
        self._qpos, self._dof = np.array(qpos), np.array(dof)
        self._mirror_qpos, self._mirror_dof = np.array(mirror_qpos), np.array(mirror_dof)
        self._gap_slots = np.array([7, 15])
        self._tcp_sites = [index.tcp_site for index in self._arms]
        self._prop_ids = np.array([model.body(name).id for name in PROP_BODIES])

    def spec(self) -> OrderedDict[str, specs.Array]:
        """The dm_env observation spec (an ordered dict of arrays)."""
        o = self.options
        out: OrderedDict[str, specs.Array] = OrderedDict()
        out["state"] = specs.BoundedArray((6,), np.int8, 0, 1, name="state")
        if o.proprioception:
            out["joint_pos"] = specs.Array((N_JOINTS,), np.float64, name="joint_pos")
            out["joint_vel"] = specs.Array((N_JOINTS,), np.float64, name="joint_vel")
        if o.poses:
            out["tcp_pose"] = specs.Array((len(ARMS), 7), np.float64, name="tcp_pose")
            out["prop_pose"] = specs.Array((len(PROP_BODIES), 7), np.float64, name="prop_pose")
        if o.camera is not None:
            out["camera"] = specs.BoundedArray((*o.image_size, 3), np.uint8, 0, 255, name="camera")
        return out

    def observe(self, env: ObservedEnv, render: Any = None) -> OrderedDict[str, np.ndarray]:
        """The observation now. ``env`` is a ``TeaEnv`` (an :class:`ObservedEnv`); ``render(camera, (H, W))`` gives the
        image (the dm_control physics' renderer)."""
        o, data = self.options, env.data
        out: OrderedDict[str, np.ndarray] = OrderedDict()
        out["state"] = np.array(env.state(), dtype=np.int8)  # refreshes the frames (mj_kinematics)
        if o.proprioception:
            pos, vel = data.qpos[self._qpos], data.qvel[self._dof]  # copies
            pos[self._gap_slots] += data.qpos[self._mirror_qpos]  # the gap: both fingers' openings
            vel[self._gap_slots] += data.qvel[self._mirror_dof]
            out["joint_pos"], out["joint_vel"] = pos, vel
        if o.poses:
            tcp = np.empty((len(ARMS), 7))
            for row, site in zip(tcp, self._tcp_sites):
                row[:3] = data.site_xpos[site]
                mujoco.mju_mat2Quat(row[3:], data.site_xmat[site])
            out["tcp_pose"] = tcp
            out["prop_pose"] = np.hstack((data.xpos[self._prop_ids], data.xquat[self._prop_ids]))
        if o.camera is not None:
            if render is None:
                raise RuntimeError("a camera observation needs a renderer (build the env through teabot.envs)")
            out["camera"] = np.asarray(render(o.camera, o.image_size), dtype=np.uint8)
        return out
