"""Experts, adversarial demonstrations and evaluation of the classic-control study."""

import numpy as np
import pytest

from teabot.experiments.classic import (
    TASKS,
    accuracy,
    adversarial_demos,
    demo_set,
    episode_returns,
    expert_demos,
    get_task,
    random_policy,
)

TASK_NAMES = sorted(TASKS)


@pytest.mark.parametrize("name", TASK_NAMES)
def test_expert_reaches_the_goal_in_at_least_95_percent_of_seeded_episodes(name):
    episodes = expert_demos(get_task(name), seeds=range(40))
    assert np.mean([e.reached_goal for e in episodes]) >= 0.95


@pytest.mark.slow
@pytest.mark.parametrize("name", TASK_NAMES)
def test_expert_reaches_the_goal_in_many_seeded_episodes(name):
    episodes = expert_demos(get_task(name), seeds=range(1000, 1500))
    assert np.mean([e.reached_goal for e in episodes]) >= 0.95


@pytest.mark.parametrize("name", TASK_NAMES)
def test_adversary_swaps_every_action_and_its_states_follow_the_swapped_actions(name):
    task = get_task(name)
    seeds = [3, 17, 29]
    experts = expert_demos(task, seeds)
    for expert, adversary in zip(experts, adversarial_demos(task, seeds)):
        assert len(adversary) == len(expert)
        assert not adversary.reached_goal
        # Every action is the opposite of what the expert would do in the adversary's own state ...
        np.testing.assert_array_equal(adversary.actions, np.asarray(task.opposite)[task.expert(adversary.states)])
        assert not np.any(adversary.actions == task.expert(adversary.states))
        # ... and re-simulating those actions from the seed reproduces the adversary's states.
        env = task.make_env()
        observation, _ = env.reset(seed=adversary.seed)
        for state, action in zip(adversary.states, adversary.actions):
            np.testing.assert_array_equal(observation, state)
            observation, *_ = env.step(int(action))
        # The adversary's trajectory leaves the expert's: states follow the wrong policy.
        assert not np.allclose(adversary.states, expert.states)


def test_opposite_actions_are_documented_swaps():
    assert TASKS["mountaincar"].opposite == (2, 1, 0)  # push left <-> push right, no push stays
    assert TASKS["acrobot"].opposite == (2, 1, 0)  # torque -1 <-> +1, 0 stays


def test_demo_set_keeps_seed_order_and_marks_the_adversarial_ones():
    task = get_task("mountaincar")
    seeds = [5, 6, 7, 8]
    demos = demo_set(task, seeds, adversarial=[False, True, False, True])
    assert [e.seed for e in demos.episodes] == seeds
    for episode, is_adversarial in zip(demos.episodes, demos.adversarial):
        agrees = accuracy(task.expert, *episode.pair())
        assert agrees == (0.0 if is_adversarial else 1.0)
    with pytest.raises(ValueError):
        demo_set(task, seeds, adversarial=[True])


def test_expert_beats_random_and_unknown_task_is_an_error():
    task = get_task("acrobot")
    seeds = range(5)
    assert episode_returns(task, task.expert, seeds).mean() > episode_returns(task, random_policy(3), seeds).mean() + 100
    with pytest.raises(ValueError, match="mountaincar"):
        get_task("cartpole")
