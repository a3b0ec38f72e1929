"""``teabot learn``, the tea glue (teabot.run.learning) and the correct-action oracle."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tasks import ACTIONS, EMPTY_CUP, TEA_MADE, generate_study, write_demos
from tasks.oracle import correct_actions
from teabot.cli import main
from teabot.run.learning import make_learner, plan_makes_tea, plan_tea, fit_learner


@pytest.fixture(scope="module")
def study_file(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("learn") / "study.jsonl"
    write_demos(path, generate_study(adversarial=6, seed=2))
    return path


def test_learn_json_flags_the_adversarial_demonstrations(study_file: Path, capsys) -> None:
    assert main(["learn", str(study_file), "--trusted", "30", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    demos = {d.id: d for d in generate_study(adversarial=6, seed=2)}
    assert set(report["weights"]) == set(demos)
    assert set(report["flagged"]) == {i for i, d in demos.items() if d.label == "adversarial"}
    assert report["plan"][-1] == "stir" and report["plan_makes_tea"] is True
    assert report["fit_seconds"] > 0 and isinstance(report["objective"], float)


def test_learn_names_the_step_that_makes_each_flagged_demonstration_wrong(tmp_path: Path, capsys) -> None:
    # cold water: the wrong step is pouring before the kettle is hot, wherever each one poured
    path = tmp_path / "cold.jsonl"
    demos = {d.id: d for d in generate_study(adversarial=6, kind="cold", seed=2)}
    write_demos(path, demos.values())
    assert main(["learn", str(path), "--trusted", "30", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert set(report["wrong_steps"]) == set(report["flagged"]) and report["flagged"]
    for demo_id, step in report["wrong_steps"].items():
        assert step["action"] == "add_water" == demos[demo_id].actions[step["index"]]
    assert main(["learn", str(path), "--trusted", "30"]) == 0
    flagged_lines = [line for line in capsys.readouterr().out.splitlines() if "* flagged" in line]
    assert len(flagged_lines) == 6 and all("(add_water)" in line for line in flagged_lines)


def test_learn_draws_the_trusted_task_graph_with_the_edges_the_flagged_broke(tmp_path: Path, capsys) -> None:
    path = tmp_path / "cold.jsonl"
    write_demos(path, generate_study(adversarial=6, kind="cold", seed=2))
    for name in ("task.dot", "task.svg", "task.png"):
        assert main(["learn", str(path), "--trusted", "30", "--json", "--graph", str(tmp_path / name)]) == 0
        report = json.loads(capsys.readouterr().out)
        assert (tmp_path / name).stat().st_size > 0
    # cold water: the kettle before the water is an edge of the correct ones, and every flagged one broke it
    assert ["switch_kettle", "add_water"] in report["task_graph"]["edges"]
    assert {"switch_kettle", "add_water", "add_milk", "add_teabag"} <= set(report["task_graph"]["required"])
    assert set(report["broken_edges"]) == set(report["flagged"])
    assert all(["switch_kettle", "add_water"] in pairs for pairs in report["broken_edges"].values())
    dot = (tmp_path / "task.dot").read_text()
    assert dot.startswith("digraph task") and "broken by" in dot and "add_water" in dot
    assert (tmp_path / "task.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / "task.svg").read_text().lstrip().startswith("<?xml")
    assert not list(tmp_path.glob(".*partial*"))


@pytest.mark.parametrize("graph, message", [
    ("task.pdf", "by the suffix"),
    ("missing/task.dot", "does not exist"),
    (".", "is a folder"),
])
def test_learn_bad_graph_file_exits_2_with_nothing_written(tmp_path: Path, capsys, graph: str, message: str) -> None:
    path = tmp_path / "study.jsonl"
    write_demos(path, generate_study(adversarial=3, seed=2))
    before = set(tmp_path.iterdir())
    assert main(["learn", str(path), "--graph", str(tmp_path / graph)]) == 2
    assert message in capsys.readouterr().err and set(tmp_path.iterdir()) == before


def test_learn_lists_the_unsure_apart_without_m(tmp_path: Path, capsys) -> None:
    # a whole participant forgets the milk every time: without M, on the symbols alone, a habit
    path = tmp_path / "alike.jsonl"
    demos = generate_study(adversarial=12, kind="missing", spread="systematic", seed=310, hesitation=0.1)
    write_demos(path, demos)
    assert main(["learn", str(path), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    wrong = {d.id for d in demos if d.label == "adversarial"}
    assert wrong <= set(report["unsure"]) | set(report["flagged"]) and set(report["flagged"]) <= wrong
    assert all(report["weights"][i] == 0.5 for i in report["unsure"]) and report["plan_makes_tea"]
    assert main(["learn", str(path)]) == 0
    out = capsys.readouterr().out
    assert "? unsure" in out and "unsure (kept, listed apart" in out


@pytest.mark.parametrize("learner", ["maxent", "bc"])
def test_learn_baselines_flag_nothing(study_file: Path, capsys, learner: str) -> None:
    assert main(["learn", str(study_file), "--learner", learner, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["flagged"] == []


def test_learn_text_output(study_file: Path, capsys) -> None:
    assert main(["learn", str(study_file), "--solver", "sqp", "--trusted", "30", "--features", "tpg"]) == 0
    out = capsys.readouterr().out
    assert "p1-t01" in out and "plan from the empty cup: " in out and "flagged" in out


@pytest.mark.parametrize("argv, message", [
    (["--trusted", "0"], "--trusted must be > 0"),
    (["--trusted", "37"], "exceeds the number of demonstrations D = 36"),
    (["--trusted", "many"], "a number or 'auto'"),
])
def test_learn_bad_input_exits_2(study_file: Path, capsys, argv: list[str], message: str) -> None:
    assert main(["learn", str(study_file), *argv]) == 2
    assert message in capsys.readouterr().err


def test_learn_missing_or_bad_file_exits_2(tmp_path: Path, capsys) -> None:
    assert main(["learn", str(tmp_path / "none.jsonl")]) == 2
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"format": "teabot-demo/1"}\n')
    assert main(["learn", str(bad)]) == 2
    assert "bad.jsonl" in capsys.readouterr().err


def test_learn_unknown_learner_is_a_usage_error(tmp_path, capsys) -> None:
    study = tmp_path / "study.jsonl"
    assert main(["demos", "--out", str(study), "--seed", "1"]) == 0
    capsys.readouterr()
    assert main(["learn", str(study), "--learner", "gail"]) == 2
    assert "unknown learner 'gail'" in capsys.readouterr().err


def test_planning_from_correct_demonstrations_makes_tea() -> None:
    demos = generate_study(seed=4)
    for name in ("rmaxent", "maxent"):
        plan = plan_tea(fit_learner(make_learner(name, n_trusted=36), demos))
        assert plan_makes_tea(plan), plan


def test_make_learner_rejects_unknown_names() -> None:
    for kwargs in ({"name": "gail"}, {"name": "rmaxent", "solver": "adam"}, {"name": "maxent", "features": "cnn"}):
        with pytest.raises(ValueError, match="unknown"):
            make_learner(**kwargs)


def test_correct_actions_follow_the_task_rules() -> None:
    assert correct_actions(EMPTY_CUP) == {"switch_kettle", "add_milk", "add_sugar", "add_teabag"}
    assert correct_actions((1, 0, 0, 0, 0, 0)) == {"add_water", "add_milk", "add_sugar", "add_teabag"}
    assert correct_actions((1, 1, 1, 1, 0, 1)) == {"add_teabag"}  # an early stir is no progress
    assert correct_actions((1, 1, 1, 1, 1, 0)) == {"stir"}
    assert correct_actions(TEA_MADE) == frozenset()
    assert all(a in ACTIONS for a in correct_actions((0, 1, 0, 0, 0, 0)))
    with pytest.raises(ValueError):
        correct_actions((0, 1))


def test_every_registered_name_builds_its_learner() -> None:
    """teabot.learner_names holds the names without importing the learners (so that --help stays
    instant): each must build, and the solvers must be R-MaxEnt's own."""
    import learners.rmaxent
    from teabot import learner_names
    from teabot.experiments.contestants import contestant

    assert learner_names.SOLVERS == learners.rmaxent.SOLVERS
    for name in learner_names.LEARNERS:
        for features in learner_names.FEATURES:
            assert hasattr(make_learner(name, n_trusted=3, seed=0, features=features), "fit")
    for name in learner_names.CONTESTANTS:
        assert hasattr(contestant(name, n_demos=6)(2, 0), "fit")


