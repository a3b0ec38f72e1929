"""teabot.envs: the Gymnasium and dm_env environments of both levels (the fast checks)."""

from __future__ import annotations

import subprocess
import sys

import dm_env
import gymnasium as gym
import numpy as np
import pytest
from absl.testing import absltest
from dm_env import test_utils
from gymnasium.utils.env_checker import check_env

import teabot  # noqa: F401 - registers the Gymnasium ids
from tasks.task import ACTION_INDEX
from teabot.envs import dm
from teabot.envs.judge import TeaJudge

DO_NOTHING = ACTION_INDEX["do_nothing"]


def test_import_teabot_registers_both_ids_without_loading_mujoco() -> None:
    code = "import sys, teabot, gymnasium; print(sorted(k for k in gymnasium.registry if k.startswith('teabot/'))); print('mujoco' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split("\n")
    assert out[0] == "['teabot/Tea-v0', 'teabot/TeaControl-v0']"
    assert out[1] == "False"


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_gymnasium_check_env_passes_at_the_task_level() -> None:
    env = gym.make("teabot/Tea-v0")
    assert env.action_space == gym.spaces.Discrete(7)
    assert env.observation_space["state"] == gym.spaces.MultiBinary(6)
    check_env(env.unwrapped)


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_gymnasium_check_env_passes_at_the_control_level() -> None:
    env = gym.make("teabot/TeaControl-v0", max_steps=50)
    assert env.action_space.shape == (16,)
    assert set(env.observation_space.spaces) == {"state", "joint_pos", "joint_vel", "tcp_pose", "prop_pose"}
    check_env(env.unwrapped)


class TaskLevelDmEnvTest(test_utils.EnvironmentTestMixin, absltest.TestCase):
    """dm_env's own suite; hesitations (1 simulated second each) reach the step limit, so the
    end-of-episode contract (LAST, then FIRST) is checked too."""

    def make_object_under_test(self) -> dm_env.Environment:
        return dm.task_environment(seed=0, max_steps=3)

    def make_action_sequence(self):  # noqa: ANN201 - the mixin's generator
        for _ in range(5):
            yield np.int64(DO_NOTHING)


class ControlLevelDmEnvTest(test_utils.EnvironmentTestMixin, absltest.TestCase):
    def make_object_under_test(self) -> dm_env.Environment:
        return dm.control_environment(seed=0, max_steps=10)

    def make_action_sequence(self):  # noqa: ANN201
        hold = self.environment.physics.tea.data.ctrl.copy()
        for _ in range(25):
            yield hold


def test_seeded_resets_reproduce_an_episode_and_other_seeds_differ() -> None:
    env = gym.make("teabot/TeaControl-v0").unwrapped

    def run(seed: int) -> list:
        obs, info = env.reset(seed=seed)
        assert info["seed"] == seed
        seen = [obs]
        target = env.tea.data.ctrl.copy()
        target[7] = 0.03  # open the left gripper: something moves
        for _ in range(5):
            seen.append(env.step(target)[0])
        return seen

    first, again, other = run(3), run(3), run(4)
    for a, b in zip(first, again):
        for key in a:
            np.testing.assert_array_equal(a[key], b[key])
    assert not np.array_equal(first[0]["prop_pose"], other[0]["prop_pose"])  # another layout
    env.reset(seed=11)
    unseeded = [env.reset()[1]["seed"] for _ in range(2)]
    env.reset(seed=11)
    assert [env.reset()[1]["seed"] for _ in range(2)] == unseeded  # the episode seeds follow the first seed


def test_the_task_level_executes_the_primitive_and_reports_its_outcome() -> None:
    env = gym.make("teabot/Tea-v0", proprioception=True).unwrapped
    obs, _ = env.reset(seed=0)
    assert obs["joint_pos"].shape == (16,) and obs["state"].tolist() == [0] * 6
    start = env.tea.sim_time
    obs, reward, terminated, truncated, info = env.step(DO_NOTHING)
    assert info["action"] == "do_nothing" and info["outcome"].ok
    assert env.tea.sim_time - start == pytest.approx(1.0)  # the robot held still for a second of physics
    assert (reward, terminated, truncated) == (0.0, False, False)


@pytest.mark.parametrize("bad", [7, -1, 1.5, "stir", [1, 2], None])
def test_a_task_level_action_outside_the_space_is_refused_by_name(bad) -> None:
    env = gym.make("teabot/Tea-v0").unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be an integer 0..6"):
        env.step(bad)


