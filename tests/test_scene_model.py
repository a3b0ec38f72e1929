"""The composed tea scene: it compiles, names what others rely on, settles, and rejects bad options."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from kinematic import water_in_kettle
from teabot import TeaEnv, robot
from teabot import props
from teabot.world.layout import NOMINAL_POSITIONS
from teabot.state.readout import CylinderVolume

STANDING = ("cup", "kettle", "milk_jug", "sugar_bowl", "saucer", "spoon_holder", "spoon", "teabag", *props.SUGAR_CUBES)


@pytest.fixture(scope="module")
def env() -> TeaEnv:
    return TeaEnv(seed=3)


def test_scene_names_what_the_other_pieces_rely_on(env: TeaEnv) -> None:
    m = env.model
    # mj_name2id answers -1 for a name the model lacks (m.body(name) would raise instead)
    for body in ("cup", "kettle", "milk_jug", "sugar_bowl", "teabag", "spoon", *props.SUGAR_CUBES, "yumi_body"):
        assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, body) > 0, body  # 0 is the world
    for site in ("tcp_l", "tcp_r", props.CUP_CENTER, props.KETTLE_SPOUT, props.MILK_JUG_SPOUT,
                 props.KETTLE_SWITCH, props.SPOON_TIP, *(props.grasp_site(p) for p in props.GRASPABLE)):
        assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, site) >= 0, site
    for hand, hand_body in ((arm, robot.gripper_body_name(arm)) for arm in robot.ARMS):
        for prop in props.GRASPABLE:
            eq = m.equality(f"grasp_{hand}_{prop}")
            assert eq.type[0] == mujoco.mjtEq.mjEQ_WELD
            assert (m.body(int(eq.obj1id[0])).name, m.body(int(eq.obj2id[0])).name) == (hand_body, prop)
            assert not env.data.eq_active[eq.id]
    assert len(env.readout.water) == props.N_WATER and len(env.readout.milk) == props.N_MILK


def test_prop_constants_match_the_mjcf(env: TeaEnv) -> None:
    cup = CylinderVolume(env.model, props.CUP_INNER)
    assert cup.radius == pytest.approx(props.CUP_INNER_RADIUS)
    assert 2 * cup.half_height == pytest.approx(props.CUP_INNER_HEIGHT)
    bottom = env.data.site_xpos[env.model.site(props.CUP_CENTER).id]
    centre = env.data.site_xpos[cup.site_id]
    assert centre[2] - cup.half_height == pytest.approx(bottom[2])
    assert bottom[2] - env.body_pose("cup")[0][2] == pytest.approx(props.CUP_INNER_BOTTOM)
    for particles, radius in ((env.readout.water, props.WATER_RADIUS), (env.readout.milk, props.MILK_RADIUS)):
        assert env.model.geom_size[env.model.body_geomadr[particles], 0] == pytest.approx(radius)
    button = env.model.joint(props.KETTLE_BUTTON_JOINT)
    assert tuple(button.range) == pytest.approx((-props.KETTLE_BUTTON_TRAVEL, 0.0))
    assert 0 < props.KETTLE_BUTTON_LATCH_DEPTH < props.KETTLE_BUTTON_TRAVEL
    # Each cup wall's inner face is tangent to the inner circle.
    walls = [g for g in range(env.model.ngeom) if env.model.geom(g).name.startswith("cup_wall")]
    cup_xy = env.body_pose("cup")[0][:2]
    for g in walls:
        inner = np.linalg.norm(env.data.geom_xpos[g][:2] - cup_xy) - env.model.geom_size[g, 0]
        assert inner == pytest.approx(props.CUP_INNER_RADIUS, abs=1e-6)


def test_payloads_fit_the_yumi_and_grasp_sites_point_down(env: TeaEnv) -> None:
    m = env.model
    for container, particles in (("kettle", env.readout.water), ("milk_jug", env.readout.milk)):
        liquid = m.body_mass[particles].sum()
        assert m.body_subtreemass[m.body(container).id] + liquid <= 0.4
    for prop in props.GRASPABLE:
        _, rotation = env.site_pose(props.grasp_site(prop))
        assert rotation[:, 2] @ (0, 0, -1) > math.cos(math.radians(10)), prop
    _, switch = env.site_pose(props.KETTLE_SWITCH)
    assert switch[:, 2] @ (0, 0, -1) > 0.99


def test_spouts_point_at_the_cup(env: TeaEnv) -> None:
    cup = env.body_pose("cup")[0]
    for site in (props.KETTLE_SPOUT, props.MILK_JUG_SPOUT):
        tip, rotation = env.site_pose(site)
        towards_cup = (cup - tip)[:2] / np.linalg.norm((cup - tip)[:2])
        outflow = rotation[:2, 0] / np.linalg.norm(rotation[:2, 0])
        assert outflow @ towards_cup > math.cos(math.radians(10)), site


@pytest.mark.parametrize("robot_pose", ["home", "work"])
def test_scene_settles_for_three_seconds(robot_pose: str) -> None:
    env = TeaEnv(seed=11, robot_pose=robot_pose)
    start = {name: env.body_pose(name)[0] for name in STANDING}
    assert env.state() == (0, 0, 0, 0, 0, 0)
    env.step(round(3.0 / env.model.opt.timestep))
    assert all(w.number == 0 for w in env.data.warning), [w.number for w in env.data.warning]
    assert np.isfinite(env.data.qpos).all() and np.isfinite(env.data.qvel).all()
    for name in STANDING:
        position, quat = env.body_pose(name)
        rotation = np.empty(9)
        mujoco.mju_quat2Mat(rotation, quat)
        assert rotation[8] > math.cos(math.radians(8)), f"{name} tipped"
        assert np.linalg.norm(position[:2] - start[name][:2]) < 0.005, f"{name} slid"
        assert abs(position[2] - start[name][2]) < 0.005, f"{name} sank or rose"
    d = env.data
    assert water_in_kettle(env).all()
    assert CylinderVolume(env.model, props.MILK_JUG_INNER).contains(d, d.xipos[env.readout.milk]).all()
    bowl = CylinderVolume(env.model, "sugar_bowl_inner")
    assert bowl.contains(d, d.xipos[env.readout.sugar]).all()
    assert env.state() == (0, 0, 0, 0, 0, 0)
    assert env.water_temperature() is None


def test_reset_is_seeded_and_jitters_within_bounds() -> None:
    a, b = TeaEnv(seed=5), TeaEnv(seed=5, jitter=0.0)
    c = TeaEnv(seed=6)
    for name, (x, y) in NOMINAL_POSITIONS.items():
        body = "saucer" if name == "teabag" else "spoon_holder" if name == "spoon" else name
        pa, pc = a.body_pose(body)[0], c.body_pose(body)[0]
        assert np.allclose(b.body_pose(body)[0][:2], (x, y))
        assert np.all(np.abs(pa[:2] - (x, y)) <= a.options.jitter + 1e-9)
        assert not np.allclose(pa, pc)
    a.step(10)
    a.reset(seed=5)
    assert np.allclose(a.data.qpos, TeaEnv(seed=5).data.qpos)


@pytest.mark.parametrize(
    ("options", "named"),
    [
        ({"jitterr": 0.01}, "jitterr"),
        ({"jitter": -0.01}, "jitter"),
        ({"jitter": 0.08}, "jitter"),
        ({"positions": {"teapot": (0.4, 0.1)}}, "positions"),
        ({"positions": {"kettle": (0.40, -0.05)}}, "positions"),
        ({"positions": {"cup": (0.9, 0.0)}}, "positions"),
        ({"positions": {"cup": "middle"}}, "positions"),
        ({"robot_pose": "dance"}, "robot_pose"),
        ({"sleep": "yes"}, "sleep"),
    ],
)
def test_bad_options_raise_naming_the_option(options: dict, named: str) -> None:
    with pytest.raises(ValueError, match=named):
        TeaEnv(**options)


def test_water_in_the_spout_counts_as_in_the_kettle(env: TeaEnv) -> None:
    env.reset(seed=0)
    particle = env.readout.water[0]
    adr = env.model.jnt_qposadr[env.model.body_jntadr[particle]]
    spout_middle = env.data.site_xpos[env.model.site(props.KETTLE_SPOUT_INNER).id].copy()
    for where, expected in ((spout_middle, True), (env.site_pose(props.KETTLE_SPOUT)[0] + (0, 0, 0.05), False)):
        env.data.qpos[adr : adr + 3] = where
        mujoco.mj_kinematics(env.model, env.data)
        assert water_in_kettle(env)[0] == expected