def test_learn_refuses_what_it_would_ignore(tmp_path, capsys) -> None:
    study = tmp_path / "study.jsonl"
    assert main(["demos", "--out", str(study), "--seed", "1"]) == 0
    capsys.readouterr()
    assert main(["learn", str(study), "--learner", "bc", "--trusted", "5"]) == 2
    assert "--trusted is for the learners given M" in capsys.readouterr().err
    assert main(["learn", str(study), "--seed", "-1"]) == 2
    assert "--seed must be >= 0" in capsys.readouterr().err


def test_a_study_file_gets_the_permissions_of_an_ordinary_file(tmp_path) -> None:
    import os
    import stat

    umask = os.umask(0o022)
    try:
        assert main(["demos", "--out", str(tmp_path / "study.jsonl"), "--seed", "1"]) == 0
    finally:
        os.umask(umask)
    assert stat.S_IMODE((tmp_path / "study.jsonl").stat().st_mode) == 0o644


@pytest.mark.parametrize("argv", [
    ["demos", "--out", ""], ["experiment", "detection", "--out", ""], ["render", "--out", " "],
    ["experiment", "adversarial", "--out", ""],
])
def test_an_empty_out_is_refused_not_the_current_folder(argv, capsys) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main(argv)
    assert exit_info.value.code == 2
    assert "empty path" in capsys.readouterr().err


def test_ids_with_control_characters_are_printed_escaped(tmp_path, capsys) -> None:
    import json as json_module

    study = tmp_path / "study.jsonl"
    assert main(["demos", "--out", str(study), "--seed", "1"]) == 0
    lines = study.read_text().splitlines()
    record = json_module.loads(lines[0])
    record["id"], record["participant"] = "evil\n\x1b[31mRED", "p\x1b]0;title\x07"
    study.write_text("\n".join([json_module.dumps(record), *lines[1:]]) + "\n")
    capsys.readouterr()
    assert main(["learn", str(study)]) == 0
    assert main(["demos", "--check", str(study)]) == 0
    printed = capsys.readouterr().out
    assert "\x1b" not in printed and "\x07" not in printed and "'evil\\n\\x1b[31mRED'" in printed


def test_the_command_line_starts_without_the_learners() -> None:
    """Building every subcommand's parser (what ``teabot --help`` and each command's start do)
    loads no learner, scipy or scikit-learn: they cost about a second, which only the commands
    that fit a learner pay."""
    import subprocess
    import sys

    code = ("import sys, teabot.cli; teabot.cli.build_parser(); "
            "print(sorted(m for m in ('learners', 'scipy', 'sklearn') if m in sys.modules))")
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert loaded == "[]"
