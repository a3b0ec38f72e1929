"""The YuMi as data: joint names in chain order, limits, speeds, named poses, and indices.

Everything here is read from ``assets/yumi.xml`` or from the robot's fact sheet,
``docs/yumi.md``; code elsewhere finds the robot by these names.
Scenes also hold props with free joints, so an arm's coordinates are never a slice at a
fixed offset: :class:`ArmIndex` resolves them through ``jnt_qposadr`` / ``jnt_dofadr``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import mujoco
import numpy as np

from teabot.assets import ASSETS

__all__ = [
    "ARMS", "CHAIN", "FINGER_SPEED", "FINGER_TRAVEL", "GRIPPER_MAX_FORCE", "GRIPPER_MAX_GAP", "JOINT_SPEED",
    "MIRROR_SIGNS", "N_ARM_JOINTS", "POSE_NAMES", "YUMI_XML", "ArmIndex", "arm_joint_names", "check_arm",
    "finger_joint_names", "gripper_body_name", "load_robot_model", "pose", "set_pose", "tcp_site_name",
]

YUMI_XML: Path = ASSETS / "yumi.xml"

ARMS: tuple[str, ...] = ("l", "r")
# ABB's axis 7 (the "arm angle") is the third joint of the chain.
CHAIN: tuple[str, ...] = ("1", "2", "7", "3", "4", "5", "6")
N_ARM_JOINTS: int = len(CHAIN)

# Fact-sheet maximum joint speeds (rad/s) in chain order: 180 deg/s on j1, j2, j7, j3 and
# 400 deg/s on j4, j5, j6.
JOINT_SPEED: np.ndarray = np.array([3.1416, 3.1416, 3.1416, 3.1416, 6.9813, 6.9813, 6.9813])

# Per finger: 0 = closed, 0.025 m = open; the gripper actuator's ctrl is the gap (both fingers).
FINGER_TRAVEL: float = 0.025
GRIPPER_MAX_GAP: float = 2 * FINGER_TRAVEL
GRIPPER_MAX_FORCE: float = 20.0  # N per finger (fact sheet: hold force up to 20 N)
FINGER_SPEED: float = 0.025  # m/s per finger, the real gripper's top speed

# q_left = MIRROR_SIGNS * q_right puts the left TCP at the y-mirror image of the right one
# (and its frame at the mirrored orientation); checked in tests/test_robot_model.py.
MIRROR_SIGNS: np.ndarray = np.array([-1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0])
JOINT_SPEED.setflags(write=False)
MIRROR_SIGNS.setflags(write=False)

# Keyframes stored in yumi.xml: "home" (ABB calibration, arms folded), "ready" (public
# driver pose, hands in front) and "work" (IK-computed start/return pose of the primitives,
# hands above the table in front of the body, TCP pointing down).
POSE_NAMES: tuple[str, ...] = ("home", "ready", "work")


def check_arm(arm: str) -> str:
    """``arm`` if it is one of :data:`ARMS`; a ``ValueError`` naming them otherwise."""
    if arm not in ARMS:
        raise ValueError(f"unknown arm {arm!r}; expected one of {ARMS}")
    return arm


def arm_joint_names(arm: str) -> tuple[str, ...]:
    """Names of the arm's seven revolute joints in chain order (j1, j2, j7, j3, j4, j5, j6)."""
    check_arm(arm)
    return tuple(f"yumi_joint_{j}_{arm}" for j in CHAIN)


def finger_joint_names(arm: str) -> tuple[str, str]:
    """The two prismatic finger joints of the arm's gripper (main, mirrored)."""
    check_arm(arm)
    return (f"gripper_{arm}_joint", f"gripper_{arm}_joint_m")


def tcp_site_name(arm: str) -> str:
    check_arm(arm)
    return f"tcp_{arm}"


def gripper_body_name(arm: str) -> str:
    check_arm(arm)
    return f"gripper_{arm}_base"


def load_robot_model() -> mujoco.MjModel:
    """Compile the robot alone from ``assets/yumi.xml``."""
    return mujoco.MjModel.from_xml_path(str(YUMI_XML))


@lru_cache(maxsize=1)
def _poses() -> dict[str, dict[str, np.ndarray]]:
    model = load_robot_model()
    poses: dict[str, dict[str, np.ndarray]] = {}
    for name in POSE_NAMES:
        qpos = model.key(name).qpos
        poses[name] = {
            arm: np.array([qpos[model.joint(j).qposadr[0]] for j in arm_joint_names(arm)]) for arm in ARMS
        }
    return poses


def pose(name: str, arm: str) -> np.ndarray:
    """The arm's seven joint angles (rad, chain order) in the named keyframe of yumi.xml."""
    check_arm(arm)
    if name not in POSE_NAMES:
        raise ValueError(f"unknown pose {name!r}; expected one of {POSE_NAMES}")
    return _poses()[name][arm].copy()


@dataclass(frozen=True)
class ArmIndex:
    """Where one arm lives in a model that contains the YuMi (alone or inside a scene).

    Attributes:
        arm: ``"l"`` or ``"r"``.
        qpos: (7,) addresses of the arm joints in ``data.qpos``, chain order.
        dof: (7,) addresses in ``data.qvel`` / Jacobian columns.
        actuators: (7,) ids of the joint-position actuators (``data.ctrl`` indices).
        gripper_actuator: id of the gripper gap actuator.
        fingers_qpos: (2,) qpos addresses of the two finger joints.
        tcp_site: id of the TCP site.
        gripper_body: id of the gripper base body.
        lower, upper: (7,) joint limits (rad).
    """

    arm: str
    qpos: np.ndarray
    dof: np.ndarray
    actuators: np.ndarray
    gripper_actuator: int
    fingers_qpos: np.ndarray
    tcp_site: int
    gripper_body: int
    lower: np.ndarray
    upper: np.ndarray

    @classmethod
    def from_model(cls, model: mujoco.MjModel, arm: str) -> ArmIndex:
        joints = [model.joint(name) for name in arm_joint_names(arm)]
        return cls(
            arm=arm,
            qpos=np.array([j.qposadr[0] for j in joints]),
            dof=np.array([j.dofadr[0] for j in joints]),
            actuators=np.array([model.actuator(name).id for name in arm_joint_names(arm)]),
            gripper_actuator=model.actuator(finger_joint_names(arm)[0]).id,
            fingers_qpos=np.array([model.joint(name).qposadr[0] for name in finger_joint_names(arm)]),
            tcp_site=model.site(tcp_site_name(arm)).id,
            gripper_body=model.body(gripper_body_name(arm)).id,
            lower=np.array([j.range[0] for j in joints]),
            upper=np.array([j.range[1] for j in joints]),
        )

    def gripper_gap(self, data: mujoco.MjData) -> float:
        """Current finger gap (m): the sum of both finger openings."""
        return float(data.qpos[self.fingers_qpos].sum())


def set_pose(model: mujoco.MjModel, data: mujoco.MjData, name: str) -> None:
    """Put both arms in the named pose (joint angles and actuator targets) and run forward
    kinematics. Grippers keep their state; props are untouched."""
    for arm in ARMS:
        index = ArmIndex.from_model(model, arm)
        q = pose(name, arm)
        data.qpos[index.qpos] = q
        data.qvel[index.dof] = 0.0
        data.ctrl[index.actuators] = q
    mujoco.mj_forward(model, data)
