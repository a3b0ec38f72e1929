"""The YuMi model against its fact sheet (docs/yumi.md)."""

from __future__ import annotations

import warnings

import mujoco
import numpy as np
import pytest

from teabot import robot

# Fact sheet, chain order j1, j2, j7, j3, j4, j5, j6: (pos, quat w x y z, range).
SHARED_ROWS = {
    "2": ((0.03, 0, 0.1), (0.70711, 0.70711, 0, 0), (-2.50455, 0.75922)),
    "7": ((-0.03, 0.17283, 0), (0.70711, -0.70711, 0, 0), (-2.94088, 2.94088)),
    "3": ((-0.04188, 0, 0.07873), (0.5, 0.5, -0.5, 0.5), (-2.15548, 1.39626)),
    "4": ((0.0405, 0.16461, 0), (0.70711, -0.70711, 0, 0), (-5.06145, 5.06145)),
    "5": ((-0.027, 0, 0.10039), (0.70711, 0.70711, 0, 0), (-1.53589, 2.40855)),
    "6": ((0.027, 0.029, 0), (0.70711, -0.70711, 0, 0), (-3.99680, 3.99680)),
}
J1_ROWS = {
    "r": ((0.05355, -0.0725, 0.41492), (0.21925, -0.40780, 0.31429, -0.82877), (-2.94088, 2.94088)),
    "l": ((0.05355, 0.0725, 0.41492), (0.21763, 0.40848, 0.31344, 0.82918), (-2.94088, 2.94088)),
}
HOME_FLANGE = {"l": (-0.016, 0.184, 0.200), "r": (-0.016, -0.184, 0.200)}  # body frame


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return robot.load_robot_model()


def _forward(model: mujoco.MjModel, arm_angles: dict[str, np.ndarray]) -> mujoco.MjData:
    data = mujoco.MjData(model)
    for arm, q in arm_angles.items():
        data.qpos[robot.ArmIndex.from_model(model, arm).qpos] = q
    mujoco.mj_kinematics(model, data)
    return data


def _in_body_frame(model: mujoco.MjModel, data: mujoco.MjData, point: np.ndarray) -> np.ndarray:
    body = model.body("yumi_body").id
    return data.xmat[body].reshape(3, 3).T @ (point - data.xpos[body])


def test_model_compiles_standalone_with_expected_sizes(model: mujoco.MjModel) -> None:
    assert (model.nq, model.nv, model.nu) == (18, 18, 16)
    assert {model.key(i).name for i in range(model.nkey)} == set(robot.POSE_NAMES)
    assert model.body("yumi_body").pos == pytest.approx([0, 0, 0.1])  # 0.10 m above the mounting plane


@pytest.mark.parametrize("arm", robot.ARMS)
def test_joint_names_order_frames_axes_and_limits_match_fact_sheet(model: mujoco.MjModel, arm: str) -> None:
    names = robot.arm_joint_names(arm)
    assert names == tuple(f"yumi_joint_{j}_{arm}" for j in ("1", "2", "7", "3", "4", "5", "6"))
    parent = model.body("yumi_body").id
    for name in names:
        joint = model.joint(name)
        body = model.body(joint.bodyid[0])
        assert body.parentid[0] == parent, f"{name} is not the next joint of the chain"
        pos, quat, limits = J1_ROWS[arm] if name[-3] == "1" else SHARED_ROWS[name[-3]]
        assert body.pos == pytest.approx(pos, abs=1e-6)
        assert body.quat == pytest.approx(np.array(quat) / np.linalg.norm(quat), abs=1e-5)
        assert model.jnt_type[joint.id] == mujoco.mjtJoint.mjJNT_HINGE
        assert joint.axis == pytest.approx([0, 0, 1])
        assert joint.limited[0] and joint.range == pytest.approx(limits)
        assert model.actuator(name).trnid[0] == joint.id  # the servo is named after its joint
        assert model.actuator(name).ctrlrange == pytest.approx(limits)
        parent = body.id
    assert robot.JOINT_SPEED == pytest.approx([3.1416] * 4 + [6.9813] * 3)


