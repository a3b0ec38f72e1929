"""A held kettle or jug in the IK's collision rows (#26 item 2).

The hand carries a convex stand-in of what it holds (:data:`teabot.props.HELD_STAND_INS`),
which keeps :data:`teabot.props.HELD_MARGIN` from the props' stand-ins. The fault: a layout
with the spoon in its holder on the straight path of the held container from its place to
the cup. Without the held rows the container is swept into the spoon (the physics shows the
contact); with them it goes around it, or the action ends in a named outcome, never a
traceback, and never with the container touching the spoon.
"""

from __future__ import annotations

import mink
import mujoco
import numpy as np
import pytest

from teabot.primitives import Robot
from teabot.primitives.outcome import REASONS, Outcome
from teabot.props import HELD_STAND_INS, KETTLE, MILK_JUG
from teabot.robot.motion.ik import DualArmIK, held_name
from teabot.world.env import TeaEnv

# The spoon (its holder and handle, 0.19 m tall) between the container's place and the cup,
# where the container passes at its carry height (base 0.11-0.13 m above the table).
IN_THE_KETTLES_PATH = {"kettle": (0.33, -0.24), "spoon": (0.40, -0.12)}
IN_THE_JUGS_PATH = {"milk_jug": (0.34, 0.23), "spoon": (0.38, 0.10)}
SPOON = ("spoon", "spoon_holder")


def _subtree_geoms(model: mujoco.MjModel, body: str) -> set[int]:
    top = model.body(body).id
    geoms = set()
    for geom in range(model.ngeom):
        b = int(model.geom_bodyid[geom])
        while b not in (0, top):
            b = int(model.body_parentid[b])
        if b == top:
            geoms.add(geom)
    return geoms


def touches_while(env: TeaEnv, container: str, props: tuple[str, ...], action: str) -> tuple[Outcome, float]:
    """Execute ``action``, watching every control tick for contacts between the container and
    ``props``; returns (the outcome, the deepest such contact, m, 1.0 if none)."""
    held = _subtree_geoms(env.model, container)
    others = set().union(*(_subtree_geoms(env.model, p) for p in props))
    deepest = [1.0]
    step = env.step

    def watched(n: int = 1) -> None:
        step(n)
        contact = env.data.contact
        for i in range(env.data.ncon):
            a, b = int(contact.geom[i, 0]), int(contact.geom[i, 1])
            if (a in held and b in others) or (b in held and a in others):
                deepest[0] = min(deepest[0], float(contact.dist[i]))

    env.step = watched  # the motion layer steps through the scene's step
    try:
        outcome = env.execute(action)
    finally:
        del env.step
    return outcome, deepest[0]


def _scene(positions: dict, held_rows: bool, monkeypatch: pytest.MonkeyPatch) -> TeaEnv:
    if not held_rows:
        monkeypatch.setattr("teabot.primitives.robot.HELD_STAND_INS", ())  # the motion layer is built with them
    env = TeaEnv(seed=0, jitter=0.0, positions=positions)
    Robot(env)
    return env


@pytest.mark.parametrize("held_rows", [False, True], ids=["without held rows", "with held rows"])
def test_the_held_kettle_goes_around_a_spoon_in_its_path(held_rows: bool, monkeypatch: pytest.MonkeyPatch) -> None:
    env = _scene(IN_THE_KETTLES_PATH, held_rows, monkeypatch)
    assert env.execute("switch_kettle").ok
    spoon_at = env.data.body("spoon_holder").xpos.copy()
    outcome, deepest = touches_while(env, KETTLE.name, SPOON, "add_water")
    if not held_rows:  # the fault is real: carried straight, the kettle hits the spoon
        assert deepest < 0.0
        return
    assert deepest == 1.0, f"the held kettle touched the spoon ({deepest * 1000:.1f} mm deep)"
    assert outcome.ok, outcome  # it went around, poured and put the kettle back
    assert np.linalg.norm(env.data.body("spoon_holder").xpos - spoon_at) < 0.002


