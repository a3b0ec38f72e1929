"""``teabot run`` end to end on the simulated YuMi: the tea made, a retry, a hopeless action.

The main job runs in-process (``teabot.cli.main``): the symbolic study, the learner, the
plan, the closed loop on the physics, the report and the recording — once in full for
seed 0 (fast suite), once with the milk gone (it stops early), and once with a retry
(slow; the fast suite retries a single primitive with the executor alone). The
perturbations are physical (a prop moved where no arm reaches, the milk tipped out of the
jug) and are applied between primitives, never inside one.
"""

from __future__ import annotations

import contextlib
import io
import json
import shutil
import sys
import subprocess
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest

from tasks.task import BITS, TEA_MADE
from teabot.cli import EXIT_FAILED, EXIT_OK, main
from teabot.recording import recording_summary

RERUN = shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))  # the viewer beside this Python


def teabot_run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, dict[str, Any]]:
    """Exit code, printed output and report of ``teabot run argv`` (``--out`` is in argv)."""
    code = main(["run", *argv])
    out = Path(argv[argv.index("--out") + 1])
    return code, capsys.readouterr().out, json.loads((out / "report.json").read_text())


def free_joint(env: Any, body: str) -> tuple[int, int]:
    joint = env.model.body_jntadr[env.model.body(body).id]
    return int(env.model.jnt_qposadr[joint]), int(env.model.jnt_dofadr[joint])


def place(env: Any, body: str, qpos: np.ndarray) -> None:
    """Set a free body's pose (7 numbers) at rest."""
    address, dof = free_joint(env, body)
    env.data.qpos[address : address + 7] = qpos
    env.data.qvel[dof : dof + 6] = 0.0
    mujoco.mj_forward(env.model, env.data)