@pytest.mark.parametrize("arm", robot.ARMS)
def test_gripper_mount_fingers_and_tcp(model: mujoco.MjModel, arm: str) -> None:
    base = model.body(robot.gripper_body_name(arm))
    assert base.parentid[0] == model.body(f"yumi_link_7_{arm}").id
    assert base.pos == pytest.approx([0, 0, 0.007]) and base.quat == pytest.approx([0, 0, 0, 1])
    assert model.site(robot.tcp_site_name(arm)).pos == pytest.approx([0, 0, 0.13])
    directions = []
    for name, y in zip(robot.finger_joint_names(arm), (-0.0065, 0.0065)):
        joint = model.joint(name)
        finger = model.body(joint.bodyid[0])
        assert finger.parentid[0] == base.id and finger.pos == pytest.approx([0, y, 0.0837])
        assert model.jnt_type[joint.id] == mujoco.mjtJoint.mjJNT_SLIDE
        assert joint.range == pytest.approx([0, robot.FINGER_TRAVEL])
        rotation = np.empty(9)
        mujoco.mju_quat2Mat(rotation, finger.quat)
        directions.append(rotation.reshape(3, 3) @ joint.axis)
    assert directions[0] == pytest.approx([1, 0, 0]) and directions[1] == pytest.approx([-1, 0, 0])
    gripper = model.actuator(robot.finger_joint_names(arm)[0])
    assert gripper.forcerange == pytest.approx([-robot.GRIPPER_MAX_FORCE, robot.GRIPPER_MAX_FORCE])
    assert gripper.ctrlrange == pytest.approx([0, robot.GRIPPER_MAX_GAP])


def test_total_mass_is_the_real_robots(model: mujoco.MjModel) -> None:
    assert model.body("yumi_body").subtreemass[0] == pytest.approx(38.0, abs=0.5)


@pytest.mark.parametrize("arm", robot.ARMS)
def test_home_flange_matches_fact_sheet(model: mujoco.MjModel, arm: str) -> None:
    data = _forward(model, {a: robot.pose("home", a) for a in robot.ARMS})
    flange = _in_body_frame(model, data, data.site(f"flange_{arm}").xpos)
    assert np.linalg.norm(flange - HOME_FLANGE[arm]) < 0.005


def test_left_and_right_are_mirror_images(model: mujoco.MjModel) -> None:
    """FK of mirrored joint angles puts the left TCP at the y-mirror image of the right one,
    with the mirrored orientation S R S (the fact sheet's j1 frames agree to about 1 mm)."""
    mirror = np.diag([1.0, -1.0, 1.0])
    rng = np.random.default_rng(0)
    for _ in range(20):
        index = robot.ArmIndex.from_model(model, "r")
        q = rng.uniform(0.5 * index.lower, 0.5 * index.upper)
        data = _forward(model, {"r": q, "l": robot.MIRROR_SIGNS * q})
        left, right = data.site("tcp_l"), data.site("tcp_r")
        assert _in_body_frame(model, data, left.xpos) == pytest.approx(
            mirror @ _in_body_frame(model, data, right.xpos), abs=0.003
        )
        assert left.xmat.reshape(3, 3) == pytest.approx(mirror @ right.xmat.reshape(3, 3) @ mirror, abs=0.01)


@pytest.mark.parametrize("name", robot.POSE_NAMES)
def test_named_poses_are_collision_free_and_held_by_the_servos(model: mujoco.MjModel, name: str) -> None:
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key(name).id)
    mujoco.mj_step(model, data, 500)  # 1 s
    assert data.ncon == 0
    assert np.abs(data.qpos - model.key(name).qpos).max() < 1e-3
    assert data.warning.number.sum() == 0
    for arm in robot.ARMS:
        assert robot.pose(name, arm) == pytest.approx(model.key(name).qpos[robot.ArmIndex.from_model(model, arm).qpos])


