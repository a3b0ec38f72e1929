"""Minari export of demonstrations (symbolic: task level; robot-performed: control level),
and the checks that take a whole tea: the oracle makes tea at the task level (about 5 s);
slow: 30 random primitives, the primitives' servo commands through the control level, a
``--source sim --minari`` export."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest


import teabot  # noqa: F401 - registers the Gymnasium ids
from tasks.demonstration import Demonstration, Step
from tasks.study import generate_study
from tasks.task import ACTION_INDEX, ACTIONS, TEA_MADE

ORACLE = ("switch_kettle", "add_teabag", "add_water", "add_milk", "add_sugar", "stir")


@pytest.fixture(autouse=True)
def minari_home(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    home = tmp_path / "minari"
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(home))
    return home


def test_a_symbolic_study_round_trips_through_minari() -> None:
    import minari

    from teabot.envs.minari_export import export_symbolic

    demos = generate_study(participants=2, trials=3, adversarial=2, kind="cold", seed=5)
    export_symbolic("teabot/study-v0", demos)
    dataset = minari.load_dataset("teabot/study-v0")
    assert dataset.total_episodes == len(demos)
    metadata = list(dataset.storage.get_episode_metadata(range(len(demos))))
    for demo, episode, meta in zip(demos, dataset.iterate_episodes(), metadata):
        states, actions = demo.arrays()
        np.testing.assert_array_equal(episode.observations["state"], np.vstack([states, demo.final_state]))
        np.testing.assert_array_equal(episode.actions, actions)
        assert [ACTIONS[a] for a in episode.actions] == list(demo.actions)
        assert (meta["demo_id"], meta["participant"], meta["label"]) == (demo.id, demo.participant, demo.label)
        assert meta["adversary"] == demo.meta["adversary"]
        assert episode.rewards.sum() == (1.0 if demo.label == "correct" else 0.0)
        assert episode.terminations[-1] or episode.truncations[-1]
    assert dataset.recover_environment().unwrapped.spec.id == "teabot/Tea-v0"


@pytest.mark.parametrize("kind", ["missing", "cold"])
def test_every_episode_of_a_minari_study_carries_its_mistakes_labels(kind: str) -> None:
    import minari

    from teabot.envs.minari_export import export_symbolic

    demos = generate_study(participants=3, trials=4, adversarial=5, kind=kind, seed=11)
    twins = {d.id: d for d in generate_study(participants=3, trials=4, seed=11)}
    export_symbolic("teabot/labels-v0", demos)
    dataset = minari.load_dataset("teabot/labels-v0")
    metadata = list(dataset.storage.get_episode_metadata(range(len(demos))))
    assert sum(meta["adversarial"] for meta in metadata) == 5
    for demo, meta in zip(demos, metadata):
        assert (meta["participant"], meta["trial"]) == (demo.participant, int(demo.id[-2:]))
        assert meta["adversarial"] == (demo.label == "adversarial")
        if demo.label == "correct":
            assert meta["mistake_kind"] is None and meta["mistake_step"] is None and meta["left_out"] == []
            continue
        assert meta["mistake_kind"] == kind
        step = meta["mistake_step"]
        if kind == "missing":
            assert meta["left_out"] == demo.meta["adversary"]["left_out"]
            twin = twins[demo.id].actions
            assert demo.actions[:step] == twin[:step] and demo.actions[step] != twin[step]  # where it departs
        else:
            assert demo.actions[step] == "add_water" and demo.states[step][0] == 0  # poured, kettle off


def test_the_ticks_of_a_robot_demonstration_round_trip_through_minari() -> None:
    import minari

    from teabot.envs.minari_export import control_episode, export_control
    from teabot.envs.scripted import script_episode

    scripted = script_episode(["do_nothing", "do_nothing"], seed=2, observe=True)
    assert len(scripted.observations) == len(scripted.commands) + 1 == 101  # 2 s at 50 Hz, and the start
    outcomes = [{"action": "do_nothing", "ok": o.ok, "reason": o.reason} for o in scripted.outcomes]
    demo = Demonstration(id="p1-t01", participant="p1", label="adversarial", source="sim",
                         steps=(Step((0,) * 6, "do_nothing"), Step((0,) * 6, "do_nothing")),
                         final_state=scripted.final_state,
                         meta={"adversary": {"kind": "missing"}, "planned_label": "adversarial", "outcomes": outcomes})
    export_control("teabot/robot-v0", [control_episode(0, demo, scripted, scripted.action_end_ticks)])
    dataset = minari.load_dataset("teabot/robot-v0")
    episode = dataset[0]
    np.testing.assert_array_equal(episode.actions, scripted.commands)
    for key in scripted.observations[0]:
        np.testing.assert_array_equal(episode.observations[key], np.stack([o[key] for o in scripted.observations]))
    meta = next(iter(dataset.storage.get_episode_metadata([0])))
    assert meta["outcomes"] == outcomes and meta["action_end_steps"] == [50, 100]
    assert meta["adversary"] == {"kind": "missing"} and meta["label"] == "adversarial"
    assert episode.truncations[-1] and not episode.terminations.any()
    assert dataset.spec.action_space.shape == (16,)


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "teabot", *args], capture_output=True, text=True)


def test_an_existing_dataset_is_refused_without_force_and_nothing_is_lost(tmp_path: Path) -> None:
    import minari

    first = _cli("demos", "--out", str(tmp_path / "a.jsonl"), "--trials", "2", "--minari", "teabot/study-v0")
    assert first.returncode == 0, first.stderr
    again = _cli("demos", "--out", str(tmp_path / "b.jsonl"), "--trials", "3", "--minari", "teabot/study-v0")
    assert again.returncode == 2
    assert again.stderr.strip().splitlines()[-1].endswith("exists already "
                                                         f"({Path(minari.storage.get_dataset_path('teabot/study-v0'))}); pass --force to replace it")
    assert not (tmp_path / "b.jsonl").exists()
    assert minari.load_dataset("teabot/study-v0").total_episodes == 6
    forced = _cli("demos", "--out", str(tmp_path / "b.jsonl"), "--trials", "3", "--minari", "teabot/study-v0", "--force")
    assert forced.returncode == 0, forced.stderr
    assert minari.load_dataset("teabot/study-v0").total_episodes == 9
    bad_inputs = [(["--minari", "no version"], "malformed"), (["--minari", "tea"], "malformed"),  # no -vN: minari's TypeError
                  (["--force"], "--force needs --minari")]
    for bad, message in bad_inputs:
        done = _cli("demos", "--out", str(tmp_path / "c.jsonl"), *bad)
        assert done.returncode == 2 and message in done.stderr and not (tmp_path / "c.jsonl").exists()
    checked = _cli("demos", "--check", str(tmp_path / "a.jsonl"), "--minari", "teabot/other-v0")
    assert checked.returncode == 2 and "not --check" in checked.stderr


# --- the long checks ---------------------------------------------------------------------


def test_the_oracle_policy_makes_tea_at_the_task_level() -> None:
    env = gym.make("teabot/Tea-v0")
    obs, _ = env.reset(seed=0)
    total = 0.0
    for action in ORACLE:
        obs, reward, terminated, truncated, info = env.step(ACTION_INDEX[action])
        total += reward
        assert info["outcome"].ok, info["outcome"]
    assert terminated and not truncated and total == 1.0
    assert tuple(obs["state"]) == TEA_MADE and info["terminal_reason"] == "tea made"


def test_water_poured_before_the_kettle_boiled_spoils_the_cup_for_good() -> None:
    """The robot really pours (cold) water; the physics' bits say so; the episode ends."""
    env = gym.make("teabot/Tea-v0")
    env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(ACTION_INDEX["add_water"])
    assert info["outcome"].ok and tuple(obs["state"]) == (0, 1, 0, 0, 0, 0)
    assert terminated and not truncated and reward == 0.0
    assert info["terminal_reason"] == "cold water poured into the cup"


