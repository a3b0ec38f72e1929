"""Which robot contacts the motion layer calls a collision."""

from __future__ import annotations

import mujoco
import pytest

from teabot import robot
from teabot.robot.motion import collisions as c


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    spec = mujoco.MjSpec.from_file(str(robot.YUMI_XML))
    spec.worldbody.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[1, 1, 1])
    return spec.compile()


def test_geoms_are_classified_by_owner(model: mujoco.MjModel) -> None:
    owners = c.geom_owners(model)
    expected = {
        "table": c.WORLD,
        "yumi_torso": c.BODY,
        "yumi_link_1_l": c.LINK_L,
        "yumi_link_7_r": c.LINK_R,
        "gripper_l_base": c.GRIPPER_L,
        "gripper_r_finger_m": c.GRIPPER_R,
    }
    for geom, owner in expected.items():
        assert owners[model.geom(geom).id] == owner, geom


def test_grippers_may_touch_the_world_links_and_the_other_arm_may_not() -> None:
    forbidden = c.forbidden_pairs()
    assert (forbidden == forbidden.T).all()
    assert not forbidden[c.GRIPPER_L, c.WORLD] and not forbidden[c.GRIPPER_R, c.WORLD]
    assert not forbidden[c.BODY, c.WORLD] and not forbidden[c.WORLD, c.WORLD]
    assert forbidden[c.LINK_L, c.WORLD] and forbidden[c.LINK_R, c.BODY]
    assert forbidden[c.GRIPPER_L, c.GRIPPER_R] and forbidden[c.GRIPPER_L, c.LINK_R]
    assert forbidden[c.GRIPPER_R, c.BODY]
