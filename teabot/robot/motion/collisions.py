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


# m: a contact that was there when a motion started aborts it only once its penetration
# has grown by more than this (the contact solver lets a resting contact breathe by a
# fraction of a millimetre).
PENETRATION_GROWTH = 5e-4
# s: a motion must have left the contacts it started in by then (a prop the arm keeps
# touching is being shoved along, not left).
LEAVE_WITHIN = 0.3

Contacts = dict[tuple[int, int], float]  # (geom1, geom2) -> signed distance (m, < 0: penetration)


class CollisionMonitor:
    """Checks ``data.contact`` for collisions of the robot (vectorised over the contacts)."""

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self.owners = geom_owners(model)
        self.forbidden = forbidden_pairs()

    def in_collision(self, data: mujoco.MjData) -> bool:
        if data.ncon == 0:
            return False
        owners = self.owners[data.contact.geom[: data.ncon]]
        return bool(self.forbidden[owners[:, 0], owners[:, 1]].any())

    def contacts(self, data: mujoco.MjData) -> Contacts:
        """The forbidden contacts now, each geom pair with its smallest signed distance."""
        if data.ncon == 0:
            return {}
        geoms = data.contact.geom[: data.ncon]
        owners = self.owners[geoms]
        found: Contacts = {}
        for i in np.flatnonzero(self.forbidden[owners[:, 0], owners[:, 1]]):
            pair = (int(geoms[i, 0]), int(geoms[i, 1]))
            dist = float(data.contact.dist[i])
            found[pair] = min(dist, found.get(pair, dist))
        return found

    def new_collision(self, data: mujoco.MjData, baseline: Contacts, elapsed: float = 0.0) -> tuple[int, int] | None:
        """The first forbidden contact that is not one of ``baseline`` (the contacts a motion
        started in), whose penetration grew by more than :data:`PENETRATION_GROWTH`, or that
        is still there ``elapsed`` > :data:`LEAVE_WITHIN` s into the motion; ``None`` if
        there is none. A baseline contact that has come apart is dropped from ``baseline``:
        touching again is a new collision."""
        if not baseline:
            if not self.in_collision(data):
                return None
            return next(iter(self.contacts(data)))
        if not self.in_collision(data):
            baseline.clear()
            return None
        now = self.contacts(data)
        for pair in [pair for pair in baseline if pair not in now]:
            del baseline[pair]
        for pair, dist in now.items():
            start = baseline.get(pair)
            if start is None or dist < start - PENETRATION_GROWTH or elapsed > LEAVE_WITHIN:
                return pair
        return None

    def describe(self, pair: tuple[int, int]) -> str:
        """``"<geom> touches <geom>"``, each geom by its name or else its body's."""
        return f"{geom_label(self.model, pair[0])} touches {geom_label(self.model, pair[1])}"

    def arm_contacts(self, data: mujoco.MjData, arm: str) -> list[tuple[int, int, int]]:
        """Forbidden contacts of ``arm``: (contact index, the arm's geom, the other geom)."""
        own = _ARM_CLASSES[arm]
        found = []
        for i in range(data.ncon):
            g1, g2 = int(data.contact.geom[i, 0]), int(data.contact.geom[i, 1])
            o1, o2 = self.owners[g1], self.owners[g2]
            if not self.forbidden[o1, o2]:
                continue
            if o1 in own:
                found.append((i, g1, g2))
            elif o2 in own:
                found.append((i, g2, g1))
        return found


def geom_label(model: mujoco.MjModel, geom: int) -> str:
    name = model.geom(geom).name
    return name if name else model.body(int(model.geom_bodyid[geom])).name
