"""What a reviewer reads in a recording of ``teabot run`` (issue #15), read back from the file:
grasps and forces, where the hands went, what the policy thought, the task state's detail,
the learner, the recording's identity and the camera."""

from __future__ import annotations

import contextlib
import io
import json
import math
import shutil
import sys
import subprocess
from importlib import metadata
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest

from tasks.task import ACTIONS
from teabot.cli import main
from teabot.recording import entity_values, recording_properties, recording_summary

RERUN = shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))  # the viewer beside this Python


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    """``teabot run --seed 0`` (the README's main job): its recording and its report."""
    out = tmp_path_factory.mktemp("run")
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["run", "--seed", "0", "--out", str(out)]) == 0
    return out / "episode.rrd", json.loads((out / "report.json").read_text())


def engaged_intervals(path: Path, weld: str) -> list[tuple[float, float]]:
    """The (start, end) simulated times during which a grasp weld was engaged."""
    changes = entity_values(path, f"/grasp/{weld}", "StateChange:state")
    intervals, start = [], None
    for t, (state,) in changes:
        if state == "engaged" and start is None:
            start = t
        elif state == "released" and start is not None:
            intervals.append((start, t))
            start = None
    return intervals


def latest(rows: list[tuple[float | None, Any]], t: float) -> Any:
    """The value of time-ordered ``rows`` in force at ``t`` (latest-at, as the viewer shows it)."""
    before = [value for time, value in rows if time is not None and time <= t + 1e-9]
    return before[-1]