def on_the_floor(env: Any, index: int = 0) -> np.ndarray:
    """A pose on the floor, 1.5 m to the side: out of every arm's reach."""
    floor_z = env.data.geom_xpos[env.model.geom("floor").id][2]
    return np.array([1.5 + 0.03 * index, 1.5, floor_z + 0.03, 1.0, 0.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def seed0_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[int, str, dict[str, Any], Path]:
    """The README's main job, run once for the tests below (capsys is per test, so stdout by hand)."""
    out = tmp_path_factory.mktemp("run") / "demo"
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        code = main(["run", "--seed", "0", "--out", str(out)])
    report = json.loads((out / "report.json").read_text())
    return code, buffer.getvalue(), report, out


def test_seed_0_makes_tea_and_distrusts_exactly_the_adversaries(seed0_run: tuple[int, str, dict[str, Any], Path]) -> None:
    code, printed, report, _ = seed0_run
    assert code == EXIT_OK, printed
    assert report["success"] is True and report["final_state"] == list(TEA_MADE)
    assert report["water_temperature"] is not None and report["water_temperature"] > 60.0
    assert len(report["adversarial_ids"]) == 12
    assert sorted(report["flagged"]) == sorted(report["adversarial_ids"])
    assert report["plan_makes_tea"] is True
    assert [step["action"] for step in report["executed"] if step["ok"]][-1] == "stir"
    for key in ("generate", "fit", "plan", "execute", "record"):
        assert report["timings"][key] >= 0.0
    assert report["versions"]["mujoco"] == mujoco.__version__  # which physics the result came from
    assert report["versions"]["mink"] != "absent" and report["versions"]["rerun-sdk"] != "absent"
    assert "TEA MADE" in printed and "exactly the adversarial ones" in printed


def test_seed_0_recording_is_valid_and_holds_the_episode(seed0_run: tuple[int, str, dict[str, Any], Path]) -> None:
    _, _, report, out = seed0_run
    path = out / "episode.rrd"
    assert report["recording"] == {"path": str(path), "complete": True, "error": None}
    result = subprocess.run([RERUN, "rrd", "verify", str(path)], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    summary = recording_summary(path)
    for body in ("cup", "kettle", "milk_jug", "teabag", "spoon", "gripper_l_base", "gripper_r_base"):
        assert summary[f"/world/{body}"]["Transform3D:translation"] >= 1
    # A body is logged only when it moved: the sugar bowl (the hand takes cubes out of it)
    # costs a few rows, a hand hundreds.
    hand = summary["/world/gripper_l_base"]["Transform3D:translation"]
    assert summary["/world/sugar_bowl"]["Transform3D:translation"] < 0.1 * hand
    for entity in ("/robot/joints/left", "/robot/joints/right", "/robot/gripper_opening"):
        assert "Scalars:scalars" in summary[entity]
    assert {f"/state/bits/{bit}" for bit in BITS} <= set(summary)
    assert summary["/action/current"]["StateChange:state"] == 2 * len(report["executed"])
    assert summary["/action/log"]["TextLog:text"] == 2 * len(report["executed"]) + 1  # + the verdict
    assert "BarChart:values" in summary["/learner/weights"]
    assert summary["/world/camera"]["EncodedImage:blob"] >= 10
    assert "Scalars:scalars" in summary["/state/temperature/kettle"]
    assert "Scalars:scalars" in summary["/state/temperature/cup"]  # water was poured


def teabag_moved_once(base: type) -> type:
    """``base`` (a TeaEnv class) in which someone takes the teabag away just before the first
    ``add_teabag`` and puts it back where it was once that attempt has failed."""

    class TeabagMovedOnce(base):  # type: ignore[misc, valid-type]
        moved = False

        def execute(self, action: str, noise: Any = None) -> Any:
            if action != "add_teabag" or self.moved:
                return super().execute(action, noise)
            self.moved = True
            address, _ = free_joint(self, "teabag")
            where = self.data.qpos[address : address + 7].copy()
            place(self, "teabag", on_the_floor(self))
            outcome = super().execute(action, noise)
            place(self, "teabag", where)
            return outcome

    return TeabagMovedOnce


def test_the_closed_loop_retries_a_grasp_whose_object_was_taken_away() -> None:
    from teabot.run.closed_loop import ClosedLoopExecutor
    from teabot.world.env import TeaEnv

    env = teabag_moved_once(TeaEnv)(seed=0)
    episode = ClosedLoopExecutor(lambda state: "add_teabag", max_steps=2).run(env)
    first, second = episode.steps
    assert (first.attempt, first.outcome.ok, first.outcome.state_after) == (1, False, (0, 0, 0, 0, 0, 0))
    assert second.attempt == 2 and second.outcome.state_before == (0, 0, 0, 0, 0, 0)
    assert episode.final_state == env.state() == (0, 0, 0, 0, 1, 0)


@pytest.mark.slow
def test_a_teabag_out_of_reach_once_is_retried_and_the_tea_still_made(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import teabot.world.env

    monkeypatch.setattr(teabot.world.env, "TeaEnv", teabag_moved_once(teabot.world.env.TeaEnv))
    code, printed, report = teabot_run(["--seed", "0", "--no-record", "--out", str(tmp_path / "retry")], capsys)
    teabag = [step for step in report["executed"] if step["action"] == "add_teabag"]
    assert teabag[0]["attempt"] == 1 and not teabag[0]["ok"], printed
    assert teabag[0]["state_after"][BITS.index("cup_teabag")] == 0
    # The retry starts from the state the physics reports and finds the teabag back in place.
    assert [step["attempt"] for step in teabag[1:2]] == [2], printed
    assert teabag[-1]["state_after"][BITS.index("cup_teabag")] == 1
    assert code == EXIT_OK and report["success"] is True, printed
    assert "add_teabag (attempt 2)" in printed


def test_milk_that_is_gone_ends_in_a_clear_failure_with_report_and_recording(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import teabot.world.env

    class EmptyMilkJug(teabot.world.env.TeaEnv):
        """The milk was tipped out before the episode: its particles lie on the floor."""

        def reset(self, seed: int | None = None) -> None:
            super().reset(seed)
            for i, body in enumerate(self.readout.milk):
                place(self, self.model.body(int(body)).name, on_the_floor(self, i))

    monkeypatch.setattr(teabot.world.env, "TeaEnv", EmptyMilkJug)
    out = tmp_path / "no-milk"
    code, printed, report = teabot_run(["--seed", "0", "--max-attempts", "2", "--out", str(out)], capsys)
    assert code == EXIT_FAILED
    assert report["success"] is False and report["final_state"][BITS.index("cup_milk")] == 0
    milk = [step for step in report["executed"] if step["action"] == "add_milk"]
    assert [step["attempt"] for step in milk] == [1, 2] and not any(step["ok"] for step in milk)
    assert report["stop_reason"].startswith("gave up: add_milk tried 2 times")
    assert "NO TEA" in printed and "gave up: add_milk" in printed
    summary = recording_summary(out / "episode.rrd")
    assert summary["/action/log"]["TextLog:text"] == 2 * len(report["executed"]) + 1  # + the verdict
