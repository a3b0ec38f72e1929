"""A recording of the real scene: written without a viewer, accepted by ``rerun rrd verify``,
and holding what the viewer needs (read back with the SDK)."""

from __future__ import annotations

import shutil
import sys
import subprocess
from pathlib import Path

import numpy as np
import pytest

from tasks.task import BITS
from teabot.recording import DeferredCamera, Recorder, recording_summary

RERUN = shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))  # the viewer beside this Python


def state_changes(path: Path, entity: str) -> list[str]:
    """The values logged to a ``StateChange`` entity, in file order."""
    from rerun.chunk import RrdReader

    values: list[str] = []
    for chunk in RrdReader(path).store().stream():
        batch = chunk.to_record_batch()
        if chunk.entity_path == entity and "StateChange:state" in batch.schema.names:
            values += [v[0] for v in batch.column("StateChange:state").to_pylist() if v]
    return values


def verify(path: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([RERUN, "rrd", "verify", str(path)], capture_output=True, text=True, timeout=120)


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Recorder, object]:
    """Two seconds of settling, then the kettle switched on and boiled, recorded."""
    from teabot.primitives import Robot
    from teabot.world.env import TeaEnv

    path = tmp_path_factory.mktemp("recording") / "kettle.rrd"
    env = TeaEnv(seed=0)
    robot = Robot(env)  # the recorder draws its motion layer's IK targets
    with Recorder(path, env, camera_hz=5.0) as recorder:
        recorder.log_weights(["p1-t01", "p1-t02"], [1.0, 0.0], flagged=["p1-t02"], labels=["correct", "adversarial"])
        env.step(100)
        recorder.action_started("switch_kettle")
        outcome = robot.execute("switch_kettle")
        recorder.action_finished("switch_kettle", outcome)
    assert outcome.ok, outcome
    return path, recorder, env


def test_the_file_is_complete_and_rerun_accepts_it(recorded: tuple[Path, Recorder, object]) -> None:
    path, recorder, _ = recorded
    assert path.is_file() and not recorder.partial_path.exists()
    result = verify(path)
    assert result.returncode == 0, result.stdout + result.stderr


def test_geometry_is_static_and_poses_are_per_body(recorded: tuple[Path, Recorder, object]) -> None:
    path, _, env = recorded
    summary = recording_summary(path)
    for body in ("cup", "kettle", "milk_jug", "sugar_bowl", "teabag", "spoon"):
        geometry = [e for e in summary if e.startswith(f"/world/{body}/")]
        assert geometry, f"no geometry for {body}"
        assert f"/world/{body}" in summary and "Transform3D:translation" in summary[f"/world/{body}"]
    # The world body's own geoms (table, floor) are drawn once under world/fixed, at rest.
    assert "Boxes3D:half_sizes" in summary["/world/fixed/boxes"]
    assert summary["/world/fixed"]["Transform3D:translation"] == 1
    # The hand that pressed the switch moved all along: a pose per sample (25 Hz).
    hand = summary["/world/gripper_r_base"]["Transform3D:translation"]
    assert hand >= 0.8 * 25 * env.sim_time


def test_joints_bits_action_weights_and_camera_are_there(recorded: tuple[Path, Recorder, object]) -> None:
    path, _, env = recorded
    summary = recording_summary(path)
    for entity in ("/robot/joints/left", "/robot/joints/right", "/robot/gripper_opening"):
        assert summary[entity]["Scalars:scalars"] > 25 * env.sim_time * 0.8
    assert {f"/state/bits/{bit}" for bit in BITS} <= set(summary)
    assert summary["/action/log"]["TextLog:text"] == 2
    assert "BarChart:values" in summary["/learner/weights"]
    assert "TextDocument:text" in summary["/learner/summary"]
    assert summary["/world/camera"]["EncodedImage:blob"] >= int(5 * env.sim_time * 0.9)
    # The kettle heats from the start; the cup holds no water, so it has no temperature.
    assert summary["/state/temperature/kettle"]["Scalars:scalars"] >= int(5 * env.sim_time * 0.9)
    assert "/state/temperature/cup" not in summary


def test_the_bits_follow_the_physics(recorded: tuple[Path, Recorder, object]) -> None:
    path, _, _ = recorded
    assert state_changes(path, "/state/bits/water_hot") == ["0", "1"]
    assert state_changes(path, "/state/bits/cup_water") == ["0"]
    assert state_changes(path, "/action/current") == ["switch_kettle", "idle"]


def test_the_lanes_are_styled(recorded: tuple[Path, Recorder, object]) -> None:
    summary = recording_summary(recorded[0])
    for entity in ("/state/bits/water_hot", "/action/current"):
        assert "StateConfiguration:values" in summary[entity]


def test_a_frame_drawn_at_close_is_the_picture_of_the_live_scene() -> None:
    # Frames are kept as joint positions and rendered later, by the writer process from its
    # pickled copy of the model; each must be exactly what rendering the live data at that
    # moment would have shown.
    import pickle

    import mujoco

    from teabot.world.env import TeaEnv

    env = TeaEnv(seed=1)
    live_camera = DeferredCamera(env.model, None, (120, 160), jpeg_quality=80)
    camera = DeferredCamera(pickle.loads(pickle.dumps(env.model)), None, (120, 160), jpeg_quality=80)
    shoulder = env.model.joint("yumi_joint_1_r").qposadr[0]
    live = []
    for turn in range(3):
        env.data.qpos[shoulder] += 0.4  # swing the right arm, so that every picture differs
        env.step(10)
        mujoco.mj_forward(env.model, env.data)
        live.append((env.sim_time, live_camera.render(env.data).copy()))
        camera.take(env.sim_time, env.data)
    drawn = list(camera.pictures())
    camera.close()
    live_camera.close()
    assert [t for t, _ in drawn] == [t for t, _ in live] and camera.frames == []
    assert not np.array_equal(live[0][1], live[1][1]) and not np.array_equal(live[1][1], live[2][1])
    for (_, picture), (_, expected) in zip(drawn, live):
        assert np.array_equal(picture, expected)


def test_a_recording_into_a_missing_folder_is_refused(tmp_path: Path, recorded: tuple[Path, Recorder, object]) -> None:
    with pytest.raises(ValueError, match="does not exist"):
        Recorder(tmp_path / "nowhere" / "x.rrd", recorded[2])


def test_an_unknown_camera_is_refused_before_any_file_is_written(
    tmp_path: Path, recorded: tuple[Path, Recorder, object]
) -> None:
    with pytest.raises(ValueError, match="no camera named 'selfie'"):
        Recorder(tmp_path / "x.rrd", recorded[2], camera="selfie")
    assert list(tmp_path.iterdir()) == []


def test_an_interrupted_episode_leaves_a_partial_recording_not_a_complete_looking_one(tmp_path: Path) -> None:
    from teabot.world.env import TeaEnv

    path = tmp_path / "episode.rrd"
    env = TeaEnv(seed=0)
    with pytest.raises(KeyboardInterrupt):
        with Recorder(path, env, camera_hz=0) as recorder:
            env.step(50)
            raise KeyboardInterrupt
    assert not path.exists() and recorder.partial_path.is_file()
    assert recorder.close() == recorder.partial_path  # closing again changes nothing
    assert "/state/bits/water_hot" in recording_summary(recorder.partial_path)  # readable, the last state in it