def test_the_recording_verifies(run: tuple[Path, dict[str, Any]]) -> None:
    result = subprocess.run([RERUN, "rrd", "verify", str(run[0])], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr


def test_a_held_kettle_has_finger_contacts_with_positive_force(run: tuple[Path, dict[str, Any]]) -> None:
    path, _ = run
    held = engaged_intervals(path, "grasp_r_kettle")
    assert len(held) == 1, held  # add_water takes the kettle once and sets it back
    start, end = held[0]
    assert end - start > 3.0
    forces = [(t, f) for t, (f,) in entity_values(path, "/contacts/finger_force/right", "Scalars:scalars")]
    while_held = [f for t, f in forces if start + 0.2 <= t <= end - 0.2]
    assert while_held and min(while_held) > 1.0, min(while_held)  # N: the two fingers squeeze
    assert max(while_held) <= 2 * 20.0 * 1.5  # 20 N a finger, and the weight it carries
    idle = [f for t, f in forces if t < 1.0]
    assert idle and max(idle) == 0.0  # before any action no finger touches anything
    points = entity_values(path, "/world/contacts/fingers", "Points3D:positions")
    kettle = entity_values(path, "/world/kettle", "Transform3D:translation")
    middle = (start + end) / 2
    contacts = np.asarray(latest(points, middle))
    assert len(contacts) >= 2  # both fingers
    assert np.max(np.linalg.norm(contacts - np.asarray(latest(kettle, middle)[0]), axis=1)) < 0.2
    arrows = np.asarray(latest(entity_values(path, "/world/contacts/finger_forces", "Arrows3D:vectors"), middle))
    assert arrows.shape == contacts.shape and np.linalg.norm(arrows, axis=1).max() > 0


def test_every_weld_lane_starts_released_and_the_held_props_are_the_ones_handled(run: tuple[Path, dict[str, Any]]) -> None:
    path, _ = run
    summary = recording_summary(path)
    welds = [entity for entity in summary if entity.startswith("/grasp/")]
    assert len(welds) == 14  # two hands x (kettle, milk jug, teabag, spoon, three cubes)
    for weld in welds:
        assert entity_values(path, weld, "StateChange:state")[0][1] == ["released"]
    used = {weld.removeprefix("/grasp/") for weld in welds if engaged_intervals(path, weld.removeprefix("/grasp/"))}
    assert {"grasp_r_kettle", "grasp_l_milk_jug", "grasp_r_teabag", "grasp_l_spoon"} <= used


def test_the_pi_bars_sum_to_one_and_the_chosen_action_is_the_executed_one(run: tuple[Path, dict[str, Any]]) -> None:
    path, report = run
    bars = entity_values(path, "/decisions/policy", "BarChart:values")
    executed = [step["action"] for step in report["executed"]]
    assert len(bars) == len(executed)
    for _, (bar,) in bars:
        values = np.asarray(bar["buffer"])
        assert values.shape == (len(ACTIONS),) and np.all(values >= 0)
        assert math.isclose(values.sum(), 1.0, abs_tol=1e-9)
    chosen = [value[0] for _, value in entity_values(path, "/decisions/chosen", "StateChange:state")]
    assert chosen == executed
    for (_, (bar,)), action in zip(bars, executed):
        assert ACTIONS[int(np.argmax(bar["buffer"]))] == action
    plan = entity_values(path, "/decisions/plan", "TextDocument:text")[0][1][0]
    assert all(f"`{action}`" in plan for action in report["plan"]) and "makes tea" in plan


def test_the_tcp_trail_ends_where_the_hand_is(run: tuple[Path, dict[str, Any]]) -> None:
    path, report = run
    tcp_in_hand = np.array([0.0, 0.0, 0.13])  # site tcp_r in the frame of gripper_r_base (assets/yumi.xml)
    translations = entity_values(path, "/world/gripper_r_base", "Transform3D:translation")
    quaternions = entity_values(path, "/world/gripper_r_base", "Transform3D:quaternion")
    trails = entity_values(path, "/world/tcp/right/trail", "LineStrips3D:strips")
    assert len(trails) > 100
    for t, (strip,) in trails[:: max(len(trails) // 25, 1)] + trails[-1:]:
        x, y, z, w = latest(quaternions, t)[0]
        rotation = np.array([
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ])
        hand = np.asarray(latest(translations, t)[0]) + rotation @ tcp_in_hand
        assert np.linalg.norm(np.asarray(strip[-1]) - hand) < 1e-3, t
    end = sum(step["sim_time"] for step in report["executed"])
    assert trails[-1][0] == pytest.approx(end, abs=0.03)  # the last trail is the episode's end


def test_waypoints_are_reached_and_the_servos_track_their_targets(run: tuple[Path, dict[str, Any]]) -> None:
    path, _ = run
    trail_points = np.concatenate([np.asarray(s[0]) for _, s in entity_values(path, "/world/tcp/right/trail",
                                                                              "LineStrips3D:strips")])
    waypoints = [np.asarray(w) for _, w in entity_values(path, "/world/tcp/right/waypoints", "Points3D:positions")]
    goals = np.concatenate([w for w in waypoints if len(w)])
    assert len(goals) >= 10
    reached = np.min(np.linalg.norm(goals[:, None] - trail_points[None], axis=2), axis=1)
    assert np.median(reached) < 0.01  # m: the hand went where it was sent
    targets = entity_values(path, "/world/tcp/right/ik_target", "Points3D:positions")
    assert len(targets) > 50
    commanded = np.array([v for _, v in entity_values(path, "/robot/commanded/right", "Scalars:scalars")])
    error = np.array([v for _, v in entity_values(path, "/robot/tracking_error/right", "Scalars:scalars")])
    measured = np.array([v for _, v in entity_values(path, "/robot/joints/right", "Scalars:scalars")])
    assert commanded.shape == error.shape == measured.shape and commanded.shape[1] == 7
    assert np.allclose(commanded - error, measured, atol=1e-6)
    assert np.median(np.abs(error)) < 0.01 and np.abs(error).max() < 0.5  # rad


def test_the_task_state_detail_follows_the_physics(run: tuple[Path, dict[str, Any]]) -> None:
    path, _ = run
    liquid = [(t, v) for t, v in entity_values(path, "/state/cup_liquid", "Scalars:scalars")]
    water, milk, water_threshold, milk_threshold = np.array([v for _, v in liquid]).T
    assert water[0] == 0.0 and milk[0] == 0.0
    assert 25.0 <= water_threshold[0] < 30.0 and 25.0 <= milk_threshold[0] < 30.0
    water_on = entity_values(path, "/state/bits/cup_water", "StateChange:state")[-1][0]  # when cup_water became 1
    share_then = [w for (t, _), w in zip(liquid, water) if t >= water_on][0]
    assert share_then >= water_threshold[0] and water[-1] >= water_threshold[0] and milk[-1] >= milk_threshold[0]
    heater = [v[0] for _, v in entity_values(path, "/state/kettle/heater", "StateChange:state")]
    switch = [v[0] for _, v in entity_values(path, "/state/kettle/switch", "StateChange:state")]
    assert heater == ["off", "on", "off"] and switch == ["released", "pressed", "released"]
    turns = np.array([v for _, v in entity_values(path, "/state/stirring", "Scalars:scalars")])
    assert turns[0, 0] == 0.0 and turns[-1, 0] >= 1.0 and np.all(turns[:, 1] == 1.0)


def test_the_learner_bars_are_labelled_and_coloured_and_the_table_lists_the_demonstrations(
    run: tuple[Path, dict[str, Any]],
) -> None:
    path, report = run
    ids = list(report["weights"])
    labels = entity_values(path, "/learner/weight_bars", "Boxes2D:labels")[0][1]
    assert [label.removesuffix(" ⚑") for label in labels] == ids
    assert [label.endswith("⚑") for label in labels] == [demo in report["flagged"] for demo in ids]
    colours = entity_values(path, "/learner/weight_bars", "Boxes2D:colors")[0][1]
    adversarial = set(report["adversarial_ids"])
    assert len({c for c, demo in zip(colours, ids) if demo in adversarial}) == 1
    assert {c for c, demo in zip(colours, ids) if demo in adversarial}.isdisjoint(
        {c for c, demo in zip(colours, ids) if demo not in adversarial})
    table = entity_values(path, "/learner/summary", "TextDocument:text")[0][1][0]
    rows = [line for line in table.splitlines()[2:]]
    assert len(rows) == len(ids)
    for row, demo in zip(rows, ids):
        cells = [cell.strip() for cell in row.strip("|").split("|")]
        assert cells[1] == demo and cells[2] == demo.split("-")[0] and "→" in cells[3]
        assert float(cells[4]) == pytest.approx(report["weights"][demo], abs=5e-4)


def test_the_task_the_trusted_agree_on_is_in_the_graph_view_with_the_edges_the_flagged_broke(
    run: tuple[Path, dict[str, Any]],
) -> None:
    path, report = run
    nodes = entity_values(path, "/learner/task_graph", "GraphNodes:node_ids")[0][1]
    edges = {(e["first"], e["second"]) for e in entity_values(path, "/learner/task_graph", "GraphEdges:edges")[0][1]}
    assert set(nodes) <= set(ACTIONS) and {"switch_kettle", "add_water", "stir"} <= set(nodes)
    assert ("switch_kettle", "add_water") in edges and ("add_water", "stir") in edges
    assert all(a in nodes and b in nodes for a, b in edges)
    broken = {(e["first"], e["second"]) for e in entity_values(path, "/learner/broken_edges", "GraphEdges:edges")[0][1]}
    assert broken and broken <= edges
    table = entity_values(path, "/learner/broken_edges/who", "TextDocument:text")[0][1][0]
    who = {demo.strip() for line in table.splitlines()[2:] for demo in line.strip("|").split("|")[1].split(",")}
    assert who == set(report["flagged"])  # each flagged one leaves an ingredient out before the stir


def test_the_recording_is_named_and_carries_the_run_metadata(run: tuple[Path, dict[str, Any]]) -> None:
    properties = recording_properties(run[0])
    assert properties["name"] == "run seed 0 rmaxent"
    assert properties["seed"] == 0 and properties["learner"] == "rmaxent" and properties["M"] == "24"
    assert properties["participants"] == 3 and properties["trials"] == 12 and properties["adversarial"] == 12
    assert properties["teabot_version"] and properties["command"] == "teabot run"
    assert properties["mujoco"] == mujoco.__version__  # the versions group: which physics it shows
    assert properties["mink"] == metadata.version("mink") and properties["rerun_sdk"] == metadata.version("rerun-sdk")
    head = subprocess.run(["git", "-C", str(Path(__file__).parent), "rev-parse", "HEAD"], capture_output=True, text=True)
    if head.returncode == 0:  # a checkout: the revision is read from its files, and must be git's
        assert properties["git_revision"] == head.stdout.strip()[:12]


def test_the_camera_has_a_pinhole_and_films_faster_while_something_falls(run: tuple[Path, dict[str, Any]]) -> None:
    path, _ = run
    summary = recording_summary(path)
    assert "Pinhole:image_from_camera" in summary["/world/camera"]
    times = np.array([t for t, _ in entity_values(path, "/world/camera", "EncodedImage:media_type")])
    gaps = np.diff(times)
    assert np.isclose(gaps, 0.2, atol=0.03).sum() >= 5  # fast frames (5 Hz) in the pours and drops
    assert np.isclose(gaps, 4.0, atol=0.1).sum() >= 3  # and a frame every 4 s elsewhere


def test_a_sim_demonstration_is_named_by_its_id_and_has_no_learner(tmp_path: Path) -> None:
    from tasks.study import Trial
    from teabot.run.sim_demonstrations import simulate_study

    trial = Trial("p9-t01", "p9", ("do_nothing",), 0.0, 3, "correct", {})
    simulate_study([trial], record_dir=tmp_path)
    path = tmp_path / "p9-t01.rrd"
    properties = recording_properties(path)
    assert properties["name"] == "demonstration p9-t01" and properties["demonstration"] == "p9-t01"
    assert not [entity for entity in recording_summary(path) if entity.startswith(("/learner", "/decisions"))]


def test_a_retry_is_logged_with_the_reason_the_last_try_failed(tmp_path: Path) -> None:
    from types import SimpleNamespace

    from teabot.recording import Recorder
    from teabot.world.env import TeaEnv

    env = TeaEnv(seed=0)
    failed = SimpleNamespace(ok=False, reason="not_poured", detail="3 of 40 particles reached the cup",
                             state_after=(0,) * 6, sim_time=1.0)
    with Recorder(tmp_path / "retry.rrd", env, camera_hz=0) as recorder:
        recorder.action_started("add_water")
        env.step(25)
        recorder.action_finished("add_water", failed)
        recorder.action_started("add_water", attempt=2)
    lines = [v[0] for _, v in entity_values(tmp_path / "retry.rrd", "/decisions/log", "TextLog:text")]
    assert lines == ["retry add_water (attempt 2): the last try failed, not_poured: 3 of 40 particles reached the cup"]
    levels = [v[0] for _, v in entity_values(tmp_path / "retry.rrd", "/decisions/log", "TextLog:level")]
    assert levels == ["WARN"]


def test_the_contact_roles_are_the_collision_monitors_and_the_grasps() -> None:
    # Fingers are the grasp layer's (teabot.robot.grasp), links those the motion layer stops on
    # (teabot.robot.motion.collisions), props every geom of a prop's body tree.
    from teabot.recording.contacts import FINGER_L, FINGER_R, LINK, NONE, PROP, geom_roles
    from teabot.robot.grasp import finger_geoms
    from teabot.robot.motion.collisions import LINK_L, LINK_R, geom_owners
    from teabot.world.env import TeaEnv

    model = TeaEnv(seed=0).model
    roles = geom_roles(model)
    owners = geom_owners(model)
    assert set(np.flatnonzero(roles == LINK)) == set(np.flatnonzero((owners == LINK_L) | (owners == LINK_R)))
    for arm, role in (("l", FINGER_L), ("r", FINGER_R)):
        assert set(np.flatnonzero(roles == role)) == set(np.concatenate(finger_geoms(model, arm)).tolist())
    kettle = {g for g in range(model.ngeom) if model.body(int(model.geom_bodyid[g])).name.startswith("kettle")}
    assert kettle and all(roles[g] == PROP for g in kettle)
    assert roles[model.geom("floor").id] == NONE and (roles == PROP).sum() > 20
