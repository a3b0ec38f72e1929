"""The servo loop under the motion layer: mink IK sets joint targets, MuJoCo moves the arms.

Every control tick (``control_dt``, 20 ms by default) the joint-position servos get a new
reference, ``tau = kp (q_ref - q) - kv qdot`` (clipped to the joint's torque limit; gravity of
the links is compensated by ``gravcomp``), and the environment steps the physics for
``control_dt / timestep`` steps. The reference comes from the IK, which runs every
``ik_period`` ticks (2 by default: 25 Hz): each IK step advances the reference configuration one
speed-limited step toward the TCP target of the path *at the end of its period*, and the ticks
in between hand the servos the straight line from the previous IK solution to the new one,
``q_ref = q_from + (i / ik_period) (q_to - q_from)`` at the i-th tick. The servo target thus
still moves every tick (the same reference, within the curvature of the joint path over 40 ms,
as an IK step every tick), while the QP, the costliest part of the control, runs half as often.
The IK never reads the measured joints during a move: between commands the servo targets in
``data.ctrl`` *are* the reference, so a payload that makes the arm sag a little does not
accumulate into the next move.

Velocity feed-forward. A position servo ``kp (u - q) - kv qdot`` that is handed ``u = q_ref``
trails a moving reference by ``(kv / kp) qdot`` (60 ms on the big joints: 15 mm of TCP at
0.25 m/s). While the reference moves with velocity ``qdot_ref`` we hand it
``u = q_ref + (kv / kp) qdot_ref``, which makes the servo ``kp (q_ref - q) + kv (qdot_ref - qdot)``:
a PD on both position and velocity error. A command ends with ``qdot_ref = 0``, ``u = q_ref``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, Protocol

import mink
import mujoco
import numpy as np

from teabot import robot
from teabot.robot.motion.collisions import CollisionMonitor
from teabot.robot.motion.ik import DualArmIK
from teabot.robot.motion.path import PEAK_TO_MEAN_RATE, CartesianPath, as_rotation, min_jerk, min_jerk_rate

REASONS: tuple[str, ...] = ("unreachable", "timeout", "collision")


class SteppableEnv(Protocol):
    """What the motion layer needs of an environment (``teabot.TeaEnv`` is one)."""

    model: mujoco.MjModel
    data: mujoco.MjData

    def step(self, n: int = 1) -> None: ...


@dataclass(frozen=True)
class MoveResult:
    """Outcome of one motion command.

    Attributes:
        ok: the motion reached its goal.
        reason: ``None`` when ok, else one of :data:`REASONS`.
        sim_time: simulated seconds the command took.
        contact: for a ``"collision"``, the contact that stopped the arm
            (``"<geom> touches <geom>"``); else ``None``.
    """

    ok: bool
    reason: str | None
    sim_time: float
    contact: str | None = None


Target = tuple[np.ndarray, np.ndarray | None]  # (position (3,), orientation quaternion / matrix or None)


def check_positive(**values: float | None) -> None:
    """Raise ValueError naming the first given (not None) value that is not a positive number."""
    for name, value in values.items():
        if value is not None and not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a positive number, got {value}")


def _rotation_angle(a: np.ndarray, b: np.ndarray) -> float:
    """Angle (rad) of the rotation between two 3x3 rotation matrices."""
    cos = (np.trace(a.T @ b) - 1.0) / 2.0
    return math.acos(min(1.0, max(-1.0, cos)))


class ServoLoop:
    """The reference configuration of both arms and the control loops that move it (see the
    module docstring); :class:`teabot.robot.motion.arm_motion.ArmMotion` puts its motion
    commands on top. The arguments are :class:`ArmMotion`'s."""

    def __init__(
        self,
        env: SteppableEnv,
        *,
        control_dt: float = 0.02,
        ik_period: int = 2,
        speed_scale: float = 0.5,
        table_height: float = 0.0,
        max_speed: float = 0.25,
        max_angular_speed: float = 1.5,
        obstacles: tuple = (),
        obstacle_margin: float = 0.015,
        held: tuple = (),
        held_margin: float = 0.01,
    ) -> None:
        model = env.model
        substeps = control_dt / model.opt.timestep
        if substeps < 1 or abs(substeps - round(substeps)) > 1e-6:
            raise ValueError(f"control_dt={control_dt} is not a multiple of the time step {model.opt.timestep}")
        if not (isinstance(ik_period, int) and ik_period >= 1):
            raise ValueError(f"ik_period must be a whole number of control ticks >= 1, got {ik_period!r}")
        self.env = env
        self.control_dt = control_dt
        self.ik_period = ik_period
        self.substeps = round(substeps)
        self.speed_scale = speed_scale
        self.max_speed = max_speed
        self.max_angular_speed = max_angular_speed
        self.arms = {arm: robot.ArmIndex.from_model(model, arm) for arm in robot.ARMS}
        # The goal of each arm's latest Cartesian move (a new object per move; the recorder's waypoints).
        self.goals: dict[str, mink.SE3] = {}

        # yumi_body is welded to the world: its pose follows from kinematics alone.
        scratch = mujoco.MjData(model)
        mujoco.mj_kinematics(model, scratch)
        base = model.body("yumi_body").id
        self.ik = DualArmIK(
            scratch.xpos[base].copy(),
            scratch.xquat[base].copy(),
            control_dt=ik_period * control_dt,
            speed_scale=speed_scale,
            table_height=table_height,
            obstacles=obstacles,
            obstacle_margin=obstacle_margin,
            held=held,
            held_margin=held_margin,
        )
        # The scene bodies the IK's obstacles follow, and those to leave out (being handled).
        self._obstacle_bodies = {body: model.body(body).id for body in self.ik.obstacles}
        self.ignored_obstacles: frozenset[str] = frozenset()
        # What each hand holds, {arm: (prop, T_tcp_obj)}: its stand-in moves with the hand in the IK.
        self.held_objects: dict[str, tuple[str, mink.SE3]] = {}
        self._ctrl_ids = np.concatenate([self.arms[arm].actuators for arm in robot.ARMS])
        self._ik_ids = np.concatenate([self.ik.qpos_index[arm] for arm in robot.ARMS])
        self._ik_dofs = np.concatenate([self.ik.dof_index[arm] for arm in robot.ARMS])
        self._ik_q = np.empty(len(self._ik_ids))
        # The IK step in flight: the reference moves from _segment[0] to _segment[1] (IK qpos order).
        self._segment = np.empty((2, len(self._ik_ids)))
        self._reference_velocity = np.zeros(len(self._ik_ids))  # qdot_ref of the servo targets
        n = robot.N_ARM_JOINTS
        self._arm_slots = {arm: slice(i * n, (i + 1) * n) for i, arm in enumerate(robot.ARMS)}  # in the 14-vectors
        # kv / kp of each arm servo (position actuator: gain kp, bias (0, -kp, -kv)).
        self._lead = -model.actuator_biasprm[self._ctrl_ids, 2] / model.actuator_gainprm[self._ctrl_ids, 0]
        self.collisions = CollisionMonitor(model)
        self._led = np.empty(len(self._ctrl_ids))  # scratch: the reference plus the lead
        self.resume()

    def resume(self) -> None:
        """Start from the servo targets now in ``data.ctrl`` (at rest), e.g. after the
        environment was reset or the arms were commanded by something else."""
        self._adopt_measured_if_unset()
        self._reference = self.env.data.ctrl[self._ctrl_ids]  # the servo targets without the lead (a copy)
        self._reference_velocity[:] = 0.0
        self.held_objects = {}

    # --- public API -------------------------------------------------------------------

    # --- the control loops ------------------------------------------------------------

    def _move_joints(self, targets: Mapping[str, np.ndarray], speed_scale: float | None, tolerance: float,
                     timeout: float | None) -> MoveResult:
        check_positive(speed_scale=speed_scale, tolerance=tolerance, timeout=timeout)
        goals = {}
        for arm, q in targets.items():
            index, q = self._index(arm), np.asarray(q, dtype=float)
            if q.shape != (robot.N_ARM_JOINTS,) or np.any(q < index.lower) or np.any(q > index.upper):
                raise ValueError(f"joint target for arm {arm!r} must be 7 angles within the joint limits, got {q}")
            goals[arm] = q
        self._sync_reference()
        starts = {arm: self.ik.joint_positions(arm) for arm in goals}
        scale = self.speed_scale if speed_scale is None else speed_scale
        largest_step = max(float(np.max(np.abs(goals[arm] - starts[arm]) / robot.JOINT_SPEED)) for arm in goals)
        duration = max(PEAK_TO_MEAN_RATE * largest_step / scale, 2 * self.control_dt)
        limit = duration + 2.0 if timeout is None else timeout
        data = self.env.data
        start_time = data.time
        velocity = self._reference_velocity
        baseline = self.collisions.contacts(data)  # contacts the move starts in may persist
        for tick in range(1, math.ceil(limit / self.control_dt) + 1):
            tau = tick * self.control_dt / duration
            s, rate = min_jerk(tau), min_jerk_rate(tau) / duration
            self.ik.set_joint_positions({arm: starts[arm] + s * (goals[arm] - starts[arm]) for arm in goals})
            velocity[:] = 0.0
            for arm in goals:
                velocity[self._arm_slots[arm]] = rate * (goals[arm] - starts[arm])
            self._command_and_step()
            collision = self.collisions.new_collision(data, baseline, data.time - start_time)
            if collision is not None:
                return self._collided(collision, start_time)
            if s >= 1.0 and all(
                np.max(np.abs(data.qpos[self.arms[arm].qpos] - goals[arm])) <= tolerance for arm in goals
            ):
                return self._end(True, None, start_time)
        return self._end(False, "timeout", start_time)

    def _follow(self, paths: Mapping[str, CartesianPath], goals: Mapping[str, mink.SE3], tolerance: float,
                angle_tolerance: float, timeout: float) -> MoveResult:
        data = self.env.data
        start_time = data.time
        path_ticks = math.ceil(next(iter(paths.values())).duration / self.control_dt)
        goal_positions = {arm: goal.translation() for arm, goal in goals.items()}
        goal_rotations = {arm: goal.rotation().as_matrix() for arm, goal in goals.items()}
        baseline = self.collisions.contacts(data)  # contacts the move starts in may persist
        for tick in range(1, max(math.ceil(timeout / self.control_dt), 1) + 1):
            phase = (tick - 1) % self.ik_period  # 0: this tick starts an IK step
            if phase == 0:
                if tick <= path_ticks:
                    lands = (tick - 1 + self.ik_period) * self.control_dt  # where this IK step ends
                    for arm, path in paths.items():
                        self.ik.set_target(arm, path.pose_at(lands))
                    self._advance_ik()
                elif not all(self.ik.within(arm, 0.1 * tolerance, 0.1 * angle_tolerance) for arm in goals):
                    # The reference still closes in on the goal; once there it stays.
                    self._advance_ik()
                else:
                    self._hold_ik()
            self._write_interpolated((phase + 1) / self.ik_period)
            self.env.step(self.substeps)
            collision = self.collisions.new_collision(data, baseline, data.time - start_time)
            if collision is not None:
                return self._collided(collision, start_time)
            if tick >= path_ticks and all(
                self._measured_within(arm, goal_positions[arm], goal_rotations[arm], tolerance, angle_tolerance)
                for arm in goals
            ):
                return self._end(True, None, start_time)
        ik_arrived = all(self.ik.within(arm, tolerance, angle_tolerance) for arm in goals)
        path_done = tick >= path_ticks
        return self._end(False, "unreachable" if path_done and not ik_arrived else "timeout", start_time)

    def _collided(self, pair: tuple[int, int], start_time: float) -> MoveResult:
        """Stop where the arms are: a new contact (or a deeper one) stopped the move."""
        self._stop_here()
        return MoveResult(False, "collision", self.env.data.time - start_time, self.collisions.describe(pair))

    def _end(self, ok: bool, reason: str | None, start_time: float) -> MoveResult:
        """Finish a command: the reference comes to rest where it is, the servo targets are the
        reference (the IK, which may be ahead within its step, is synced from them next time)."""
        self._reference_velocity[:] = 0.0
        self.env.data.ctrl[self._ctrl_ids] = self._reference
        return MoveResult(ok, reason, self.env.data.time - start_time)

    def _advance_ik(self) -> None:
        """One IK step of ``ik_period`` ticks: the reference's next segment and its velocity."""
        np.take(self.ik.configuration.data.qpos, self._ik_ids, out=self._segment[0])
        np.take(self.ik.step(), self._ik_dofs, out=self._reference_velocity)
        np.take(self.ik.configuration.data.qpos, self._ik_ids, out=self._segment[1])

    def _hold_ik(self) -> None:
        """No IK step: the reference rests at the IK configuration."""
        np.take(self.ik.configuration.data.qpos, self._ik_ids, out=self._segment[0])
        self._segment[1] = self._segment[0]
        self._reference_velocity[:] = 0.0

    def _write_interpolated(self, fraction: float) -> None:
        """Servo targets := the point ``fraction`` of the way along the IK segment, plus the lead."""
        start, end = self._segment
        np.subtract(end, start, out=self._ik_q)
        self._ik_q *= fraction
        self._ik_q += start
        self._send(self._ik_q)

    def _command_and_step(self) -> None:
        self._write_reference()
        self.env.step(self.substeps)

    def _measured_within(self, arm: str, position: np.ndarray, rotation: np.ndarray, tolerance: float,
                         angle_tolerance: float) -> bool:
        data = self.env.data
        site = self.arms[arm].tcp_site
        if np.linalg.norm(data.site_xpos[site] - position) > tolerance:
            return False
        return _rotation_angle(data.site_xmat[site].reshape(3, 3), rotation) <= angle_tolerance

    # --- the reference configuration --------------------------------------------------

    def _goal_pose(self, arm: str, position: np.ndarray, orientation: np.ndarray | None) -> mink.SE3:
        self._index(arm)
        position = np.asarray(position, dtype=float)
        if position.shape != (3,) or not np.all(np.isfinite(position)):
            raise ValueError(f"TCP position must be 3 finite numbers, got {position}")
        rotation = self.ik.tcp_pose(arm).rotation() if orientation is None else as_rotation(orientation)
        return mink.SE3.from_rotation_and_translation(rotation, position)

    def _place_obstacles(self) -> None:
        """The IK's obstacles where their props are now (those being handled parked), and the
        held objects' stand-ins in the hands that hold them."""
        self.ik.place_held(self.held_objects)
        if not self._obstacle_bodies:
            self.ik.configuration.update()
            return
        data = self.env.data
        self.ik.place_obstacles({
            body: (data.xpos[i], data.xquat[i])
            for body, i in self._obstacle_bodies.items()
            if body not in self.ignored_obstacles
        })

    def _solvable(self, goals: Mapping[str, mink.SE3], tolerance: float, angle_tolerance: float) -> bool:
        """IK-only check from the current reference; the reference is left unchanged."""
        start = self.ik.configuration.q
        held = {arm: self.ik.frame_tasks[arm].transform_target_to_world for arm in robot.ARMS}
        for arm, goal in goals.items():
            self.ik.set_target(arm, goal)
        ok = self.ik.converge(tuple(goals), 0.5 * tolerance, 0.5 * angle_tolerance, max_iterations=150)
        self.ik.configuration.update(start)
        for arm, target in held.items():
            self.ik.set_target(arm, target)
        return ok

    def _sync_reference(self, measured: bool = False) -> None:
        """Load the IK configuration from the servo targets (they are the reference) or, with
        ``measured``, from the measured joints."""
        data = self.env.data
        q = self.ik.configuration.q
        for arm, index in self.arms.items():
            q[self.ik.qpos_index[arm]] = data.qpos[index.qpos] if measured else data.ctrl[index.actuators]
        self.ik.configuration.update(q)

    def _stop_here(self) -> None:
        """Servo targets := measured joints, at rest: the arms stop where they are."""
        self._sync_reference(measured=True)
        self._reference_velocity[:] = 0.0
        self._write_reference()

    def _write_reference(self) -> None:
        """Servo targets := the IK configuration plus the velocity lead (both arms)."""
        np.take(self.ik.configuration.data.qpos, self._ik_ids, out=self._ik_q)
        self._send(self._ik_q)

    def _send(self, reference: np.ndarray) -> None:
        """Servo targets := ``reference`` (kept as :attr:`_reference`) plus the velocity lead."""
        self._reference[:] = reference
        np.multiply(self._lead, self._reference_velocity, out=self._led)
        self._led += reference
        self.env.data.ctrl[self._ctrl_ids] = self._led

    def _index(self, arm: str) -> robot.ArmIndex:
        if arm not in self.arms:
            raise ValueError(f"unknown arm {arm!r}; expected one of {robot.ARMS}")
        return self.arms[arm]

    def _adopt_measured_if_unset(self) -> None:
        """If the servo targets do not describe the arms (e.g. ctrl left at zero after a
        reset), command the measured joints so that the first move starts where the arms are."""
        data = self.env.data
        for index in self.arms.values():
            if np.max(np.abs(data.ctrl[index.actuators] - data.qpos[index.qpos])) > 0.05:
                data.ctrl[index.actuators] = data.qpos[index.qpos]
