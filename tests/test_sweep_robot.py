"""``--source sim``: the robot's demonstrations and episodes are cached by content (a rerun performs
nothing), and an episode is shared only by policies that would have produced it."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from tasks import ACTIONS, plan_study
from tasks.task import transition
from teabot.cli import main
from teabot.experiments import robot_loop
from teabot.experiments.cells import Engine

TINY = ["experiment", "detection", "--source", "sim", "--participants", "1", "--trials", "1", "--k", "0,1",
        "--kinds", "cold", "--spreads", "random", "--seeds", "1", "--learners", "rmaxent", "--workers", "1"]


def test_robot_in_the_loop_and_a_rerun_hits_the_cache(tmp_path: Path, capsys) -> None:
    out = tmp_path / "sim"
    assert main([*TINY, "--out", str(out)]) == 0
    first = capsys.readouterr().err
    assert "2 robot demonstrations performed" in first and "robot episodes" in first
    with (out / "results.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert [row["k"] for row in rows] == ["0", "1"] and all(row["tea_made"] in ("0", "1") for row in rows)
    # one trial, correct at k = 0 and its cold twin at k = 1: the physics labels both
    demos = sorted((out / "sim-cache" / "demos").glob("*.jsonl"))
    assert len(demos) == 2
    results = (out / "results.csv").read_bytes()
    stamps = [path.stat().st_mtime_ns for path in demos]

    assert main([*TINY, "--out", str(out)]) == 0
    again = capsys.readouterr().err
    assert "0 robot demonstrations performed" in again and "robot episodes" not in again
    assert (out / "results.csv").read_bytes() == results
    assert [path.stat().st_mtime_ns for path in demos] == stamps

    assert main([*TINY, "--out", str(tmp_path / "elsewhere"), "--cache", str(out / "sim-cache")]) == 0
    assert "0 robot demonstrations performed" in capsys.readouterr().err
    assert (tmp_path / "elsewhere" / "results.csv").read_bytes() == results


def test_the_content_address_changes_with_anything_a_performance_depends_on() -> None:
    import dataclasses

    trial = plan_study(1, 1, seed=0)[0]
    version = robot_loop.code_version()

    same = robot_loop.trial_hash(trial, version)
    assert same == robot_loop.trial_hash(plan_study(1, 1, seed=0)[0], version)
    for changed in (dataclasses.replace(trial, seed=trial.seed + 1), dataclasses.replace(trial, noise=trial.noise * 2),
                    dataclasses.replace(trial, actions=trial.actions[:-1])):
        assert robot_loop.trial_hash(changed, version) != same
    assert robot_loop.trial_hash(trial, "another-version") != same


# A stand-in for the robot: deterministic, and `add_milk` fails the first time it is tried, so that policies
# that agree on the plan but not on what to do after that failure need episodes of their own.
def _fake_episode(args: tuple) -> dict:
    scene, table, max_attempts = args
    state, queries, tried, steps = (0, 0, 0, 0, 0, 0), [], set(), 0
    while state != (1,) * 6 and steps < 20:
        action = int(table[robot_loop._state_index(state)])
        queries.append(["".join(map(str, state)), action])
        steps += 1
        if ACTIONS[action] == "add_milk" and "add_milk" not in tried:
            tried.add("add_milk")
            continue
        if (state, action) in tried:
            break
        tried.add((state, action))
        state = transition(state, ACTIONS[action])
    return {"scene": scene, "max_attempts": max_attempts, "queries": queries, "tea_made": int(state == (1,) * 6),
            "stop_reason": "", "actions": steps, "failed": 1}


def _table(order: list[str]) -> str:
    """Follow ``order`` from the empty cup (``do_nothing`` everywhere else)."""
    table, state = [str(ACTIONS.index("do_nothing"))] * 64, (0,) * 6
    for action in order:
        table[robot_loop._state_index(state)] = str(ACTIONS.index(action))
        state = transition(state, action)
    return "".join(table)


def test_episodes_are_shared_exactly_by_the_policies_that_would_produce_them(tmp_path: Path,
                                                                             monkeypatch: pytest.MonkeyPatch) -> None:
    ran: list[tuple[int, str]] = []

    def episode(args: tuple) -> dict:
        ran.append(args[:2])
        return _fake_episode(args)

    monkeypatch.setattr(robot_loop, "run_episode", episode)
    order = ["switch_kettle", "add_water", "add_teabag", "add_milk", "add_sugar", "stir"]
    plan_a = _table(order)
    plan_a_elsewhere = plan_a[:-1] + ("5" if plan_a[-1] != "5" else "4")  # differs only in a state never visited
    plan_b = _table(order[:3] + ["add_sugar", "add_milk", "stir"])
    requests = [(0, plan_a), (0, plan_a_elsewhere), (0, plan_b), (1, plan_a)]
    outcomes = robot_loop.closed_loop_outcomes(requests, tmp_path, Engine(), "test")
    # Each policy's episode is its own: the actions it asked for, in its order (add_milk tried twice:
    # the stand-in fails it once), on its own scene; plan_a and its twin share one, nothing else does.
    asked = {request: [ACTIONS[action] for _, action in outcomes[request]["queries"]] for request in requests}
    milk_twice = ["switch_kettle", "add_water", "add_teabag", "add_milk", "add_milk", "add_sugar", "stir"]
    assert asked[(0, plan_a)] == asked[(0, plan_a_elsewhere)] == asked[(1, plan_a)] == milk_twice
    assert asked[(0, plan_b)] == ["switch_kettle", "add_water", "add_teabag", "add_sugar", "add_milk", "add_milk",
                                  "stir"]
    assert [outcomes[request]["scene"] for request in requests] == [0, 0, 0, 1]
    assert all(outcomes[request]["tea_made"] == 1 for request in requests)
    assert len(ran) == 3 and {scene for scene, _ in ran} == {0, 1} and (0, plan_b) in ran
    assert len(list((tmp_path / "episodes").rglob("*.json"))) == 3


@pytest.mark.slow
def test_the_robot_gives_the_same_bytes_in_this_process_and_in_a_pool(tmp_path: Path) -> None:
    """The physics is deterministic across processes: what lets episodes be cached and shared at all."""
    assert TINY[-2:] == ["--workers", "1"]
    sweep = [*TINY[:-2], "--learners", "rmaxent,maxent,bc"]
    assert main([*sweep, "--workers", "1", "--out", str(tmp_path / "serial")]) == 0
    assert main([*sweep, "--workers", "2", "--out", str(tmp_path / "pool")]) == 0
    assert (tmp_path / "serial" / "results.csv").read_bytes() == (tmp_path / "pool" / "results.csv").read_bytes()
    serial = sorted(p.read_bytes() for p in (tmp_path / "serial" / "sim-cache").rglob("*.json*"))
    assert serial == sorted(p.read_bytes() for p in (tmp_path / "pool" / "sim-cache").rglob("*.json*"))
