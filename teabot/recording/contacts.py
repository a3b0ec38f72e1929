"""Grasps in the recording: finger–prop contacts with their normal forces, arm–prop contacts,
and each grasp weld's state.

Every geom gets a role once (:func:`geom_roles`): a finger of the left or right hand
(:func:`teabot.robot.grasp.finger_geoms`), a link of either arm (what the motion layer
treats as a collision when it touches anything, :mod:`teabot.robot.motion.collisions`), a
prop (any geom of a body of :data:`teabot.props.PROPS` or
:data:`~teabot.props.GRASPABLE`), or nothing. A sample looks the roles of both geoms
of every active contact up in that table (one gather over ``data.contact.geom``) and asks
MuJoCo for the force of the few contacts that pair a finger or a link with a prop
(``mj_contactForce``: the constraint force in the contact frame, whose first component is
the normal force, N, ≥ 0). Logged, on the ``sim_time`` timeline:

- ``world/contacts/fingers``: the contact points (``Points3D``, coloured by hand) and
  ``world/contacts/finger_forces``: the normal force on the prop as an arrow from each
  point, :data:`METRES_PER_NEWTON` long per newton;
- ``world/contacts/arm_prop``: contacts of an arm link with a prop (a collision);
- ``contacts/finger_force/{left,right}``: the sum of the hand's finger–prop normal forces (N);
- ``grasp/<weld>`` (a state lane per grasp weld ``grasp_{l,r}_<prop>``): ``engaged`` /
  ``released``, logged when it changes.

A sample is kept only when it holds a contact or follows one (an empty sample clears
the points); all of it goes out in column batches with the recorder's poses.
"""

from __future__ import annotations

import mujoco
import numpy as np

from teabot.recording.buffers import TIMELINE, ScalarBuffer
from teabot.recording.remote import RemoteStream, rerun_call

NONE, FINGER_L, FINGER_R, LINK, PROP = range(5)
METRES_PER_NEWTON = 0.005  # arrow length: the gripper's 20 N make 10 cm
HAND_RGBA = {FINGER_L: 0x1E88E5FF, FINGER_R: 0xFB8C00FF}  # blue, orange
COLLISION_RGBA = 0xE53935FF
ENGAGED, RELEASED = "engaged", "released"


def bodies_below(model: mujoco.MjModel, ancestors: set[int]) -> np.ndarray:
    """(nbody,) mask: the body is one of ``ancestors`` or below one. One numpy step per level
    of the kinematic tree, not a walk per body (a scene has hundreds of particle bodies)."""
    below = np.zeros(model.nbody, dtype=bool)
    body = np.arange(model.nbody)
    marks = np.zeros(model.nbody, dtype=bool)
    marks[list(ancestors)] = True
    for _ in range(model.nbody):
        below |= marks[body]
        if not body.any():
            break
        body = model.body_parentid[body]
    return below


def geom_roles(model: mujoco.MjModel) -> np.ndarray:
    """(ngeom,) role of each geom: :data:`FINGER_L`, :data:`FINGER_R`, :data:`LINK`, :data:`PROP` or :data:`NONE`.

    The links are the collision monitor's (:func:`teabot.robot.motion.collisions.geom_owners`)
    and the fingers the grasp layer's (:func:`teabot.robot.grasp.finger_geoms`), so that a
    contact this recording shows is one the motion layer and the grasp see."""
    from teabot.robot.grasp import finger_geoms
    from teabot.robot.motion.collisions import LINK_L, LINK_R, geom_owners
    from teabot.props import GRASPABLE, PROPS

    roles = np.full(model.ngeom, NONE, dtype=np.int8)
    props = {model.body(name).id for name in [prop.name for prop in PROPS] + list(GRASPABLE)}
    roles[bodies_below(model, props)[model.geom_bodyid]] = PROP
    owners = geom_owners(model)
    roles[(owners == LINK_L) | (owners == LINK_R)] = LINK
    for arm, role in (("l", FINGER_L), ("r", FINGER_R)):
        roles[np.concatenate(finger_geoms(model, arm))] = role
    return roles


def grasp_welds(model: mujoco.MjModel) -> dict[int, str]:
    """Equality id -> name of every grasp weld (``grasp_{l,r}_<prop>``) of the model."""
    names = {eq: mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_EQUALITY, eq) or "" for eq in range(model.neq)}
    return {eq: name for eq, name in names.items() if name.startswith("grasp_")}


