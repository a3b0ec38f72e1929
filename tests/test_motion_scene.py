"""The motion layer in the tea scene (``TeaEnv``): reach of every prop, moves among the props."""

from __future__ import annotations

import mink
import numpy as np
import pytest

from teabot import TeaEnv
from teabot.robot.motion import ArmMotion, collisions
from teabot.props import GRASPABLE, KETTLE_SWITCH, PROP_ARM, grasp_site

ABOVE_CUP = np.array([0.0, 0.0, 0.15])  # a pouring/dropping point above the cup's inner bottom
DOWN = {  # TCP z down, fingers across the table (the work pose's orientation)
    "l": np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]),
    "r": np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]),
}


@pytest.fixture(scope="module", params=[0, 1, 2], ids=lambda seed: f"seed{seed}")
def scene(request: pytest.FixtureRequest) -> tuple[TeaEnv, ArmMotion]:
    env = TeaEnv(seed=request.param, robot_pose="work")
    return env, ArmMotion(env)


@pytest.mark.parametrize("prop", [*GRASPABLE, KETTLE_SWITCH])
def test_every_prop_is_reachable_by_the_arm_on_its_side(scene: tuple[TeaEnv, ArmMotion], prop: str) -> None:
    """IK reachability of each grasp site in its grasp orientation, and of the pre-grasp
    pose 10 cm back along the approach axis (the kettle switch is pressed by the right hand)."""
    env, motion = scene
    position, rotation = env.site_pose(grasp_site(prop) if prop in GRASPABLE else prop)
    arm = PROP_ARM.get(prop, "r")
    assert motion.reachable(arm, position, rotation), f"{prop} at {position} out of reach of arm {arm}"
    assert motion.reachable(arm, position - 0.10 * rotation[:, 2], rotation)


@pytest.mark.parametrize("arm", ["l", "r"])
def test_the_cup_is_reachable_by_both_arms(scene: tuple[TeaEnv, ArmMotion], arm: str) -> None:
    env, motion = scene
    cup, _ = env.site_pose("cup_center")
    assert motion.reachable(arm, cup + ABOVE_CUP, DOWN[arm])
    assert motion.reachable(arm, cup + [0, 0, 0.06], DOWN[arm])  # down at the rim, as to drop or stir


def test_moves_over_the_props_under_physics_leave_them_alone() -> None:
    env = TeaEnv(seed=3, robot_pose="work")
    motion = ArmMotion(env)
    state = env.state()
    cup, _ = env.site_pose("cup_center")
    start = {arm: motion.tcp_pose(arm)[0] for arm in "lr"}
    for arm, side in (("r", -1), ("l", 1)):
        goal = cup + ABOVE_CUP + [0, side * 0.03, 0]
        result = motion.move_tcp(arm, goal, DOWN[arm])
        assert result.ok, result
        assert np.linalg.norm(motion.tcp_pose(arm)[0] - goal) <= 0.005
        assert motion.move_tcp(arm, start[arm]).ok
    assert env.state() == state
    assert np.linalg.norm(env.site_pose("cup_center")[0] - cup) < 1e-3  # nothing was knocked


def test_from_home_to_the_work_pose_and_back_in_joint_space() -> None:
    env = TeaEnv(seed=0)  # starts in "home", arms folded
    motion = ArmMotion(env)
    result = motion.move_to_pose("work")
    assert result.ok, result
    for arm, side in (("l", 1), ("r", -1)):
        assert motion.tcp_pose(arm)[0] == pytest.approx([0.36, side * 0.20, 0.25], abs=0.01)
    assert motion.move_to_pose("home").ok


def test_both_arms_reach_over_the_cup_at_once_and_never_touch() -> None:
    env = TeaEnv(seed=1, robot_pose="work")
    motion = ArmMotion(env)
    owners = collisions.geom_owners(env.model)
    left, right = {collisions.LINK_L, collisions.GRIPPER_L}, {collisions.LINK_R, collisions.GRIPPER_R}
    touches = []

    def watch(env: TeaEnv) -> None:
        for g1, g2 in env.data.contact.geom[: env.data.ncon]:
            pair = {int(owners[g1]), int(owners[g2])}
            touches.append(bool(pair & left and pair & right))

    env.add_observer(watch)
    cup, _ = env.site_pose("cup_center")
    for lift in (0.15, 0.10):  # side by side over the cup, then both lower toward the rim
        result = motion.move_tcps({"l": (cup + [0, 0.045, lift], DOWN["l"]), "r": (cup + [0, -0.045, lift], DOWN["r"])})
        assert result.ok, result
    crossing = motion.move_tcps({"l": (cup + [0, -0.06, 0.12], None), "r": (cup + [0, 0.06, 0.12], None)})
    assert not crossing.ok
    assert touches and not any(touches)


def test_the_tcp_tracks_the_ik_reference_closely_while_moving() -> None:
    """Servos with velocity feed-forward: at 0.25 m/s the measured TCP stays within 5 mm of the
    IK reference at every control tick (a plain position servo trails it by ~15 mm)."""
    env = TeaEnv(seed=0, robot_pose="work")
    motion = ArmMotion(env)
    lag: list[float] = []
    env.add_observer(
        lambda env: lag.append(float(np.linalg.norm(motion.tcp_pose("r")[0] - motion.ik.tcp_pose("r").translation())))
    )
    assert motion.move_tcp("r", np.array([0.45, -0.05, 0.15]), max_speed=0.25).ok
    tilted = DOWN["r"] @ mink.SO3.from_y_radians(1.0).as_matrix()  # a pour-like turn at 1.5 rad/s
    assert motion.move_tcp("r", np.array([0.40, -0.10, 0.20]), tilted).ok
    assert len(lag) > 50 and max(lag) < 0.005