@pytest.mark.slow
def test_a_random_task_level_policy_never_crashes() -> None:
    env = gym.make("teabot/Tea-v0", max_steps=30)
    env.action_space.seed(0)
    obs, _ = env.reset(seed=1)
    steps = 0
    while steps < 30:
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        steps += 1
        assert env.observation_space.contains(obs) and reward in (0.0, 1.0)
        assert info["outcome"].reason is None or isinstance(info["outcome"].reason, str)
        if terminated or truncated:
            obs, _ = env.reset()


@pytest.mark.slow
@pytest.mark.parametrize("seed, noise", [(0, 0.0), (1, 1.0)])
def test_the_primitives_servo_commands_make_tea_through_the_control_level(seed: int, noise: float) -> None:
    """The commands a clean tea's primitives emitted, replayed through TeaControl-v0 from the
    same seed: the grasp welds follow the primitives' rule at the same ticks, so every
    observation is the one the primitives' own run saw (bit for bit), and tea is made."""
    from teabot.envs.scripted import script_episode

    scripted = script_episode(ORACLE, seed=seed, noise=noise, observe=True)
    assert all(o.ok for o in scripted.outcomes) and scripted.final_state == TEA_MADE
    env = gym.make("teabot/TeaControl-v0").unwrapped
    obs, _ = env.reset(seed=seed)
    total = 0.0
    for tick, command in enumerate(scripted.commands):
        obs, reward, terminated, truncated, info = env.step(command)
        total += reward
        for key, value in scripted.observations[tick + 1].items():
            np.testing.assert_array_equal(obs[key], value, err_msg=f"{key} at tick {tick}")
        if terminated or truncated:
            break
    assert terminated and total == 1.0 and info["terminal_reason"] == "tea made"
    assert tick < len(scripted.commands) - 1  # made mid-stir, before the spoon went back


@pytest.mark.slow
def test_teabot_demos_sim_exports_every_control_tick(tmp_path: Path) -> None:
    import minari

    done = _cli("demos", "--out", str(tmp_path / "sim.jsonl"), "--participants", "1", "--trials", "1",
                "--source", "sim", "--minari", "teabot/sim-v0")
    assert done.returncode == 0, done.stderr
    from tasks.demo_file import read_demos

    (demo,) = read_demos(tmp_path / "sim.jsonl")
    dataset = minari.load_dataset("teabot/sim-v0")
    episode = dataset[0]
    meta = next(iter(dataset.storage.get_episode_metadata([0])))
    assert meta["outcomes"] == demo.meta["outcomes"] and meta["label"] == demo.label
    assert meta["mistake_step"] is None and meta["mistake_frame"] is None and meta["adversarial"] is False
    assert len(meta["action_end_steps"]) == len(demo.actions) and meta["action_end_steps"][-1] == len(episode.actions)
    assert tuple(episode.observations["state"][-1]) == demo.final_state
    assert len(episode.actions) * 0.02 == pytest.approx(sum(o["sim_time"] for o in demo.meta["outcomes"]), abs=0.05)
