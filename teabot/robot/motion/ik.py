"""Differential inverse kinematics for both YuMi arms with mink.

The IK runs on a *robot-only* copy of ``assets/yumi.xml``, placed where the robot stands in
the scene, plus a plane for the table top. The scene's props (free joints) and particles
never enter the IK: a scene-sized configuration would make every forward-kinematics call pay
for a hundred particle bodies, and freezing their 6-DoF coordinates would add constraint
rows to every QP. Joints are mapped between the two models by name, so the configuration
here is exactly the 14 arm joints. The fingers are rigid in this copy (their joints, tendon,
equality and actuators are removed): the IK moves arms, the gripper actuator moves fingers.

Each IK step (every ``ik_period`` control ticks of :class:`teabot.robot.motion.ArmMotion`) solves one QP
over the joint displacement ``dq`` (daqp, given the problem in the compact form of
:mod:`teabot.robot.motion.qp`)::

    min  sum_i || W_i (J_i dq - e_i) ||^2 + damping ||dq||^2
    s.t. q_min <= q + dq <= q_max                 (ConfigurationLimit, gain 0.95)
         |dq_j| <= v_max_j * dt                   (VelocityLimit, fact-sheet speeds scaled)
         n . (J_b - J_a) dq <= k (d - d_min)       (CollisionAvoidanceLimit per geom pair)

with one ``FrameTask`` per TCP site and a low-weight ``PostureTask`` that resolves each arm's
redundancy (7 joints, 6-D task) toward the "work" pose.

mink's collision bound is written as a velocity, ``gain * (d - d_min) / dt``, but enters the QP as
a bound on the displacement ``dq``; we pass ``gain = k * dt`` so that one step closes at most a
fraction ``k`` of the remaining gap, independent of the control rate. Clearances: 2 cm between the
arms (links 2..7 and grippers), 5 mm from links 3..7 and the gripper to the body and the table top,
and 5 mm from the flange and gripper to the same arm's links 1..4 (self-collision).

A held container is in these rows too: each gripper carries, per container it may hold, a body
``ik_held_<arm>_<prop>`` with the container's convex stand-in, fixed in the gripper's frame at
``T_gripper_obj = T_gripper_tcp T_tcp_obj`` (the grasp offset) while it is held and parked 50 m
away otherwise (beyond every detection distance: no rows). Being part of the arm's kinematic
tree, its collision Jacobian is the arm's, so the QP moves the arm to keep the container
``held_margin`` from the props' stand-ins, the other arm and the robot's body.
"""

from __future__ import annotations

import copy
from functools import lru_cache
from typing import Mapping

import mink
import mujoco
import numpy as np

from teabot import robot
from teabot.robot.motion.qp import CompactIK

_DAMPING = 1e-4  # Levenberg-Marquardt damping of the QP (rad^-2 weight on dq)
_TABLE_PLANE = "ik_table_top"
_SEARCH_STEP = 0.08  # rad: the largest joint step of one offline IK iteration
_GAP_CLOSED_PER_STEP = 0.5  # fraction k of the gap beyond the clearance one IK step may close
_BODY_GEOMS = ("yumi_foot", "yumi_torso", "yumi_head")
# m the grippers keep from the props' stand-ins (obstacles) they are not handling: they work
# among the props, and the stand-ins already enclose the props with a few mm to spare.
GRIPPER_MARGIN = 0.002


def _arm_geoms(arm: str, first_link: int) -> list[str]:
    """Collision geoms of one arm from ``yumi_link_<first_link>`` out to the fingers."""
    links = [f"yumi_link_{i}_{arm}" for i in range(first_link, 8)]
    return [*links, robot.gripper_body_name(arm), f"gripper_{arm}_finger", f"gripper_{arm}_finger_m"]


