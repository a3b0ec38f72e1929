"""The noise model and the grasp assist's rule, without running a primitive."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from teabot.robot import grasp
from teabot.world.env import TeaEnv
from teabot.primitives import Robot
from teabot.primitives.noise import CLIP_SIGMAS, MotionNoise


def test_scale_zero_is_the_clean_script() -> None:
    noise = MotionNoise(np.random.default_rng(0), scale=0.0)  # the clean script
    point = np.array([0.4, -0.1, 0.2])
    assert np.array_equal(noise.waypoint(point), point)
    assert noise.speed(0.3) == 0.3 and noise.duration(1.0) == 1.0 and noise.angle(1.2) == 1.2


def test_deviations_are_seeded_and_bounded() -> None:
    draws = [MotionNoise(np.random.default_rng(7), scale=2.0) for _ in range(2)]
    a, b = (np.array([n.waypoint(np.zeros(3)) for _ in range(500)]) for n in draws)
    assert np.array_equal(a, b)
    assert np.abs(a).max() <= 2.0 * CLIP_SIGMAS * draws[0].waypoint_sigma + 1e-12
    assert np.abs(a).max() > draws[0].waypoint_sigma  # it does perturb
    noise = MotionNoise(np.random.default_rng(1))
    speeds = [noise.speed(1.0) for _ in range(500)]
    assert math.exp(-CLIP_SIGMAS * noise.speed_sigma) - 1e-12 <= min(speeds) < 1.0 < max(speeds)
    angles = np.array([noise.angle(0.0) for _ in range(500)])
    assert np.abs(angles).max() <= CLIP_SIGMAS * noise.angle_sigma + 1e-12


@pytest.mark.parametrize("scale", [-0.1, math.nan, math.inf])
def test_a_bad_scale_is_refused(scale: float) -> None:
    with pytest.raises(ValueError, match="noise scale"):
        MotionNoise(np.random.default_rng(0), scale=scale)


def test_the_weld_engages_only_when_both_fingers_touch() -> None:
    env = TeaEnv(seed=0)
    Robot(env)  # env.execute performs through it
    assert not grasp.pinched(env.model, env.data, "r", "kettle")
    assert not env.grasps.engage(env.data, "r", "kettle")
    assert not grasp.is_held(env.model, env.data, "r", "kettle")


@pytest.mark.parametrize("fingers_touching", [(0,), (1,), (0, 1)])
def test_the_weld_does_not_engage_on_one_finger(fingers_touching: tuple[int, ...], monkeypatch: pytest.MonkeyPatch) -> None:
    """With the contacts read as one finger on the kettle, no weld; with both, the weld engages
    at the current relative pose (nothing jumps)."""
    env = TeaEnv(seed=0)
    Robot(env)  # env.execute performs through it
    fingers = grasp.finger_geoms(env.model, "r")
    real_touches = grasp.touches

    def touches(model, data, geoms_a, geoms_b):  # type: ignore[no-untyped-def]
        finger = next((i for i, f in enumerate(fingers) if np.array_equal(f, geoms_a)), None)
        return finger in fingers_touching if finger is not None else real_touches(model, data, geoms_a, geoms_b)

    monkeypatch.setattr(grasp, "touches", touches)  # the contacts as the case has them: what is tested is the rule
    both = len(fingers_touching) == 2
    assert grasp.pinched(env.model, env.data, "r", "kettle") == both
    assert env.grasps.engage(env.data, "r", "kettle") == both
    assert grasp.is_held(env.model, env.data, "r", "kettle") == both
    if both:
        kettle = env.body_pose("kettle")[0]
        env.step(5)
        assert np.linalg.norm(env.body_pose("kettle")[0] - kettle) < 1e-3


@pytest.mark.parametrize("action, noise", [("brew", None), ("stir", -1.0)])
def test_execute_refuses_bad_input_before_moving(action: str, noise: float | None) -> None:
    env = TeaEnv(seed=0)
    Robot(env)  # env.execute performs through it
    with pytest.raises(ValueError):
        env.execute(action, noise=noise)
    assert env.sim_time == 0.0


def test_a_held_props_sleep_policy_is_kept_by_the_welds_owner_and_given_back(monkeypatch: pytest.MonkeyPatch) -> None:
    """Engaging keeps the prop's tree awake; release and a reset give its policy back; the
    policy is kept on the env's GraspWelds, not in the module (#25: no module-level state)."""
    env = TeaEnv(seed=0)
    monkeypatch.setattr(grasp, "pinched", lambda model, data, arm, prop: True)  # as if both fingers touched
    tree = int(env.model.body_treeid[env.model.body("kettle").id])
    before = int(env.model.tree_sleep_policy[tree])
    assert before != mujoco.mjtSleepPolicy.mjSLEEP_NEVER
    for give_back in (lambda: env.grasps.release(env.data, "r", "kettle"), env.reset):
        assert env.grasps.engage(env.data, "r", "kettle") and env.grasps.engage(env.data, "r", "kettle")  # twice
        assert env.model.tree_sleep_policy[tree] == mujoco.mjtSleepPolicy.mjSLEEP_NEVER
        give_back()
        assert int(env.model.tree_sleep_policy[tree]) == before
        assert not grasp.is_held(env.model, env.data, "r", "kettle")
    assert not [name for name, value in vars(grasp).items() if isinstance(value, dict) and not name.startswith("__")]