@pytest.mark.parametrize("held_rows", [False, True], ids=["without held rows", "with held rows"])
def test_the_held_jug_never_touches_a_spoon_in_its_path(held_rows: bool, monkeypatch: pytest.MonkeyPatch) -> None:
    env = _scene(IN_THE_JUGS_PATH, held_rows, monkeypatch)
    outcome, deepest = touches_while(env, MILK_JUG.name, SPOON, "add_milk")
    if not held_rows:
        assert deepest < 0.0
        return
    assert deepest == 1.0, f"the held jug touched the spoon ({deepest * 1000:.1f} mm deep)"
    assert outcome.ok or outcome.reason in REASONS, outcome  # around it, or a named outcome


# --- the stand-ins ------------------------------------------------------------------------


def _inside(point: np.ndarray, shape: str, size: tuple[float, ...], pos: tuple, quat: tuple) -> bool:
    """Whether ``point`` (the prop's frame) lies in the stand-in (1e-4 m of slack)."""
    rotation = np.zeros(9)
    mujoco.mju_quat2Mat(rotation, np.asarray(quat, dtype=float))
    local = rotation.reshape(3, 3).T @ (point - np.asarray(pos))
    if shape == "box":
        return bool(np.all(np.abs(local) <= np.asarray(size) + 1e-4))
    radius, half = size[0], size[1]
    return bool(np.hypot(local[0], local[1]) <= radius + 1e-4 and abs(local[2]) <= half + 1e-4)


def _corners(model: mujoco.MjModel, data: mujoco.MjData, geom: int, frame: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """Points that span a box or cylinder geom (its corners; 24 points round each cylinder
    cap), in the frame ``(position, rotation)``."""
    size = model.geom_size[geom]
    if model.geom_type[geom] == mujoco.mjtGeom.mjGEOM_BOX:
        local = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * size
    else:
        angles = np.linspace(0, 2 * np.pi, 24, endpoint=False)
        ring = np.stack([size[0] * np.cos(angles), size[0] * np.sin(angles)], axis=1)
        local = np.array([[x, y, z] for x, y in ring for z in (-size[1], size[1])])
    world = data.geom_xpos[geom] + local @ data.geom_xmat[geom].reshape(3, 3).T
    return (world - frame[0]) @ frame[1]


@pytest.mark.parametrize("container", [KETTLE.name, MILK_JUG.name])
def test_the_held_stand_ins_enclose_the_container_but_its_handle(container: str) -> None:
    env = TeaEnv(seed=0)
    model, data = env.model, env.data
    body = data.body(container)
    frame = (body.xpos.copy(), body.xmat.reshape(3, 3).copy())
    stand_ins = [o for o in HELD_STAND_INS if o.body == container]
    handle = {model.geom(f"{container}_{part}").id for part in ("post_l", "post_r", "bar")}
    geoms = sorted(_subtree_geoms(model, container) - handle)
    assert len(geoms) > 10
    for geom in geoms:
        for point in _corners(model, data, geom, frame):
            assert any(_inside(point, o.shape, o.size, o.pos, o.quat) for o in stand_ins), (
                f"{model.geom(geom).name} at {np.round(point, 4)} sticks out of the {container}'s stand-ins"
            )


def test_a_held_stand_in_sits_at_the_grasp_offset_in_its_own_ik_model() -> None:
    held = tuple((o.body, o.shape, o.size, o.pos, o.quat) for o in HELD_STAND_INS)
    ik, other = (DualArmIK(np.zeros(3), np.array([1.0, 0.0, 0.0, 0.0]), held=held) for _ in range(2))
    offset = mink.SE3.from_rotation_and_translation(mink.SO3.from_x_radians(np.pi), np.array([0.0, 0.0, 0.147]))
    ik.place_held({"r": (KETTLE.name, offset)})
    ik.configuration.update()
    other.configuration.update()
    geom = ik.model.geom(held_name("r", KETTLE.name) + "_0").id  # the body cylinder, 0.045 m up the kettle
    expected = (ik.tcp_pose("r") @ offset).apply(np.array([0.0, 0.0, 0.045]))
    np.testing.assert_allclose(ik.configuration.data.geom_xpos[geom], expected, atol=1e-9)
    assert np.linalg.norm(other.configuration.data.geom_xpos[geom]) > 10  # its own model: parked there
    jug = ik.model.geom(held_name("r", MILK_JUG.name) + "_3").id
    assert np.linalg.norm(ik.configuration.data.geom_xpos[jug]) > 10  # not held: parked
    ik.place_held({})
    ik.configuration.update()
    assert np.linalg.norm(ik.configuration.data.geom_xpos[geom]) > 10
