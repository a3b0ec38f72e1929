"""teabot.envs under ``gymnasium.make_vec``: both levels, both modes (sync, async), seeded per
sub-environment, autoreset as Gymnasium >= 1.0 defines it.

Gymnasium ships no checker for vector environments; these tests use its own pieces instead of
home-made ones: ``check_env`` on a sub-environment as ``make_vec`` builds it,
``passive_env_checker.check_obs`` on the batched observations against the vector's spaces,
``batch_space`` for what those spaces must be, and ``data_equivalence`` to compare every
sub-environment with a single environment run alone from the same seed.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env, data_equivalence
from gymnasium.utils.passive_env_checker import check_obs
from gymnasium.vector.utils import batch_space

try:
    from gymnasium.vector import AutoresetMode
except ImportError:  # gymnasium 1.0 (the range's lowest): next-step autoreset only, not yet named
    AutoresetMode = None

import teabot  # noqa: F401 - registers the Gymnasium ids
from tasks.task import ACTION_INDEX

MODES = ("sync", "async")
SEED = 7
N = 2
DO_NOTHING = ACTION_INDEX["do_nothing"]

pytestmark = pytest.mark.filterwarnings("ignore::UserWarning")  # the checker's notes on unbounded Boxes


def sub(batch: dict, i: int) -> dict:
    """Sub-environment ``i``'s part of a batched (dict) observation."""
    return {name: value[i] for name, value in batch.items()}


def plain(observation: dict) -> dict:
    """A single env's observation (an OrderedDict, dm_env's) as the plain dict a vector env batches."""
    return dict(observation)


def control_actions(env: gym.Env, steps: int) -> list[np.ndarray]:
    """Servo commands that move something: the initial targets with the left gripper opening."""
    hold = env.unwrapped.tea.data.ctrl.copy()
    out = []
    for k in range(steps):
        target = hold.copy()
        target[7] = 0.005 * (k + 1)
        target[0] += 0.02 * (k + 1)
        out.append(target)
    return out


def make_vec(env_id: str, mode: str, **options):
    return gym.make_vec(env_id, num_envs=N, vectorization_mode=mode, **options)


@pytest.mark.parametrize("mode", MODES)
def test_make_vec_at_the_control_level_steps_each_sub_env_as_a_single_env_of_its_seed(mode: str) -> None:
    single = gym.make("teabot/TeaControl-v0", max_steps=50)
    vec = make_vec("teabot/TeaControl-v0", mode, max_steps=50)
    try:
        if AutoresetMode is not None:
            assert vec.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
        assert vec.single_observation_space == single.observation_space
        assert vec.single_action_space == single.action_space
        assert vec.observation_space == batch_space(single.observation_space, N)
        assert vec.action_space == batch_space(single.action_space, N)

        obs, info = vec.reset(seed=SEED)
        check_obs(obs, vec.observation_space, "reset")
        assert list(info["seed"]) == [SEED + i for i in range(N)]  # one seed per sub-env: seed, seed + 1, ...
        assert not data_equivalence(sub(obs, 0), sub(obs, 1))  # different seeds, different layouts

        single.reset(seed=SEED)
        actions = control_actions(single, 4)
        expected = []
        for i in range(N):
            o, _ = single.reset(seed=SEED + i)
            run = [plain(o)] + [plain(single.step(a)[0]) for a in actions]
            expected.append(run)
        got = [obs]
        for a in actions:
            o, reward, terminated, truncated, step_info = vec.step(np.stack([a] * N))
            check_obs(o, vec.observation_space, "step")
            assert reward.shape == terminated.shape == truncated.shape == (N,)
            assert not terminated.any() and not truncated.any()
            got.append(o)
        for i in range(N):
            for t, o in enumerate(got):
                assert data_equivalence(sub(o, i), expected[i][t], exact=True), (mode, i, t)
    finally:
        vec.close()
        single.close()


