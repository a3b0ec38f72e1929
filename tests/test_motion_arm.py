"""The motion layer under physics, on a bare bench: the YuMi on a table with one 0.4 kg box.

The bench stands in for the tea scene so that these tests isolate the robot and the
controller; tests/test_motion_scene.py runs the same layer in ``TeaEnv``.
"""

from __future__ import annotations

import warnings

import mink
import mujoco
import numpy as np
import pytest

from teabot import robot
from teabot.robot.motion import ArmMotion, DualArmIK

DOWN_RIGHT = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # TCP z down, fingers along y
BOX_HALF = (0.02, 0.02, 0.03)


class Bench:
    """YuMi (attached from assets/yumi.xml) on a table top at z = 0, a free 0.4 kg box on it.

    ``step`` checks the contacts after every physics step and counts arm-arm contacts.
    """

    def __init__(self, box_xy: tuple[float, float] = (0.40, -0.22)) -> None:
        spec = mujoco.MjSpec()
        spec.option.timestep = 0.002
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        spec.option.impratio = 10
        spec.worldbody.add_geom(
            name="table", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.45, 0.8, 0.02], pos=[0.35, 0, -0.02]
        )
        box = spec.worldbody.add_body(name="payload", pos=[*box_xy, BOX_HALF[2]])
        box.add_freejoint()
        box.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=list(BOX_HALF), mass=0.4)
        spec.worldbody.add_frame().attach_body(mujoco.MjSpec.from_file(str(robot.YUMI_XML)).body("yumi_body"), "", "")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # MuJoCo's note on attaching with an empty prefix
            self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        mujoco.mj_resetDataKeyframe(self.model, self.data, self.model.key("work").id)
        self.data.qpos[:7] = [*box_xy, BOX_HALF[2], 1, 0, 0, 0]  # the key predates the box's free joint
        mujoco.mj_forward(self.model, self.data)
        shoulders = {self.model.body(f"yumi_link_1_{arm}").id: arm for arm in robot.ARMS}
        self._arm_of_body = [""] * self.model.nbody  # "l" / "r" for the bodies of each arm
        for body in range(self.model.nbody):
            root = body
            while root and root not in shoulders:
                root = self.model.body_parentid[root]
            self._arm_of_body[body] = shoulders.get(root, "")
        self.arm_contacts = 0

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            mujoco.mj_step(self.model, self.data)
            for contact in self.data.contact[: self.data.ncon]:
                arms = {self._arm_of_body[self.model.geom_bodyid[g]] for g in contact.geom}
                self.arm_contacts += arms == {"l", "r"}


def _box_in_hand(bench: Bench, motion: ArmMotion, arm: str) -> np.ndarray:
    """Box position relative to the TCP."""
    return bench.data.body("payload").xpos - motion.tcp_pose(arm)[0]


def test_pick_lift_and_carry_a_payload_within_tolerance() -> None:
    bench = Bench()
    motion = ArmMotion(bench)
    box = bench.data.body("payload").xpos.copy()
    assert motion.set_gripper("r", robot.GRIPPER_MAX_GAP).ok
    assert motion.move_tcp("r", box + [0, 0, 0.12], DOWN_RIGHT).ok
    assert motion.move_tcp("r", box, DOWN_RIGHT, max_speed=0.1).ok
    assert motion.set_gripper("r", 0.0).ok
    assert motion.gripper_gap("r") == pytest.approx(2 * BOX_HALF[0], abs=0.002)  # stalled on the box
    assert motion.move_tcp("r", box + [0, 0, 0.18]).ok
    grip = _box_in_hand(bench, motion, "r")
    target = np.array([0.36, -0.02, 0.26])
    result = motion.move_tcp("r", target, tolerance=0.003)
    assert result.ok, result
    assert np.linalg.norm(motion.tcp_pose("r")[0] - target) <= 0.003
    motion.hold(1.0)
    assert np.linalg.norm(motion.tcp_pose("r")[0] - target) <= 0.003  # holds the payload still
    assert np.linalg.norm(_box_in_hand(bench, motion, "r") - grip) < 0.005  # friction grasp, no weld
    assert bench.data.body("payload").xpos[2] > 0.2
    assert bench.arm_contacts == 0


