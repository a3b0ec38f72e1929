"""The noise model and the grasp assist's rule, without running a primitive."""

from __future__ import annotations

import math

import numpy as np
import pytest

from teabot.robot import grasp
from teabot.world.env import TeaEnv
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
    assert not grasp.pinched(env.model, env.data, "r", "kettle")
    assert not grasp.engage(env.model, env.data, "r", "kettle")
    assert not grasp.is_held(env.model, env.data, "r", "kettle")


@pytest.mark.parametrize("action, noise", [("brew", None), ("stir", -1.0)])
def test_execute_refuses_bad_input_before_moving(action: str, noise: float | None) -> None:
    env = TeaEnv(seed=0)
    with pytest.raises(ValueError):
        env.execute(action, noise=noise)
    assert env.sim_time == 0.0
