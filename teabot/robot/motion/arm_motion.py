"""The motion layer's commands: straight TCP moves, joint-space moves, the grippers, holding still.

:class:`ArmMotion` moves both YuMi arms in a MuJoCo environment with the physics in the loop;
the reference configuration, the IK steps, the servo targets with their velocity
feed-forward and the collision stop are the servo loop's (:mod:`teabot.robot.motion.servo`).

A move ends ``ok`` when the measured TCP is within tolerance of its goal. It fails, without
raising, with reason ``"unreachable"`` (the IK cannot bring its reference within tolerance:
workspace, joint limits, collision avoidance), ``"collision"`` (the physics reports a contact
between the two arms, or of an arm link with anything else; the arm stops where it is) or
``"timeout"`` (the IK got there but the arm did not, e.g. blocked by an object).
"""

from __future__ import annotations

import math
from typing import Mapping

import mujoco
import numpy as np

from teabot import robot
from teabot.robot.motion.path import CartesianPath
from teabot.robot.motion.servo import REASONS, MoveResult, ServoLoop, SteppableEnv, Target, check_positive

__all__ = ["REASONS", "ArmMotion", "MoveResult", "SteppableEnv"]

GAP_TOLERANCE = 1e-3  # m: a gripper command has arrived (or stalled short) beyond this
STOPPED = 1e-4  # m per tick: fingers moving less than this have stopped
STALL_TICKS = 3  # this many stopped ticks, short of the command, is a stall (the fingers pinch something)