class ContactLanes:
    """Samples the contacts of the fingers and arms with the props and the grasp welds' states."""

    def __init__(self, model: mujoco.MjModel, stream: RemoteStream) -> None:
        self.model = model
        self.roles = geom_roles(model)
        self.welds = grasp_welds(model)
        self.weld_ids = np.array(sorted(self.welds), dtype=int)
        self.weld_state: np.ndarray | None = None
        self.forces = {role: ScalarBuffer(f"contacts/finger_force/{side}", 1)
                       for role, side in ((FINGER_L, "left"), (FINGER_R, "right"))}
        self.times: list[float] = []
        self.finger_rows: list[np.ndarray] = []  # per sample (K, 8): see _finger_rows
        self.arm_rows: list[np.ndarray] = []  # per sample (K, 3): point
        self.last_counts = (0, 0)
        self._force = np.empty(6)
        style = rerun_call.StateConfiguration(values=[RELEASED, ENGAGED], colors=[0x9E9E9EFF, 0x43A047FF])
        for name in self.welds.values():
            stream.log(f"grasp/{name}", style, static=True)
        stream.log("world/contacts/arm_prop", rerun_call.Points3D.from_fields(colors=COLLISION_RGBA, radii=0.006), static=True)

    def sample(self, t: float, data: mujoco.MjData, stream: RemoteStream) -> None:
        """Read the contacts and welds of ``data`` at simulated time ``t``."""
        self._sample_welds(t, data, stream)
        fingers, arms = np.zeros((0, 8)), np.zeros((0, 3))
        if data.ncon:
            roles = self.roles[data.contact.geom[: data.ncon]]
            with_prop = (roles == PROP).any(axis=1)
            other = np.where(roles[:, 0] == PROP, roles[:, 1], roles[:, 0])
            finger = np.flatnonzero(with_prop & ((other == FINGER_L) | (other == FINGER_R)))
            arm = np.flatnonzero(with_prop & (other == LINK))
            fingers = self._finger_rows(data, finger, other[finger])
            arms = data.contact.pos[arm].reshape(-1, 3)
        for role, buffer in self.forces.items():
            buffer.append(t, float(fingers[fingers[:, 7] == role, 6].sum()))
        counts = (len(fingers), len(arms))
        if counts != (0, 0) or self.last_counts != (0, 0):
            self.times.append(t)
            self.finger_rows.append(fingers)
            self.arm_rows.append(arms)
        self.last_counts = counts

    def _finger_rows(self, data: mujoco.MjData, contacts: np.ndarray, roles: np.ndarray) -> np.ndarray:
        """(K, 8): point, the normal force on the prop as an arrow (:data:`METRES_PER_NEWTON`
        per N), the normal force (N), the finger's role; one row per contact."""
        forces = np.empty(len(contacts))
        for k, contact in enumerate(contacts):
            mujoco.mj_contactForce(self.model, data, int(contact), self._force)
            forces[k] = max(self._force[0], 0.0)
        normals = data.contact.frame[contacts, :3]  # from geom 1 to geom 2
        towards_prop = np.where(self.roles[data.contact.geom[contacts, 1]] == PROP, 1.0, -1.0)
        arrows = normals * (towards_prop * forces * METRES_PER_NEWTON)[:, None]
        return np.column_stack((data.contact.pos[contacts], arrows, forces, roles)).reshape(-1, 8)

    def _sample_welds(self, t: float, data: mujoco.MjData, stream: RemoteStream) -> None:
        state = data.eq_active[self.weld_ids].astype(bool)
        if self.weld_state is not None and np.array_equal(state, self.weld_state):
            return
        stream.set_time(TIMELINE, duration=t)
        for i in np.flatnonzero(state != self.weld_state) if self.weld_state is not None else range(len(state)):
            name = self.welds[int(self.weld_ids[i])]
            stream.log(f"grasp/{name}", rerun_call.StateChange(state=ENGAGED if state[i] else RELEASED))
        self.weld_state = state

    def send(self, stream: RemoteStream) -> None:
        """Send the buffered samples as column batches and empty the buffers."""
        for buffer in self.forces.values():
            buffer.send(stream)
        if not self.times:
            return
        times = rerun_call.TimeColumn(TIMELINE, duration=np.asarray(self.times))
        fingers = np.concatenate(self.finger_rows)
        lengths = np.array([len(rows) for rows in self.finger_rows])
        colors = np.array([HAND_RGBA.get(int(role), 0) for role in fingers[:, 7]], dtype=np.uint32)
        stream.send_columns("world/contacts/fingers", indexes=[times], columns=rerun_call.Points3D.columns(
            positions=fingers[:, :3], colors=colors, radii=np.full(len(fingers), 0.004)).partition(lengths))
        stream.send_columns("world/contacts/finger_forces", indexes=[times], columns=rerun_call.Arrows3D.columns(
            origins=fingers[:, :3], vectors=fingers[:, 3:6], colors=colors).partition(lengths))
        arms = np.concatenate(self.arm_rows)
        stream.send_columns("world/contacts/arm_prop", indexes=[times], columns=rerun_call.Points3D.columns(
            positions=arms).partition(np.array([len(rows) for rows in self.arm_rows])))
        self.times, self.finger_rows, self.arm_rows = [], [], []
