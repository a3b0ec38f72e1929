"""The motion layer: mink IK over both YuMi arms, joint-position servos in the physics loop.

Public API: :class:`ArmMotion` (``move_tcp``, ``move_tcps``, ``move_joints``, ``move_to_pose``,
``set_gripper``, ``hold``, ``tcp_pose``, ``reachable``, ``gripper_gap``) and its
:class:`MoveResult`; :class:`DualArmIK` is the IK underneath.
"""

from teabot.robot.motion.arm_motion import REASONS, ArmMotion, MoveResult
from teabot.robot.motion.ik import DualArmIK

__all__ = ["REASONS", "ArmMotion", "DualArmIK", "MoveResult"]
