"""Grasp assist: a weld that holds what both fingers pinch.

Simulated friction between two box fingers and a prop is fragile (the prop creeps out
of the hand under the accelerations of a brisk motion), so a grasp is made firm by
activating the scene's inactive weld ``grasp_{l,r}_<prop>`` — but only while *both*
fingers of that hand touch the prop (read off ``data.contact``). The weld's relative
pose is set to the current one, so engaging it moves nothing: with its anchor at body 2's
origin, MuJoCo's weld holds

    p1 + R1 r = p2,        q1 * s = q2,

and we set r = R1^T (p2 - p1) and s = q1^-1 q2 at the moment of the grasp.
A held prop is kept awake (its tree's sleep policy is "never" while the weld is on):
MuJoCo's islands do not join a welded prop to the arm, so a prop held still for a moment
would fall asleep in mid-air and stay behind when the hand moves on.

The weld lets go when the gripper opens, or when neither finger touches the prop any more
(under load the weld yields by a fraction of a millimetre, and one finger may lift off).
"""

from __future__ import annotations

from functools import lru_cache

import mujoco
import numpy as np

from teabot.robot.model import check_arm, finger_joint_names

# The finger-gap command (m) that closes a hand: on an object, the object stops the fingers.
# The primitives' grasp closes to it, and the control-level grasp assist (teabot.envs.hand)
# reads a close from it.
CLOSED = 0.0

def weld_name(arm: str, prop: str) -> str:
    """The name of the scene's grasp weld between ``arm``'s hand and ``prop``."""
    return f"grasp_{check_arm(arm)}_{prop}"


@lru_cache(maxsize=64)  # a few entries per model; bounded, so old models are freed
def _subtree_geoms(model: mujoco.MjModel, body_id: int) -> np.ndarray:
    """The geom ids of ``body_id`` and every body below it."""
    bodies = [b for b in range(model.nbody) if _is_below(model, b, body_id)]
    return np.flatnonzero(np.isin(model.geom_bodyid, bodies))


def _is_below(model: mujoco.MjModel, body: int, ancestor: int) -> bool:
    while body != ancestor and body != 0:
        body = int(model.body_parentid[body])
    return body == ancestor


def finger_geoms(model: mujoco.MjModel, arm: str) -> tuple[np.ndarray, np.ndarray]:
    """The geoms of the two fingers of ``arm`` (the bodies moved by the gripper joints)."""
    return tuple(  # type: ignore[return-value]
        _subtree_geoms(model, int(model.jnt_bodyid[model.joint(name).id]))
        for name in finger_joint_names(arm)
    )


def touches(model: mujoco.MjModel, data: mujoco.MjData, geoms_a: np.ndarray, geoms_b: np.ndarray) -> bool:
    """True when some active contact pairs a geom of ``geoms_a`` with one of ``geoms_b``."""
    if data.ncon == 0:
        return False
    pairs = data.contact.geom[: data.ncon]
    in_a, in_b = np.isin(pairs, geoms_a), np.isin(pairs, geoms_b)
    return bool(np.any((in_a[:, 0] & in_b[:, 1]) | (in_a[:, 1] & in_b[:, 0])))


def pinched(model: mujoco.MjModel, data: mujoco.MjData, arm: str, prop: str) -> bool:
    """True when both fingers of ``arm`` touch ``prop`` (any of its geoms)."""
    prop_geoms = _subtree_geoms(model, model.body(prop).id)
    return all(touches(model, data, finger, prop_geoms) for finger in finger_geoms(model, arm))


def touched(model: mujoco.MjModel, data: mujoco.MjData, arm: str, prop: str) -> bool:
    """True when at least one finger of ``arm`` touches ``prop``."""
    prop_geoms = _subtree_geoms(model, model.body(prop).id)
    return any(touches(model, data, finger, prop_geoms) for finger in finger_geoms(model, arm))


def is_held(model: mujoco.MjModel, data: mujoco.MjData, arm: str, prop: str) -> bool:
    """True while the grasp weld of ``arm`` on ``prop`` is active."""
    return bool(data.eq_active[model.equality(weld_name(arm, prop)).id])


class GraspWelds:
    """The grasp welds of one model, engaged and released, and what engaging one changed.

    A held prop's tree is kept awake (sleep policy "never"); the policy it had before is kept
    here, on the object that engages the weld (the scene's ``TeaEnv.grasps``, the control-level
    :class:`teabot.envs.hand.GraspRule`'s own), and given back on release or :meth:`reset`.
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self._sleep_policy: dict[int, int] = {}  # tree -> its sleep policy before the grasp

    def engage(self, data: mujoco.MjData, arm: str, prop: str) -> bool:
        """Activate the grasp weld at the current relative pose if both fingers touch ``prop``.

        Returns whether the weld is now active. Needs ``data`` after a forward pass
        (``xpos``, ``xquat`` and ``contact`` current), as it is after every ``mj_step``.
        """
        model = self.model
        if not pinched(model, data, arm, prop):
            return False
        eq = model.equality(weld_name(arm, prop)).id
        body1, body2 = int(model.eq_obj1id[eq]), int(model.eq_obj2id[eq])
        r1 = data.xmat[body1].reshape(3, 3)
        relative_quat = np.empty(4)
        q1_inverse = np.empty(4)
        mujoco.mju_negQuat(q1_inverse, data.xquat[body1])
        mujoco.mju_mulQuat(relative_quat, q1_inverse, data.xquat[body2])
        model.eq_data[eq, 0:3] = 0.0  # the anchor: body 2's origin
        model.eq_data[eq, 3:6] = r1.T @ (data.xpos[body2] - data.xpos[body1])
        model.eq_data[eq, 6:10] = relative_quat
        data.eq_active[eq] = 1
        tree = int(model.body_treeid[body2])
        self._sleep_policy.setdefault(tree, int(model.tree_sleep_policy[tree]))
        model.tree_sleep_policy[tree] = mujoco.mjtSleepPolicy.mjSLEEP_NEVER
        return True

    def release(self, data: mujoco.MjData, arm: str, prop: str) -> None:
        """Deactivate the grasp weld (the fingers opening is what lets go of the prop)."""
        model = self.model
        eq = model.equality(weld_name(arm, prop)).id
        data.eq_active[eq] = 0
        tree = int(model.body_treeid[model.eq_obj2id[eq]])
        policy = self._sleep_policy.pop(tree, None)
        if policy is not None:
            model.tree_sleep_policy[tree] = policy

    def reset(self) -> None:
        """Every held tree's sleep policy given back (a reset of ``data`` has made every weld inactive)."""
        for tree, policy in self._sleep_policy.items():
            self.model.tree_sleep_policy[tree] = policy
        self._sleep_policy.clear()