def test_the_other_arm_holds_its_pose_while_one_moves() -> None:
    bench = Bench()
    motion = ArmMotion(bench)
    left_before = motion.tcp_pose("l")[0]
    assert motion.move_tcp("r", np.array([0.45, -0.10, 0.15])).ok
    assert np.linalg.norm(motion.tcp_pose("l")[0] - left_before) < 0.002


def test_orientation_goal_is_reached() -> None:
    bench = Bench()
    motion = ArmMotion(bench)
    tilt = mink.SO3.from_x_radians(0.6).as_matrix()  # tilt the approach axis, as for a pour
    goal = DOWN_RIGHT @ tilt
    assert motion.move_tcp("r", np.array([0.38, -0.15, 0.22]), goal, angle_tolerance=0.03).ok
    _, quat = motion.tcp_pose("r")
    measured = np.empty(9)
    mujoco.mju_quat2Mat(measured, quat)
    assert np.arccos((np.trace(goal.T @ measured.reshape(3, 3)) - 1) / 2) < 0.03


def test_both_arms_move_toward_the_cup_at_once_without_touching() -> None:
    bench = Bench(box_xy=(0.55, -0.3))
    motion = ArmMotion(bench)
    above_cup = np.array([0.40, 0.0, 0.15])
    result = motion.move_tcps({"l": (above_cup + [0, 0.05, 0], None), "r": (above_cup - [0, 0.05, 0], None)})
    assert result.ok, result
    # Both to the same point: impossible without a collision; the IK refuses, nothing touches.
    result = motion.move_tcps({"l": (above_cup + [0, 0, 0.02], None), "r": (above_cup + [0, 0, 0.02], None)})
    assert not result.ok and result.reason == "unreachable"
    # Crossing over: the left hand to the right of the right hand, the right to the left.
    result = motion.move_tcps({"l": (above_cup - [0, 0.08, 0], None), "r": (above_cup + [0, 0.08, 0], None)})
    assert not result.ok
    assert bench.arm_contacts == 0


def test_unreachable_goals_fail_without_moving() -> None:
    bench = Bench()
    motion = ArmMotion(bench)
    qpos = bench.data.qpos.copy()
    for goal in ([1.2, -0.2, 0.2], [0.4, -0.2, -0.05]):  # out of reach; below the table top
        result = motion.move_tcp("r", np.array(goal))
        assert (result.ok, result.reason, result.sim_time) == (False, "unreachable", 0.0)
    assert bench.data.qpos == pytest.approx(qpos)


def test_reachable_checks_with_ik_only() -> None:
    bench = Bench()
    motion = ArmMotion(bench)
    time, ctrl = bench.data.time, bench.data.ctrl.copy()
    assert motion.reachable("l", np.array([0.50, 0.14, 0.016]), DOWN_RIGHT)  # a sugar cube in its bowl
    assert not motion.reachable("l", np.array([0.40, -0.55, 0.10]))  # far on the right arm's side
    assert bench.data.time == time and bench.data.ctrl == pytest.approx(ctrl)


def test_driving_one_arm_into_the_other_reports_a_collision() -> None:
    # Joint target for the left TCP 5 cm from the right one, solved without the right arm there.
    ik = DualArmIK(np.array([0, 0, 0.1]), np.array([1.0, 0, 0, 0]))
    ik.set_joint_positions({"l": robot.pose("work", "l"), "r": robot.pose("home", "r")})
    ik.hold_targets()
    near_right_hand = np.array([0.36, -0.15, 0.25])
    ik.set_target("l", mink.SE3.from_rotation_and_translation(ik.tcp_pose("l").rotation(), near_right_hand))
    assert ik.converge(("l",), 1e-3, 1e-2, 300)
    bench = Bench()
    motion = ArmMotion(bench)
    result = motion.move_joints("l", ik.joint_positions("l"))
    assert (result.ok, result.reason) == (False, "collision")


