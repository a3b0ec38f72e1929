"""Which contacts of the YuMi count as a collision.

Every geom of the model gets an owner class: the world (table, props, particles), the robot's
body, and per arm its links or its gripper (gripper base and fingers). A contact is a
collision when the two arms touch each other, when an arm link touches anything, or when a
gripper touches the robot's body. Grippers may touch the world: that is how they grasp, push
a switch and pour.
"""

from __future__ import annotations

import mujoco
import numpy as np

from teabot import robot

WORLD, BODY, LINK_L, GRIPPER_L, LINK_R, GRIPPER_R = range(6)
_ARM_CLASSES = {"l": (LINK_L, GRIPPER_L), "r": (LINK_R, GRIPPER_R)}


def geom_owners(model: mujoco.MjModel) -> np.ndarray:
    """(ngeom,) owner class of each geom, found by walking up the kinematic tree."""
    owner = np.full(model.ngeom, WORLD, dtype=np.int8)
    base = model.body("yumi_body").id
    shoulders = {model.body(f"yumi_link_1_{arm}").id: arm for arm in robot.ARMS}
    grippers = {model.body(robot.gripper_body_name(arm)).id for arm in robot.ARMS}
    for geom in range(model.ngeom):
        body, arm, in_gripper = int(model.geom_bodyid[geom]), None, False
        while body not in (base, 0):
            in_gripper |= body in grippers
            arm = shoulders.get(body, arm)
            body = int(model.body_parentid[body])
        if body == base:
            owner[geom] = BODY if arm is None else _ARM_CLASSES[arm][in_gripper]
    return owner


def forbidden_pairs() -> np.ndarray:
    """(6, 6) symmetric table: ``forbidden[a, b]`` when a contact between classes a and b is
    a collision."""
    forbidden = np.zeros((6, 6), dtype=bool)
    for a in _ARM_CLASSES["l"]:
        for b in _ARM_CLASSES["r"]:
            forbidden[a, b] = forbidden[b, a] = True
    for link in (LINK_L, LINK_R):
        forbidden[link, :] = forbidden[:, link] = True
    for gripper in (GRIPPER_L, GRIPPER_R):
        forbidden[gripper, BODY] = forbidden[BODY, gripper] = True
    return forbidden


class CollisionMonitor:
    """Checks ``data.contact`` for collisions of the robot (vectorised over the contacts)."""

    def __init__(self, model: mujoco.MjModel) -> None:
        self.owners = geom_owners(model)
        self.forbidden = forbidden_pairs()

    def in_collision(self, data: mujoco.MjData) -> bool:
        if data.ncon == 0:
            return False
        owners = self.owners[data.contact.geom[: data.ncon]]
        return bool(self.forbidden[owners[:, 0], owners[:, 1]].any())