def test_a_control_level_action_outside_the_space_is_refused_by_name() -> None:
    env = gym.make("teabot/TeaControl-v0").unwrapped
    env.reset(seed=0)
    good = env.tea.data.ctrl.copy()
    with pytest.raises(ValueError, match="16 numbers"):
        env.step(good[:15])
    with pytest.raises(ValueError, match="16 numbers"):
        env.step("open")
    wide = good.copy()
    wide[7] = 0.2  # a finger gap of 20 cm
    with pytest.raises(ValueError, match=r"action\[7\] = 0.2 is outside \[0.0, 0.05\]"):
        env.step(wide)
    wide[7] = np.nan
    with pytest.raises(ValueError, match=r"action\[7\]"):
        env.step(wide)
    assert env.tea.sim_time == 0.0  # nothing was stepped


def test_step_after_the_end_or_before_a_reset_is_an_error() -> None:
    env = gym.make("teabot/Tea-v0", max_steps=1).unwrapped
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(DO_NOTHING)
    env.reset(seed=0)
    _, _, terminated, truncated, _ = env.step(DO_NOTHING)
    assert truncated and not terminated
    with pytest.raises(RuntimeError, match="has ended"):
        env.step(DO_NOTHING)
    env.reset(seed=0)
    env.step(DO_NOTHING)  # a reset starts over


@pytest.mark.parametrize(
    "env_id, options, message",
    [
        ("teabot/Tea-v0", {"colour": "red"}, "unknown task-level env option 'colour'"),
        ("teabot/TeaControl-v0", {"noise": 1.0}, "unknown control-level env option 'noise'"),
        ("teabot/Tea-v0", {"noise": -1}, "option noise must be a number >= 0"),
        ("teabot/Tea-v0", {"max_steps": 0}, "option max_steps must be a whole number >= 1"),
        ("teabot/Tea-v0", {"camera": "ceiling"}, "unknown camera 'ceiling'"),
        ("teabot/TeaControl-v0", {"jitter": 0.5}, "jitter"),
    ],
)
def test_an_unknown_or_bad_env_option_is_refused_by_name(env_id: str, options: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        gym.make(env_id, **options)


def test_an_unknown_reset_option_or_render_mode_is_refused_by_name() -> None:
    from teabot.envs.gym_envs import TeaGymEnv

    with pytest.raises(ValueError, match="unknown render_mode 'depth'"):
        TeaGymEnv(render_mode="depth")
    env = gym.make("teabot/Tea-v0").unwrapped
    with pytest.raises(ValueError, match="unknown reset option 'start'"):
        env.reset(seed=0, options={"start": [1, 0, 0, 0, 0, 0]})


def test_the_camera_is_observed_on_request() -> None:
    env = gym.make("teabot/Tea-v0", camera="front", image_size=(48, 64), render_mode="rgb_array").unwrapped
    obs, _ = env.reset(seed=0)
    assert obs["camera"].shape == (48, 64, 3) and obs["camera"].dtype == np.uint8
    assert obs["camera"].std() > 5  # an image of the scene, not a blank
    assert env.observation_space.contains(obs)
    assert env.render().shape == (240, 320, 3)


def test_the_control_level_observes_the_camera_on_request() -> None:
    env = gym.make("teabot/TeaControl-v0", camera="top", image_size=(32, 40)).unwrapped
    obs, _ = env.reset(seed=0)
    obs, *_ = env.step(env.tea.data.ctrl.copy())
    assert obs["camera"].shape == (32, 40, 3) and env.observation_space.contains(obs)


def test_the_judge_applies_the_tasks_rules() -> None:
    judge = TeaJudge()
    judge.reset((0, 0, 0, 0, 0, 0))
    judge.update((0, 1, 0, 0, 0, 0), water_hot_before=0)  # cold water in the cup
    assert judge.terminated and judge.reward == 0.0 and "cold water" in judge.reason()
    judge.update((1, 1, 1, 1, 1, 1))
    assert judge.reward == 0.0  # all bits, but the tea was spoiled
    judge.reset((1, 0, 0, 0, 0, 0))
    for state in [(1, 1, 0, 0, 0, 0), (1, 1, 1, 1, 1, 0)]:
        judge.update(state)
        assert not judge.terminated and judge.reward == 0.0
    judge.update((1, 1, 1, 1, 1, 1))
    assert judge.terminated and judge.reward == 1.0 and judge.reason() == "tea made"
    judge.reset((1, 0, 0, 0, 0, 0))
    judge.update((1, 0, 0, 0, 0, 0), stuck=True)
    assert judge.terminated and judge.reason() == "the robot is stuck"
