"""The compact QP gives mink's solve_ik solution, with fewer rows."""

from __future__ import annotations

import mink
import numpy as np
import pytest

from teabot import robot
from teabot.motion import DualArmIK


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