@pytest.mark.parametrize("mode", MODES)
def test_make_vec_autoresets_on_the_next_step_with_a_seed_the_sub_env_drew(mode: str) -> None:
    """Gymnasium >= 1.0's next-step autoreset: the step after the last one of a sub-env's
    episode resets it (its action ignored; reward 0, neither terminated nor truncated) and the
    seed of the new episode comes from the sub-env's generator, itself seeded by ``reset``."""
    vec = make_vec("teabot/TeaControl-v0", mode, max_steps=3)
    single = gym.make("teabot/TeaControl-v0", max_steps=3)
    try:
        vec.reset(seed=SEED)
        hold = np.clip(np.zeros((N, 16)), vec.single_action_space.low, vec.single_action_space.high)
        for step in range(3):
            _, _, terminated, truncated, _ = vec.step(hold)
            assert not terminated.any()
            assert list(truncated) == [step == 2] * N
        obs, reward, terminated, truncated, info = vec.step(hold)
        assert list(reward) == [0.0] * N and not terminated.any() and not truncated.any()
        seeds = [int(s) for s in info["seed"]]
        # the new episodes' seeds: drawn by each sub-env as a single env seeded alike draws its next one
        for i in range(N):
            single.reset(seed=SEED + i)
            drawn = single.reset()[1]["seed"]
            assert seeds[i] == drawn
            assert data_equivalence(sub(obs, i), plain(single.reset(seed=drawn)[0]), exact=True)
    finally:
        vec.close()
        single.close()


def test_the_autoreset_seeds_are_the_same_in_both_modes() -> None:
    seeds = {}
    for mode in MODES:
        vec = make_vec("teabot/TeaControl-v0", mode, max_steps=1)
        try:
            vec.reset(seed=SEED)
            hold = np.clip(np.zeros((N, 16)), vec.single_action_space.low, vec.single_action_space.high)
            vec.step(hold)
            seeds[mode] = list(vec.step(hold)[4]["seed"])
        finally:
            vec.close()
    assert seeds["sync"] == seeds["async"]
    assert len(set(seeds["sync"])) == N


@pytest.mark.skipif(AutoresetMode is None, reason="gymnasium < 1.1 has next-step autoreset only")
def test_same_step_autoreset_hands_the_final_observation_in_info() -> None:
    vec = gym.make_vec("teabot/TeaControl-v0", num_envs=N, vectorization_mode="sync", max_steps=2,
                       vector_kwargs={"autoreset_mode": AutoresetMode.SAME_STEP})
    try:
        obs0, _ = vec.reset(seed=SEED)
        hold = np.clip(np.zeros((N, 16)), vec.single_action_space.low, vec.single_action_space.high)
        vec.step(hold)
        obs, _, _, truncated, info = vec.step(hold)
        assert truncated.all()
        assert list(info["_final_obs"]) == [True] * N
        for i in range(N):
            assert info["final_obs"][i]["state"].shape == (6,)
            assert not data_equivalence(sub(obs, i), info["final_obs"][i])  # reset already: a new episode
    finally:
        vec.close()


def test_a_sub_env_as_make_vec_builds_it_passes_gymnasiums_check_env() -> None:
    vec = make_vec("teabot/TeaControl-v0", "sync", max_steps=50)
    try:
        for env in vec.envs:
            check_env(env.unwrapped)
    finally:
        vec.close()


@pytest.mark.parametrize("mode", MODES)
def test_make_vec_at_the_task_level_hands_each_primitives_outcome(mode: str) -> None:
    vec = make_vec("teabot/Tea-v0", mode, max_steps=1)
    try:
        assert vec.action_space == batch_space(gym.spaces.Discrete(7), N)
        obs, info = vec.reset(seed=SEED)
        check_obs(obs, vec.observation_space, "reset")
        assert list(info["seed"]) == [SEED, SEED + 1]
        switch = ACTION_INDEX["switch_kettle"]
        obs, reward, terminated, truncated, info = vec.step(np.array([switch, DO_NOTHING]))
        check_obs(obs, vec.observation_space, "step")
        assert list(info["action"]) == ["switch_kettle", "do_nothing"]
        outcomes = list(info["outcome"])  # the primitives' Outcome objects, through the pipes in async mode
        assert outcomes[0].ok and outcomes[0].state_after[0] == 1
        assert list(obs["state"][:, 0]) == [1, 0]  # kettle on in the first sub-env only
        assert truncated.all() and not terminated.any()  # max_steps=1
        obs, reward, terminated, truncated, info = vec.step(np.array([switch, switch]))  # autoreset: ignored
        assert not obs["state"].any() and not truncated.any()
    finally:
        vec.close()


def test_async_make_vec_works_with_spawned_workers() -> None:
    """Spawned workers start with an empty registry: ``make_vec`` hands them the spec, whose
    entry point imports teabot.envs (forkserver, Python 3.14's default, behaves alike)."""
    vec = gym.make_vec("teabot/TeaControl-v0", num_envs=N, vectorization_mode="async", max_steps=5,
                       vector_kwargs={"context": "spawn"})
    try:
        obs, info = vec.reset(seed=SEED)
        check_obs(obs, vec.observation_space, "reset")
        assert list(info["seed"]) == [SEED, SEED + 1]
    finally:
        vec.close()
