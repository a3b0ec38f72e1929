"""A learner of one's own, plugged in by ``module:callable`` — the example of docs/learners.md, verbatim."""

from __future__ import annotations

import csv
import json
import re
import sys
from pathlib import Path

import pytest

from teabot.cli import main

DOC = Path(__file__).resolve().parents[1] / "docs" / "learners.md"


@pytest.fixture()
def plugin(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> str:
    """docs/learners.md's example saved as an importable module; its ``module:callable``."""
    code = re.search(r"```python\n(.*?)```", DOC.read_text(), re.S).group(1)
    (tmp_path / "doc_example_learner.py").write_text(code)
    monkeypatch.syspath_prepend(str(tmp_path))
    yield "doc_example_learner:make"
    sys.modules.pop("doc_example_learner", None)


def test_the_example_is_short() -> None:
    code = re.search(r"```python\n(.*?)```", DOC.read_text(), re.S).group(1)
    assert len([line for line in code.splitlines() if line.strip()]) <= 25


def test_plugged_in_learner_runs_in_learn_and_in_the_detection_study(plugin: str, tmp_path: Path, capsys) -> None:
    study = tmp_path / "study.jsonl"
    assert main(["demos", "--out", str(study), "--adversarial", "4", "--seed", "9"]) == 0
    capsys.readouterr()
    assert main(["learn", str(study), "--learner", plugin, "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    wrong = {line["id"] for line in map(json.loads, study.read_text().splitlines()) if line["label"] == "adversarial"}
    assert set(report["flagged"]) == wrong  # missing ingredients: they end elsewhere
    assert report["plan_makes_tea"] and report["objective"] is None and report["fit_seconds"] > 0
    out = tmp_path / "det"
    assert main(["experiment", "detection", "--out", str(out), "--seeds", "1", "--k", "0,6",
                 "--kinds", "missing", "--learners", f"rmaxent,{plugin}"]) == 0
    with (out / "results.csv").open() as handle:
        rows = [row for row in csv.DictReader(handle) if row["learner"] == plugin]
    assert len(rows) == 4 and all(row["exact"] == "1" for row in rows)


@pytest.mark.parametrize("spec, message", [
    ("no_such_module_here:make", "cannot import 'no_such_module_here'"),
    ("json:no_such_name", "json has no callable 'no_such_name'"),
    ("json:dumps", "raised TypeError"),
    ("builtins:dict", "returned dict, which has no fit and no predict_proba"),
    (":make", "module:callable"),
])
def test_a_plugin_that_does_not_load_is_one_line_and_exit_2(spec: str, message: str, tmp_path: Path, capsys) -> None:
    study = tmp_path / "study.jsonl"
    assert main(["demos", "--out", str(study), "--seed", "1"]) == 0
    capsys.readouterr()
    assert main(["learn", str(study), "--learner", spec]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    out = tmp_path / "never"
    assert main(["experiment", "detection", "--out", str(out), "--learners", spec]) == 2
    assert message in capsys.readouterr().err and not out.exists()


def test_plugged_in_learner_and_a_peer_run_in_the_classic_study(plugin: str, tmp_path: Path) -> None:
    out = tmp_path / "classic"
    assert main(["experiment", "classic", "--env", "mountaincar", "--out", str(out), "--seeds", "1",
                 "--adversarial", "0", "--episodes", "1", "--learners", f"itlm,{plugin}"]) == 0
    with (out / "results.csv").open() as handle:
        assert {row["learner"] for row in csv.DictReader(handle)} == {"itlm", plugin}
    assert main(["experiment", "classic", "--env", "mountaincar", "--out", str(tmp_path / "never"),
                 "--learners", "gail"]) == 2
    assert not (tmp_path / "never").exists()
