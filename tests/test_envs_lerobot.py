"""LeRobot export of robot-performed demonstrations (``teabot demos --source sim --lerobot DIR``).

The bad-input checks run everywhere; the round trips need the ``lerobot`` extra
(``pip install -e '.[lerobot]'``, Python >= 3.12) and are skipped, saying so, without it; the
whole command on a study with a mistake (two robot demonstrations, a camera) is slow.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tasks.demonstration import Demonstration, Step

HAVE_LEROBOT = importlib.util.find_spec("lerobot") is not None
NEEDS_LEROBOT = pytest.mark.skipif(
    not HAVE_LEROBOT, reason="the lerobot extra is not installed (pip install -e '.[lerobot]'; lerobot 0.6 needs Python >= 3.12)")


def _cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    return subprocess.run([sys.executable, "-m", "teabot", *args], capture_output=True, text=True, env=env, cwd=cwd)


def _one_line(done: subprocess.CompletedProcess, says: str) -> None:
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1 and says in done.stderr, done.stderr
    assert done.stdout == ""


def test_an_existing_folder_is_refused_without_force_and_nothing_is_touched(tmp_path: Path) -> None:
    target = tmp_path / "tea"
    target.mkdir()
    (target / "keep.txt").write_text("mine")
    done = _cli("demos", "--out", str(tmp_path / "s.jsonl"), "--source", "sim", "--lerobot", str(target))
    _one_line(done, "exists already; pass --force")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tea"] and (target / "keep.txt").read_text() == "mine"


@pytest.mark.parametrize("args, says", [
    (["--lerobot", "{tmp}/tea"], "--lerobot needs --source sim"),
    (["--source", "sim", "--lerobot-camera", "front"], "--lerobot-camera needs --lerobot DIR"),
    (["--source", "sim", "--lerobot", "{tmp}/tea", "--lerobot-camera", "ceiling"], "unknown camera 'ceiling'"),
    (["--source", "sim", "--lerobot", "{tmp}/file.txt"], "exists and is not a folder"),
])
def test_bad_lerobot_options_are_one_line_and_exit_2_before_any_work(tmp_path: Path, args: list, says: str) -> None:
    (tmp_path / "file.txt").write_text("x")
    done = _cli("demos", "--out", str(tmp_path / "s.jsonl"), *(a.format(tmp=tmp_path) for a in args))
    _one_line(done, says)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file.txt"]


def test_check_refuses_the_export_options(tmp_path: Path) -> None:
    (tmp_path / "s.jsonl").write_text("")
    _one_line(_cli("demos", "--check", str(tmp_path / "s.jsonl"), "--lerobot", str(tmp_path / "tea")),
              "go with --out")


@pytest.mark.skipif(HAVE_LEROBOT, reason="lerobot is installed here: the missing-extra message cannot be seen")
def test_without_the_extra_lerobot_is_one_line_that_says_how_to_get_it(tmp_path: Path) -> None:
    done = _cli("demos", "--out", str(tmp_path / "s.jsonl"), "--source", "sim", "--lerobot", str(tmp_path / "tea"))
    _one_line(done, "pip install -e '.[lerobot]'")
    assert list(tmp_path.iterdir()) == []


@NEEDS_LEROBOT
def test_a_name_the_library_refuses_is_one_line_and_nothing_is_written(tmp_path: Path) -> None:
    done = _cli("demos", "--out", str(tmp_path / "s.jsonl"), "--source", "sim", "--lerobot", str(tmp_path / "tea data"))
    _one_line(done, "the library refuses the dataset name 'teabot/tea data'")
    assert list(tmp_path.iterdir()) == []


def _two_hesitations() -> tuple[Demonstration, tuple]:
    from teabot.envs.minari_export import control_episode
    from teabot.envs.scripted import script_episode

    scripted = script_episode(["do_nothing", "do_nothing"], seed=2, observe=True)
    outcomes = [{"action": "do_nothing", "ok": o.ok, "reason": o.reason} for o in scripted.outcomes]
    demo = Demonstration(id="p1-t03", participant="p1", label="adversarial", source="sim",
                         steps=(Step((0,) * 6, "do_nothing"), Step((0,) * 6, "do_nothing")),
                         final_state=scripted.final_state,
                         meta={"trial": 3, "adversary": {"kind": "missing", "left_out": ["add_milk"], "departs_at": 1},
                               "planned_label": "adversarial", "outcomes": outcomes})
    return demo, control_episode(0, demo, scripted, scripted.action_end_ticks)


@NEEDS_LEROBOT
def test_the_ticks_of_a_robot_demonstration_round_trip_through_lerobot(tmp_path: Path) -> None:
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from teabot.envs.lerobot_export import FPS, write_dataset

    demo, (buffer, meta) = _two_hesitations()
    root = tmp_path / "tea"
    writer = write_dataset(root, [demo], [(buffer, meta)])
    assert (writer.episodes, writer.frames) == (1, 100)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tea"]  # no partial or aside folder left
    dataset = LeRobotDataset("teabot/tea", root=root, video_backend="pyav")
    assert (dataset.meta.info.codebase_version, dataset.fps, dataset.num_episodes, dataset.num_frames) == ("v3.0", FPS, 1, 100)
    obs = buffer.observations
    for t in (0, 1, 49, 50, 99):
        frame = dataset[t]
        np.testing.assert_array_equal(frame["observation.state"].numpy(), obs["joint_pos"][t].astype(np.float32))
        np.testing.assert_array_equal(frame["observation.velocity"].numpy(), obs["joint_vel"][t].astype(np.float32))
        np.testing.assert_array_equal(frame["observation.environment_state"].numpy(),
                                      obs["prop_pose"][t].reshape(-1).astype(np.float32))
        np.testing.assert_array_equal(frame["observation.bits"].numpy(), obs["state"][t])
        np.testing.assert_array_equal(frame["action"].numpy(), buffer.actions[t].astype(np.float32))
        assert float(frame["timestamp"]) == pytest.approx(t / FPS)
        assert int(frame["teabot.step"]) == (0 if t < 50 else 1)
        assert bool(frame["next.done"]) == (t == 99)
    episode = dataset.meta.episodes[0]
    assert episode["teabot/demo_id"] == "p1-t03" and episode["teabot/participant"] == "p1" and episode["teabot/trial"] == 3
    assert episode["teabot/adversarial"] is True and episode["teabot/mistake_kind"] == "missing"
    assert json.loads(episode["teabot/left_out"]) == ["add_milk"]
    assert (episode["teabot/mistake_step"], episode["teabot/mistake_frame"]) == (1, 50)  # step 1 began at tick 50
    assert json.loads(episode["teabot/outcomes"]) == demo.meta["outcomes"]
    assert episode["teabot/step_start_frames"] == [0, 50]


@NEEDS_LEROBOT
def test_force_replaces_a_dataset_and_a_failure_loses_nothing(tmp_path: Path) -> None:
    from teabot.envs.lerobot_export import LeRobotExportError, write_dataset

    demo, episode = _two_hesitations()
    root = tmp_path / "tea"
    write_dataset(root, [demo], [episode])
    with pytest.raises(LeRobotExportError, match="exists already"):
        write_dataset(root, [demo], [episode])
    before = sorted(str(p.relative_to(root)) for p in root.rglob("*"))
    with pytest.raises(ValueError, match="do not add up"):  # a broken recording: fails mid-write
        write_dataset(root, [demo], [(episode[0], {**episode[1], "action_end_steps": [50, 90]})], force=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tea"]
    assert sorted(str(p.relative_to(root)) for p in root.rglob("*")) == before
    write_dataset(root, [demo, demo], [episode, episode], force=True)
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    assert LeRobotDataset("teabot/tea", root=root, video_backend="pyav").num_episodes == 2


@pytest.mark.slow
@NEEDS_LEROBOT
def test_teabot_demos_sim_lerobot_round_trips_a_study_with_its_mistake_labelled(tmp_path: Path) -> None:
    """Two robot demonstrations, one forgetting an ingredient; the LeRobot dataset read back
    by the library equals the Minari dataset of the same run, and the labels are the plan's."""
    import minari
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from tasks.demo_file import read_demos

    os.environ["MINARI_DATASETS_PATH"] = str(tmp_path / "minari")
    root = tmp_path / "tea"
    done = _cli("demos", "--out", str(tmp_path / "s.jsonl"), "--participants", "1", "--trials", "2",
                "--adversarial", "1", "--seed", "3", "--source", "sim", "--lerobot", str(root),
                "--minari", "teabot/tea-v0")
    assert done.returncode == 0, done.stderr
    demos = read_demos(tmp_path / "s.jsonl")
    dataset = LeRobotDataset("teabot/tea", root=root, video_backend="pyav")
    reference = minari.load_dataset("teabot/tea-v0")
    assert dataset.num_episodes == len(demos) == 2
    assert sum(dataset.meta.episodes[i]["teabot/adversarial"] for i in range(2)) == 1
    start = 0
    for i, (demo, episode) in enumerate(zip(demos, reference.iterate_episodes())):
        row = dataset.meta.episodes[i]
        ticks = len(episode.actions)
        assert row["length"] == ticks and row["teabot/demo_id"] == demo.id and row["teabot/participant"] == demo.participant
        assert row["teabot/adversarial"] == (demo.label == "adversarial")
        if demo.meta["adversary"]:
            step = row["teabot/mistake_step"]
            assert row["teabot/mistake_kind"] == "missing" and step == demo.meta["adversary"]["departs_at"]
            assert row["teabot/mistake_frame"] == row["teabot/step_start_frames"][step] > 0
            frame = dataset[start + row["teabot/mistake_frame"]]
            assert int(frame["teabot.step"]) == step  # the frame where the mistaken step began
        else:
            assert (row["teabot/mistake_kind"], row["teabot/mistake_step"], row["teabot/mistake_frame"]) == ("", -1, -1)
        assert json.loads(row["teabot/outcomes"]) == demo.meta["outcomes"]
        for t in (0, ticks // 2, ticks - 1):
            frame = dataset[start + t]
            np.testing.assert_array_equal(frame["action"].numpy(), episode.actions[t].astype(np.float32))
            np.testing.assert_array_equal(frame["observation.state"].numpy(),
                                          episode.observations["joint_pos"][t].astype(np.float32))
            np.testing.assert_array_equal(frame["observation.bits"].numpy(), episode.observations["state"][t])
        np.testing.assert_array_equal(dataset[start + ticks - 1]["observation.bits"].numpy(),
                                      episode.observations["state"][ticks - 1])
        start += ticks


@NEEDS_LEROBOT
def test_a_camera_stream_round_trips_as_video(tmp_path: Path) -> None:
    """One hesitation (50 ticks) recorded with the front camera; the decoded frames are the
    rendered ones, up to the video's lossy coding."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from teabot.envs.lerobot_export import write_dataset
    from teabot.envs.minari_export import control_episode
    from teabot.envs.observe import ObservationOptions, Observer
    from teabot.envs.scripted import TickCamera, TickRecorder
    from teabot.run.execution import execute_action
    from teabot.world.env import TeaEnv

    env = TeaEnv(seed=4)
    camera = TickCamera(env, (96, 128))
    recorder = TickRecorder(env, Observer(env.model, ObservationOptions(True, True, "front", (96, 128))), camera)
    outcome = execute_action(env, "do_nothing", None)
    recorder.close()
    camera.close()
    demo = Demonstration(id="p1-t01", participant="p1", label=None, source="sim", steps=(Step((0,) * 6, "do_nothing"),),
                         final_state=env.state(), meta={"outcomes": [{"action": "do_nothing", "ok": outcome.ok}]})
    buffer, meta = control_episode(0, demo, recorder, [recorder.ticks])
    root = tmp_path / "tea"
    write_dataset(root, [demo], [(buffer, meta)], camera="front")
    dataset = LeRobotDataset("teabot/tea", root=root, video_backend="pyav")
    assert dataset.meta.video_keys == ["observation.images.front"] and dataset.num_frames == recorder.ticks == 50
    rendered = buffer.observations["camera"]
    for t in (0, 25, 49):
        decoded = dataset[t]["observation.images.front"].numpy().transpose(1, 2, 0)  # (H, W, 3) in [0, 1]
        assert decoded.shape == (96, 128, 3)
        assert np.abs(decoded - rendered[t] / 255.0).mean() < 0.03, t