def test_work_pose_has_hands_above_the_table_in_front_pointing_down(model: mujoco.MjModel) -> None:
    data = _forward(model, {a: robot.pose("work", a) for a in robot.ARMS})
    for arm, side in (("l", 1), ("r", -1)):
        tcp = data.site(robot.tcp_site_name(arm))
        assert tcp.xpos == pytest.approx([0.36, side * 0.20, 0.25], abs=1e-3)
        assert tcp.xmat.reshape(3, 3)[:, 2] == pytest.approx([0, 0, -1], abs=1e-3)


def test_arm_links_collide_with_each_other_and_the_world(model: mujoco.MjModel) -> None:
    for geom in range(model.ngeom):
        assert model.geom_contype[geom] == 1 and model.geom_conaffinity[geom] == 1
    for arm in robot.ARMS:
        for finger in (f"gripper_{arm}_finger", f"gripper_{arm}_finger_m"):
            assert model.geom(finger).condim[0] >= 4 and model.geom(finger).friction[0] >= 1.0


def test_unknown_arm_or_pose_is_rejected() -> None:
    with pytest.raises(ValueError, match="arm"):
        robot.arm_joint_names("x")
    with pytest.raises(ValueError, match="pose"):
        robot.pose("dance", "l")


def test_arm_index_and_set_pose_skip_free_joints_of_props() -> None:
    """In a scene whose props' free joints come first, the arm coordinates are found through
    jnt_qposadr / jnt_dofadr, and setting a pose leaves the props alone."""
    spec = mujoco.MjSpec()
    prop = spec.worldbody.add_body(name="prop", pos=[0.4, 0, 0.05])
    prop.add_freejoint()
    prop.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.02])
    spec.worldbody.add_frame().attach_body(mujoco.MjSpec.from_file(str(robot.YUMI_XML)).body("yumi_body"), "", "")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # MuJoCo's note on attaching with an empty prefix
        model = spec.compile()
    data = mujoco.MjData(model)
    prop_qpos = data.qpos[:7].copy()
    robot.set_pose(model, data, "work")
    assert data.qpos[:7] == pytest.approx(prop_qpos)
    for arm in robot.ARMS:
        index = robot.ArmIndex.from_model(model, arm)
        assert index.qpos[0] == 7 + (0 if arm == "l" else 9) and index.dof[0] == 6 + (0 if arm == "l" else 9)
        assert data.qpos[index.qpos] == pytest.approx(robot.pose("work", arm))
        assert data.ctrl[index.actuators] == pytest.approx(robot.pose("work", arm))
        assert data.site_xpos[index.tcp_site][2] == pytest.approx(0.25, abs=1e-3)


@pytest.mark.parametrize("integrator", ["implicitfast", "implicit"])
@pytest.mark.parametrize("arm", robot.ARMS)
def test_the_gripper_settles_in_the_scene_on_both_implicit_integrators(arm: str, integrator: str) -> None:
    # The servo's damping lives in the finger joints (integrated implicitly per dof on every
    # MuJoCo release), not on the span tendon across two branches, which MuJoCo 4.2 integrates
    # explicitly: there, kv on the tendon at the scene's 4 ms step made the fingers chatter
    # (the gap alternating -0.8 / +3.5 mm at ~1 m/s, never settling; open at 45.7 mm only).
    from teabot import TeaEnv

    env = TeaEnv(seed=0)
    env.model.opt.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{integrator.upper()}")
    actuator, span = env.model.actuator(f"gripper_{arm}_joint").id, env.model.tendon(f"gripper_{arm}_span").id
    for command, gap in ((0.0, 0.0), (robot.GRIPPER_MAX_GAP, robot.GRIPPER_MAX_GAP)):
        env.data.ctrl[actuator] = command
        env.step(50)  # 0.2 s
        lengths, speeds = [], []
        for _ in range(10):  # the next 0.1 s: at rest, not passing through
            env.step(3)
            lengths.append(env.data.ten_length[span])
            speeds.append(abs(env.data.ten_velocity[span]))
        assert np.allclose(lengths, gap, atol=5e-4) and max(speeds) < 1e-3, (command, lengths, speeds)