class ArmMotion(ServoLoop):
    """Motion commands for both YuMi arms in a MuJoCo environment.

    Args:
        env: anything with ``model``, ``data`` and ``step(n)`` (all stepping goes through it).
        control_dt: control period (s); must be a multiple of the physics time step.
        ik_period: control ticks per IK step (the servo reference is interpolated in between).
        speed_scale: fraction of the fact-sheet joint speeds the IK may command.
        table_height: world z of the table top (a plane the IK keeps the links above).
        max_speed: default TCP speed limit (m/s) of Cartesian moves.
        max_angular_speed: default TCP rotation-rate limit (rad/s).
        obstacles: stand-ins for props the arm links keep ``obstacle_margin`` (m) from
            (:data:`teabot.robot.motion.ik.ObstacleSpec`), each following its scene body;
            those named in :attr:`ignored_obstacles` (props being handled) are left out.
        held: stand-ins for containers a hand may hold (:data:`teabot.robot.motion.ik.HeldSpec`);
            the one in :attr:`held_objects` keeps ``held_margin`` (m) from the obstacles, the
            other arm and the body.
    """

    def tcp_pose(self, arm: str) -> tuple[np.ndarray, np.ndarray]:
        """Measured TCP pose: (position (3,), quaternion (w, x, y, z)) in the world frame."""
        site = self._index(arm).tcp_site
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, self.env.data.site_xmat[site])
        return self.env.data.site_xpos[site].copy(), quat

    def move_tcp(
        self,
        arm: str,
        position: np.ndarray,
        orientation: np.ndarray | None = None,
        *,
        max_speed: float | None = None,
        tolerance: float = 0.005,
        angle_tolerance: float = 0.05,
        timeout: float | None = None,
    ) -> MoveResult:
        """Move one TCP along a straight line to ``position`` (world, m), turning to
        ``orientation`` (quaternion w, x, y, z or rotation matrix; None keeps the current one);
        the other arm holds its pose (yielding only to avoid a collision).

        Args:
            max_speed: TCP speed limit (m/s); default the instance's.
            tolerance: position tolerance (m) of the measured TCP at the goal.
            angle_tolerance: orientation tolerance (rad).
            timeout: simulated seconds allowed (default: path duration + 2 s).
        """
        return self.move_tcps({arm: (position, orientation)}, max_speed=max_speed, tolerance=tolerance,
                              angle_tolerance=angle_tolerance, timeout=timeout)

    def move_tcps(
        self,
        targets: Mapping[str, Target],
        *,
        max_speed: float | None = None,
        tolerance: float = 0.005,
        angle_tolerance: float = 0.05,
        timeout: float | None = None,
    ) -> MoveResult:
        """Move several TCPs at once (``{arm: (position, orientation or None)}``), each on its
        straight path, all timed to arrive together. Arms not listed hold their pose."""
        if not targets:
            raise ValueError("move_tcps needs at least one arm's target")
        check_positive(max_speed=max_speed, tolerance=tolerance, angle_tolerance=angle_tolerance, timeout=timeout)
        self._sync_reference()
        self._place_obstacles()
        self.ik.hold_targets()
        goals = {arm: self._goal_pose(arm, position, orientation) for arm, (position, orientation) in targets.items()}
        if not self._solvable(goals, tolerance, angle_tolerance):
            return MoveResult(False, "unreachable", 0.0)
        speed = self.max_speed if max_speed is None else max_speed
        paths = {
            arm: CartesianPath(self.ik.tcp_pose(arm), goal, speed, self.max_angular_speed, 2 * self.control_dt)
            for arm, goal in goals.items()
        }
        duration = max(path.duration for path in paths.values())
        for path in paths.values():
            path.stretch_to(duration)  # arrive together
        self.goals.update(goals)
        return self._follow(paths, goals, tolerance, angle_tolerance, duration + 2.0 if timeout is None else timeout)

    def reachable(self, arm: str, position: np.ndarray, orientation: np.ndarray | None = None,
                  *, tolerance: float = 0.005, angle_tolerance: float = 0.05) -> bool:
        """Whether the IK can bring the arm's TCP to the pose from the current configuration
        (joint limits and collision avoidance included), without stepping the physics."""
        check_positive(tolerance=tolerance, angle_tolerance=angle_tolerance)
        self._sync_reference()
        self._place_obstacles()
        self.ik.hold_targets()
        goal = self._goal_pose(arm, position, orientation)
        return self._solvable({arm: goal}, tolerance, angle_tolerance)

    def move_joints(self, arm: str, q: np.ndarray, *, speed_scale: float | None = None,
                    tolerance: float = 0.01, timeout: float | None = None) -> MoveResult:
        """Move one arm in joint space to ``q`` (7 angles, chain order) on a minimum-jerk
        profile limited by the fact-sheet joint speeds times ``speed_scale``; the other arm
        holds. No IK and no collision avoidance (the physics still reports collisions)."""
        return self._move_joints({arm: q}, speed_scale, tolerance, timeout)

    def move_to_pose(self, name: str, *, speed_scale: float | None = None, tolerance: float = 0.01,
                     timeout: float | None = None) -> MoveResult:
        """Both arms at once, in joint space, to a named pose of :mod:`teabot.robot`
        (``"work"`` is the primitives' start and return pose)."""
        return self._move_joints({arm: robot.pose(name, arm) for arm in robot.ARMS}, speed_scale, tolerance, timeout)

    def set_gripper(self, arm: str, gap: float, *, force: float = robot.GRIPPER_MAX_FORCE,
                    timeout: float = 3.0) -> MoveResult:
        """Open or close a gripper to a finger gap (m, 0 = closed, 0.05 = open) at the real
        gripper's finger speed, squeezing with at most ``force`` (N per finger). Ends ok when
        the gap is reached or the fingers stall on an object (check contacts for a grasp).
        The force limit stays in the model until the next call."""
        if not 0.0 <= gap <= robot.GRIPPER_MAX_GAP:
            raise ValueError(f"gripper gap must be in [0, {robot.GRIPPER_MAX_GAP}] m, got {gap}")
        if not 0.0 < force <= robot.GRIPPER_MAX_FORCE:
            raise ValueError(f"gripper force must be in (0, {robot.GRIPPER_MAX_FORCE}] N, got {force}")
        check_positive(timeout=timeout)
        index = self._index(arm)
        data = self.env.data
        self.env.model.actuator_forcerange[index.gripper_actuator] = (-force, force)
        step = 2 * robot.FINGER_SPEED * self.control_dt  # the gap changes at twice the finger speed
        start_time = data.time
        stalled_ticks = 0
        for _ in range(math.ceil(timeout / self.control_dt)):
            ctrl = data.ctrl[index.gripper_actuator]
            data.ctrl[index.gripper_actuator] = ctrl + min(max(gap - ctrl, -step), step)
            previous_gap = index.gripper_gap(data)
            self.env.step(self.substeps)
            current_gap = index.gripper_gap(data)
            if abs(current_gap - gap) < GAP_TOLERANCE and data.ctrl[index.gripper_actuator] == gap:
                return MoveResult(True, None, data.time - start_time)
            # Stalled: the fingers stopped well short of the commanded gap (they pinch something).
            # Command the final gap at once: the force limit, not the ramp, sets the squeeze.
            # "Well short" is the arrival tolerance: a soft contact lets the pads sink into a
            # small object by millimetres, so the stall may lie within a few mm of the target.
            lagging = abs(data.ctrl[index.gripper_actuator] - current_gap) > GAP_TOLERANCE
            stalled_ticks = stalled_ticks + 1 if lagging and abs(current_gap - previous_gap) < STOPPED else 0
            if stalled_ticks >= STALL_TICKS:
                data.ctrl[index.gripper_actuator] = gap
                self.env.step(self.substeps)
                return MoveResult(True, None, data.time - start_time)
        return MoveResult(False, "timeout", data.time - start_time)

    def gripper_gap(self, arm: str) -> float:
        """Measured finger gap (m)."""
        return self._index(arm).gripper_gap(self.env.data)

    def hold(self, seconds: float) -> MoveResult:
        """Keep every servo target and let the physics run for ``seconds``."""
        if not (math.isfinite(seconds) and seconds >= 0):
            raise ValueError(f"hold needs a duration >= 0 s, got {seconds}")
        start_time = self.env.data.time
        for _ in range(math.ceil(seconds / self.control_dt - 1e-9)):
            self.env.step(self.substeps)
        return MoveResult(True, None, self.env.data.time - start_time)
