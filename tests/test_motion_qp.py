"""The compact QP gives mink's solve_ik solution, with fewer rows."""

from __future__ import annotations

import mink
import mujoco
import numpy as np
import pytest

from teabot import robot
from teabot.robot.motion import DualArmIK


def _assert_matches_mink(ik: DualArmIK) -> None:
    limits = [*ik.qp.box_limits, *ik.qp.row_limits]
    expected = mink.solve_ik(ik.configuration, ik.tasks, ik.control_dt, "daqp", damping=ik.qp.damping, limits=limits)
    assert ik.qp.solve(ik.configuration, ik.tasks, ik.control_dt) == pytest.approx(expected, abs=1e-6)


@pytest.mark.parametrize("seed", range(5))
def test_compact_qp_matches_mink_solve_ik(seed: int) -> None:
    rng = np.random.default_rng(seed)
    ik = DualArmIK(np.array([0.0, 0.0, 0.1]), np.array([1.0, 0.0, 0.0, 0.0]))
    work = {arm: robot.pose("work", arm) for arm in robot.ARMS}
    ik.set_joint_positions({arm: q + rng.normal(0, 0.2, q.shape) for arm, q in work.items()})
    ik.hold_targets()
    for arm in robot.ARMS:  # targets 5-15 cm away, the right arm's toward the middle
        pose = ik.tcp_pose(arm)
        shift = rng.uniform(-0.15, 0.15, 3)
        ik.set_target(arm, mink.SE3.from_rotation_and_translation(pose.rotation(), pose.translation() + shift))
    _assert_matches_mink(ik)


def test_compact_qp_matches_mink_with_collision_rows_active() -> None:
    """The left hand pushed toward the right one: the arm-arm avoidance rows bind."""
    ik = DualArmIK(np.array([0.0, 0.0, 0.1]), np.array([1.0, 0.0, 0.0, 0.0]))
    ik.set_joint_positions({arm: robot.pose("work", arm) for arm in robot.ARMS})
    ik.hold_targets()
    ik.set_target("l", ik.tcp_pose("r"))
    for _ in range(60):
        ik.step()
    active = sum(
        int(np.isfinite(limit.compute_qp_inequalities(ik.configuration, ik.control_dt).h).sum())
        for limit in ik.qp.row_limits
    )
    assert active > 0
    _assert_matches_mink(ik)


def test_a_limit_that_is_not_a_box_is_refused() -> None:
    ik = DualArmIK(np.array([0.0, 0.0, 0.1]), np.array([1.0, 0.0, 0.0, 0.0]))
    with pytest.raises(ValueError, match="box"):
        type(ik.qp)(ik.configuration, ik.qp.row_limits, [], 1e-4)


def test_the_hand_cannot_fold_into_its_own_forearm() -> None:
    """Driven in joint space toward a wrist fold that puts the gripper 2 cm into the forearm
    (j4 = 3.0, j5 = -1.53), the IK stops at the 5 mm self-collision clearance."""
    ik = DualArmIK(np.array([0.0, 0.0, 0.1]), np.array([1.0, 0.0, 0.0, 0.0]))
    ik.set_joint_positions({arm: robot.pose("work", arm) for arm in robot.ARMS})
    folded = robot.pose("work", "r")
    folded[4], folded[5] = 3.0, -1.53
    fold = mink.PostureTask(ik.model, cost=1.0)
    fold.set_target(ik.pack({"r": folded}))
    for _ in range(300):
        ik.configuration.integrate_inplace(ik.qp.solve(ik.configuration, [fold], ik.control_dt), ik.control_dt)
    model, data = ik.model, ik.configuration.data
    fromto = np.zeros(6)
    hand = ["yumi_link_7_r", "gripper_r_base", "gripper_r_finger", "gripper_r_finger_m"]
    gap = min(mujoco.mj_geomDistance(model, data, model.geom("yumi_link_4_r").id, model.geom(g).id, 0.2, fromto)
              for g in hand)
    assert gap == pytest.approx(0.005, abs=5e-4)


@pytest.mark.parametrize("seed", range(5))
def test_one_pass_broadphase_keeps_the_pairs_mink_keeps(seed: int) -> None:
    """The merged broadphase of all collision limits keeps exactly the pairs each limit's own
    broadphase keeps, at random configurations near the work pose (arms close to each other,
    the body and the table)."""
    rng = np.random.default_rng(seed)
    ik = DualArmIK(np.array([0.0, 0.0, 0.1]), np.array([1.0, 0.0, 0.0, 0.0]))
    rows = ik.qp._collision_rows
    for _ in range(20):
        work = {arm: robot.pose("work", arm) for arm in robot.ARMS}
        ik.set_joint_positions({arm: q + rng.normal(0, 0.6, q.shape) for arm, q in work.items()})
        data = ik.configuration.data
        expected = sorted(
            k * rows.stride + int(pair)
            for k, limit in enumerate(rows.limits)
            for pair in limit._broadphase_survivors(data)
        )
        assert rows.survivors(data).tolist() == expected


def test_mink_is_the_release_the_compact_qp_was_tested_against() -> None:
    """qp.py reads mink's private attributes: pyproject pins mink to 1.3.*, where the tests
    above showed the compact QP equal to mink.solve_ik."""
    from importlib.metadata import version

    assert version("mink").split(".")[:2] == ["1", "3"]