# An obstacle of the IK: (the scene body it follows, geom type "capsule", "cylinder" or "box",
# MuJoCo size, position in that body's frame[, whether the arms avoid it too (default) or
# only held objects[, its orientation in that frame, w x y z (default: none)]]). Each becomes
# a mocap body ik_obstacle_<body>.
_Shape = tuple[str, str, tuple[float, ...], tuple[float, float, float]]
ObstacleSpec = (_Shape | tuple[str, str, tuple[float, ...], tuple[float, float, float], bool]
                | tuple[str, str, tuple[float, ...], tuple[float, float, float], bool, tuple[float, float, float, float]])
# A held object's stand-in: (the prop, geom type, MuJoCo size, position and orientation (w x y z)
# in the prop's frame); a prop may have several (one body carries them).
HeldSpec = tuple[str, str, tuple[float, ...], tuple[float, float, float], tuple[float, float, float, float]]
_OBSTACLE_PREFIX = "ik_obstacle_"
_PARKED = np.array([0.0, 0.0, -10.0])  # where an ignored obstacle waits, far below the table
_HELD_PARKED = np.array([0.0, 0.0, 50.0])  # where a held stand-in waits, in its gripper's frame


def obstacle_name(body: str) -> str:
    return _OBSTACLE_PREFIX + body


def held_name(arm: str, prop: str) -> str:
    return f"ik_held_{arm}_{prop}"


def _normalized(obstacles: tuple[ObstacleSpec, ...]) -> tuple[tuple, ...]:
    """Obstacle specs as hashable 6-tuples of floats (left out: the arms avoid it, not turned)."""
    return tuple((o[0], o[1], tuple(map(float, o[2])), tuple(map(float, o[3])), bool(o[4]) if len(o) > 4 else True,
                  tuple(map(float, o[5])) if len(o) > 5 else (1.0, 0.0, 0.0, 0.0)) for o in obstacles)


def build_ik_model(base_pos: np.ndarray, base_quat: np.ndarray, table_height: float = 0.0,
                   obstacles: tuple[ObstacleSpec, ...] = (), held: tuple[HeldSpec, ...] = ()) -> mujoco.MjModel:
    """The robot alone at the given base pose (world frame), fingers rigid, plus a table plane,
    per obstacle a mocap body carrying its geom (placed by :meth:`DualArmIK.place_obstacles`)
    and per arm and held stand-in a parked body in the gripper (:meth:`DualArmIK.place_held`).

    Args:
        base_pos: (3,) world position of ``yumi_body``.
        base_quat: (4,) world orientation of ``yumi_body`` (w, x, y, z).
        table_height: world z of the table top.
        obstacles: stand-ins for props the arm links keep a margin from.
        held: stand-ins for the containers a hand may hold.
    """
    spec = mujoco.MjSpec.from_file(str(robot.YUMI_XML))
    for element in [*spec.actuators, *spec.tendons, *spec.equalities, *spec.keys]:
        spec.delete(element)
    for arm in robot.ARMS:
        for name in robot.finger_joint_names(arm):
            spec.delete(spec.joint(name))
    body = spec.body("yumi_body")
    body.pos = np.asarray(base_pos, dtype=float)
    body.quat = np.asarray(base_quat, dtype=float)
    spec.worldbody.add_geom(
        name=_TABLE_PLANE, type=mujoco.mjtGeom.mjGEOM_PLANE, size=[0, 0, 1], pos=[0, 0, table_height]
    )
    shapes = {"capsule": mujoco.mjtGeom.mjGEOM_CAPSULE, "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
              "box": mujoco.mjtGeom.mjGEOM_BOX}
    for body_name, shape, size, pos, _arms, quat in _normalized(obstacles):
        holder = spec.worldbody.add_body(name=obstacle_name(body_name), mocap=True, pos=_PARKED)
        holder.add_geom(name=obstacle_name(body_name), type=shapes[shape], size=[*size, 0][:3], pos=list(pos),
                        quat=list(quat))
    for arm in robot.ARMS:
        gripper = spec.body(robot.gripper_body_name(arm))
        for i, (prop, shape, size, pos, quat) in enumerate(held):
            if spec.body(held_name(arm, prop)) is None:
                gripper.add_body(name=held_name(arm, prop), pos=_HELD_PARKED)
            spec.body(held_name(arm, prop)).add_geom(name=f"{held_name(arm, prop)}_{i}", type=shapes[shape],
                                                     size=[*size, 0][:3], pos=list(pos), quat=list(quat))
    return spec.compile()