def _servo_targets_of_a_move(ik_period: int) -> np.ndarray:
    """The right arm's servo targets at every control tick of one 15 cm move, (ticks, 7)."""
    bench = Bench()
    motion = ArmMotion(bench, ik_period=ik_period)
    actuators = motion.arms["r"].actuators
    targets = []
    step = bench.step

    def recording_step(n: int = 1) -> None:
        targets.append(bench.data.ctrl[actuators].copy())
        step(n)

    bench.step = recording_step
    start = motion.tcp_pose("r")[0]
    assert motion.move_tcp("r", start + np.array([0.0, 0.15, 0.0])).ok
    return np.array(targets)


def test_the_servo_reference_moves_every_tick_between_ik_steps() -> None:
    """With the IK every second tick, the servos still get a new target every tick, and the
    targets stay within a fraction of a degree of those of an IK step every tick."""
    every_tick, every_second = _servo_targets_of_a_move(1), _servo_targets_of_a_move(2)
    moving = np.linalg.norm(np.diff(every_second, axis=0), axis=1) > 1e-4
    assert moving[2:-10].all()  # no staircase while the path runs (it ends at rest)
    ticks = min(len(every_tick), len(every_second))
    assert np.max(np.abs(every_tick[:ticks] - every_second[:ticks])) < 0.006  # rad (measured 0.003)


def test_bad_commands_are_rejected() -> None:
    with pytest.raises(ValueError, match="ik_period"):
        ArmMotion(Bench(), ik_period=0)
    motion = ArmMotion(Bench())
    with pytest.raises(ValueError, match="arm"):
        motion.move_tcp("x", np.zeros(3))
    with pytest.raises(ValueError, match="position"):
        motion.move_tcp("l", np.array([np.nan, 0, 0]))
    with pytest.raises(ValueError, match="gap"):
        motion.set_gripper("l", 0.08)
    with pytest.raises(ValueError, match="joint target"):
        motion.move_joints("l", np.full(7, 9.0))
    with pytest.raises(ValueError, match="max_speed"):
        motion.move_tcp("l", np.array([0.4, 0.2, 0.2]), max_speed=0.0)
    with pytest.raises(ValueError, match="tolerance"):
        motion.move_tcp("l", np.array([0.4, 0.2, 0.2]), tolerance=-1.0)
    with pytest.raises(ValueError, match="at least one"):
        motion.move_tcps({})
    with pytest.raises(ValueError, match="duration"):
        motion.hold(-1.0)


@pytest.mark.slow
def test_every_reachable_random_goal_is_reached_under_physics() -> None:
    """reachable() and move_tcp() agree: 60 random goals over the table (both arms, tilted and
    turned grippers); each one the IK calls reachable is reached within tolerance."""
    bench = Bench(box_xy=(0.6, -0.45))
    motion = ArmMotion(bench)
    rng = np.random.default_rng(0)
    down = {"l": DOWN_RIGHT @ mink.SO3.from_z_radians(np.pi).as_matrix(), "r": DOWN_RIGHT}
    reached = 0
    for i in range(60):
        arm = robot.ARMS[i % 2]
        side = 1.0 if arm == "l" else -1.0
        goal = np.array([rng.uniform(0.28, 0.55), side * rng.uniform(-0.05, 0.32), rng.uniform(0.06, 0.32)])
        turn = mink.SO3.from_z_radians(rng.uniform(-0.6, 0.6)) @ mink.SO3.from_x_radians(rng.uniform(-0.4, 0.4))
        rotation = down[arm] @ turn.as_matrix()
        if motion.reachable(arm, goal, rotation):
            result = motion.move_tcp(arm, goal, rotation)
            assert result.ok, (arm, goal, result)
            reached += 1
    assert reached >= 45
    assert bench.arm_contacts == 0