@lru_cache(maxsize=8)
def _shared_ik_model(base_pos: tuple[float, ...], base_quat: tuple[float, ...], table_height: float,
                     obstacles: tuple[ObstacleSpec, ...] = (), held: tuple[HeldSpec, ...] = ()) -> mujoco.MjModel:
    """:func:`build_ik_model`, compiled once per robot placement (each :class:`DualArmIK`
    works on its own copy: :meth:`DualArmIK.place_held` writes ``body_pos``)."""
    return build_ik_model(np.array(base_pos), np.array(base_quat), table_height, obstacles, held)


class DualArmIK:
    """mink IK over both arms (one configuration, a FrameTask per TCP, a PostureTask).

    Args:
        base_pos, base_quat: world pose of ``yumi_body`` in the scene.
        control_dt: the period (s) one :meth:`step` integrates over (``ArmMotion`` passes its
            IK period, ``ik_period * control_dt``).
        speed_scale: fraction of the fact-sheet joint speeds the IK may use (smoothness).
        table_height: world z of the table top.
        obstacles: stand-ins for props (:data:`ObstacleSpec`) that arm links 3..7 keep
            ``obstacle_margin`` from, and the grippers a third of it (a prop being handled is left out: its
            stand-in is parked, see :meth:`place_obstacles`); an obstacle whose fifth entry is
            False only held objects avoid.
        held: stand-ins (:data:`HeldSpec`) of the containers a hand may hold; the one held
            (:meth:`place_held`) keeps ``held_margin`` from the obstacles, the other arm and the body.
    """

    def __init__(
        self,
        base_pos: np.ndarray,
        base_quat: np.ndarray,
        *,
        control_dt: float = 0.02,
        speed_scale: float = 0.5,
        table_height: float = 0.0,
        obstacles: tuple[ObstacleSpec, ...] = (),
        obstacle_margin: float = 0.015,
        held: tuple[HeldSpec, ...] = (),
        held_margin: float = 0.01,
    ) -> None:
        obstacles = _normalized(obstacles)
        held = tuple((p, shape, tuple(map(float, size)), tuple(map(float, pos)), tuple(map(float, quat)))
                     for p, shape, size, pos, quat in held)
        self.model = copy.copy(_shared_ik_model(
            tuple(map(float, base_pos)), tuple(map(float, base_quat)), float(table_height), obstacles, held
        ))
        self.obstacles = tuple(body for body, *_ in obstacles)
        self.held_props = tuple(dict.fromkeys(prop for prop, *_ in held))
        self._held_bodies = {(arm, prop): self.model.body(held_name(arm, prop)).id for arm in robot.ARMS
                             for prop in self.held_props}
        tcp = {arm: self.model.site(robot.tcp_site_name(arm)) for arm in robot.ARMS}
        # T_gripper_tcp: the TCP site sits in the gripper's base body.
        self._gripper_tcp = {arm: mink.SE3.from_rotation_and_translation(mink.SO3(site.quat.copy()), site.pos.copy())
                             for arm, site in tcp.items()}
        if any(self.model.site_bodyid[tcp[arm].id] != self.model.body(robot.gripper_body_name(arm)).id
               for arm in robot.ARMS):
            raise ValueError("the TCP sites must sit in the gripper bodies that carry the held stand-ins")
        self._mocap = {body: int(self.model.body_mocapid[self.model.body(obstacle_name(body)).id]) for body in self.obstacles}
        self.configuration = mink.Configuration(self.model)
        self.control_dt = control_dt
        self.qpos_index = {
            arm: np.array([self.model.joint(j).qposadr[0] for j in robot.arm_joint_names(arm)]) for arm in robot.ARMS
        }
        self.dof_index = {
            arm: np.array([self.model.joint(j).dofadr[0] for j in robot.arm_joint_names(arm)]) for arm in robot.ARMS
        }
        self.frame_tasks = {
            arm: mink.FrameTask(
                robot.tcp_site_name(arm), "site", position_cost=1.0, orientation_cost=0.3, lm_damping=1e-3
            )
            for arm in robot.ARMS
        }
        self.posture_task = mink.PostureTask(self.model, cost=1e-3)
        self.posture_task.set_target(self.pack({arm: robot.pose("work", arm) for arm in robot.ARMS}))
        self.tasks = [*self.frame_tasks.values(), self.posture_task]

        speeds = {
            name: speed_scale * speed
            for arm in robot.ARMS
            for name, speed in zip(robot.arm_joint_names(arm), robot.JOINT_SPEED)
        }
        # (geom pairs, clearance, detection distance) in m. The fingertips must come down to 5 mm
        # above the table top (a sugar cube's grasp puts them 10 mm above it), not through it.
        surroundings = [(_arm_geoms(arm, 3), [*_BODY_GEOMS, _TABLE_PLANE]) for arm in robot.ARMS]
        # Self-collision: the hand folding back onto its own forearm or upper arm.
        own_arm = [(_arm_geoms(arm, 7), [f"yumi_link_{i}_{arm}" for i in (1, 2, 3, 4)]) for arm in robot.ARMS]
        avoidance = [
            ([(_arm_geoms("l", 2), _arm_geoms("r", 2))], 0.02, 0.06),
            ([*surroundings, *own_arm], 0.005, 0.04),
        ]
        if obstacles:
            # The grippers too, at GRIPPER_MARGIN (they work among the props): a prop
            # being handled has its stand-in parked (place_obstacles).
            links = [f"yumi_link_{i}_{arm}" for arm in robot.ARMS for i in range(3, 8)]
            grippers = [geom for arm in robot.ARMS for geom in _arm_geoms(arm, 8)]
            props = [obstacle_name(body) for body, _shape, _size, _pos, arms, _quat in obstacles if arms]
            if props:
                avoidance.append(([(links, props)], obstacle_margin, obstacle_margin + 0.04))
                avoidance.append(([(grippers, props)], GRIPPER_MARGIN, GRIPPER_MARGIN + 0.04))
        if held:
            # Not the table (a container is set down on it) nor the own arm (it hangs below the hand).
            everything = [obstacle_name(body) for body in self.obstacles]
            rows = [([f"{held_name(arm, prop)}_{i}" for i, (prop, *_) in enumerate(held)],
                     [*everything, *_arm_geoms("r" if arm == "l" else "l", 2), *_BODY_GEOMS]) for arm in robot.ARMS]
            avoidance.append((rows, held_margin, held_margin + 0.04))
        collision_limits = [
            mink.CollisionAvoidanceLimit(
                self.model,
                pairs,
                gain=_GAP_CLOSED_PER_STEP * control_dt,
                minimum_distance_from_collisions=clearance,
                collision_detection_distance=detection,
            )
            for pairs, clearance, detection in avoidance
        ]
        joint_limits = mink.ConfigurationLimit(self.model)
        self.qp = CompactIK(
            self.configuration, [joint_limits, mink.VelocityLimit(self.model, speeds)], collision_limits, _DAMPING
        )
        # Offline convergence takes larger steps, but at most _SEARCH_STEP rad per joint and
        # iteration: a link then moves less than the collision detection distance per step,
        # so it cannot tunnel through the other arm.
        search_speeds = {name: _SEARCH_STEP / control_dt for name in speeds}
        self.search_qp = CompactIK(
            self.configuration,
            [joint_limits, mink.VelocityLimit(self.model, search_speeds)],
            collision_limits,
            _DAMPING,
        )

    def place_obstacles(self, poses: Mapping[str, tuple[np.ndarray, np.ndarray] | None]) -> None:
        """Put each obstacle at its scene body's pose ``(position, quaternion w x y z)``;
        ``None`` or a missing body parks it out of reach (a prop being handled)."""
        data = self.configuration.data
        for body, mocap in self._mocap.items():
            pose = poses.get(body)
            if pose is None:
                data.mocap_pos[mocap] = _PARKED
                data.mocap_quat[mocap] = (1.0, 0.0, 0.0, 0.0)
            else:
                data.mocap_pos[mocap], data.mocap_quat[mocap] = pose
        self.configuration.update()

    def place_held(self, held: Mapping[str, tuple[str, mink.SE3]]) -> None:
        """Fix each arm's held stand-in ``{arm: (prop, T_tcp_obj)}`` in its gripper at
        ``T_gripper_tcp T_tcp_obj``; every other held stand-in is parked. Call
        :meth:`place_obstacles` after it (it updates the kinematics)."""
        for (arm, prop), body in self._held_bodies.items():
            holding = held.get(arm)
            if holding is not None and holding[0] == prop:
                pose = self._gripper_tcp[arm] @ holding[1]
                self.model.body_pos[body] = pose.translation()
                self.model.body_quat[body] = pose.rotation().wxyz
            else:
                self.model.body_pos[body] = _HELD_PARKED
                self.model.body_quat[body] = (1.0, 0.0, 0.0, 0.0)

    # --- joint vector <-> per-arm angles -------------------------------------------------

    def pack(self, arm_angles: Mapping[str, np.ndarray]) -> np.ndarray:
        """A configuration vector from per-arm angles (missing arms: current values)."""
        q = self.configuration.q
        for arm, angles in arm_angles.items():
            q[self.qpos_index[arm]] = angles
        return q

    def joint_positions(self, arm: str) -> np.ndarray:
        return self.configuration.data.qpos[self.qpos_index[arm]].copy()

    def set_joint_positions(self, arm_angles: Mapping[str, np.ndarray]) -> None:
        self.configuration.update(self.pack(arm_angles))

    # --- tasks ------------------------------------------------------------------------

    def tcp_pose(self, arm: str) -> mink.SE3:
        """World pose of the arm's TCP in the IK configuration."""
        return self.configuration.get_transform_frame_to_world(robot.tcp_site_name(arm), "site")

    def set_target(self, arm: str, target: mink.SE3) -> None:
        self.frame_tasks[arm].set_target(target)

    def hold_targets(self) -> None:
        """Make each TCP's target its current pose (an arm without a goal holds still)."""
        for arm in robot.ARMS:
            self.frame_tasks[arm].set_target_from_configuration(self.configuration)

    def tcp_error(self, arm: str) -> tuple[float, float]:
        """(position error in m, orientation error in rad) of the arm's TCP to its target."""
        error = self.frame_tasks[arm].compute_error(self.configuration)
        return float(np.linalg.norm(error[:3])), float(np.linalg.norm(error[3:]))

    # --- solving ----------------------------------------------------------------------

    def step(self) -> np.ndarray:
        """One speed-limited IK step of ``control_dt``: solve the QP, integrate, and return the
        joint velocity (nv,) of the step."""
        velocity = self.qp.solve(self.configuration, self.tasks, self.control_dt)
        self.configuration.integrate_inplace(velocity, self.control_dt)
        return velocity

    def converge(self, arms: tuple[str, ...], tolerance: float, angle_tolerance: float, max_iterations: int) -> bool:
        """Iterate the IK, in joint steps of up to ``_SEARCH_STEP`` rad, until every listed TCP is
        within tolerance of its target (True) or the iterations run out (False). Joint limits
        and collision avoidance apply. Changes the configuration."""
        for _ in range(max_iterations):
            if all(self.within(arm, tolerance, angle_tolerance) for arm in arms):
                return True
            velocity = self.search_qp.solve(self.configuration, self.tasks, self.control_dt)
            self.configuration.integrate_inplace(velocity, self.control_dt)
        return all(self.within(arm, tolerance, angle_tolerance) for arm in arms)

    def within(self, arm: str, tolerance: float, angle_tolerance: float) -> bool:
        """Whether the arm's TCP in the IK configuration is within tolerance of its target."""
        position_error, angle_error = self.tcp_error(arm)
        return position_error <= tolerance and angle_error <= angle_tolerance
