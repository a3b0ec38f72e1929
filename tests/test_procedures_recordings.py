"""Recorded procedures: the recordings file, CaptainCook4D's conversion, and detection on real recordings."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import pytest

from tasks.procedures.recordings import Recording, RecordingsError, read_recordings, write_recordings
from teabot.cli import main
from teabot.experiments.recorded_detection import pooled, run_recorded_detection

ROOT = Path(__file__).resolve().parents[1]
CAPTAINCOOK4D = ROOT / "docs" / "data" / "captaincook4d.csv"


def write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


def test_a_recordings_file_reads_into_one_study_per_activity(tmp_path: Path) -> None:
    recordings = [Recording("a1", "tea", ("boil", "pour", "milk"), False),
                  Recording("b1", "eggs", ("crack", "whisk"), False),
                  Recording("a2", "tea", ("pour", "boil", "milk", "milk"), True, ("order",))]
    write_recordings(tmp_path / "r.csv", recordings)
    studies = read_recordings(tmp_path / "r.csv")
    assert [s.activity for s in studies] == ["tea", "eggs"]
    tea = studies[0]
    assert tea.step_names == ("boil", "milk", "pour") and tea.wrong.tolist() == [False, True]
    assert tea.recordings[1].kinds == ("order",)
    states, actions = tea.arrays()[1]
    assert actions.tolist() == [2, 0, 1, 1] and states.shape == (5, 3)
    assert states[-1].tolist() == [1, 1, 1] and states[1].tolist() == [0, 0, 1]  # "done so far"


@pytest.mark.parametrize(("text", "problem"), [
    ("recording_id,activity,wrong\n", "the header lacks steps"),
    ("recording_id,activity,steps,wrong\n", "no recordings"),
    ("recording_id,activity,steps,wrong\na,t,x y,yes\n", "wrong must be 0, 1 or empty"),
    ("recording_id,activity,steps,wrong\na,t,,0\n", "steps is empty"),
    ("recording_id,activity,steps,wrong\na,t,x,0\na,t,y,1\n", "duplicate recording_id 'a'"),
    ("recording_id,activity,steps,wrong\na,,x,0\n", "activity is empty"),
    ("recording_id,activity,steps,wrong\na b,t,x,0\n", "recording_id 'a b' has spaces"),
    ("recording_id,activity,steps,wrong\na,t,x,0,surplus\n", "more fields than the header"),
])
def test_a_bad_recordings_file_names_its_line_and_problem(tmp_path: Path, text: str, problem: str) -> None:
    with pytest.raises(RecordingsError, match=problem):
        read_recordings(write(tmp_path / "bad.csv", text))


def test_a_file_that_is_not_text_is_a_recordings_error(tmp_path: Path) -> None:
    (tmp_path / "bin.csv").write_bytes(b"recording_id,activity,steps,wrong\n\xff\xfe,t,x,0\n")
    with pytest.raises(RecordingsError, match="not UTF-8"):
        read_recordings(tmp_path / "bin.csv")


def test_captaincook4d_conversion_orders_steps_by_start_and_labels_missing_and_order_errors(tmp_path: Path) -> None:
    header = ('"recording_id","step_id","start_time","end_time","description","has_errors","Preparation Error",'
              '"error_description","Measurement Error","error_description","Order Error","error_description",'
              '"Timing Error","error_description","Technique Error","error_description","Temperature Error",'
              '"error_description","Missing Step","error_description","Other","error_description"\n')

    def row(rec: str, step: str, start: str, order: str = "0", missing: str = "0", technique: str = "0") -> str:
        return (f'"{rec}","{step}","{start}","{start}","Cut, then stir","False","0","None","0","None","{order}","None",'
                f'"0","None","{technique}","None","0","None","{missing}","None","0","None"\n')

    source = write(tmp_path / "error_annotations.csv", header + row("1_7", "3", "7.5") + row("1_7", "1", "2.0")
                   + row("1_10", "3", "None", missing="1") + row("1_10", "1", "4.0")
                   + row("1_11", "1", "9.0", order="1") + row("1_11", "3", "1.0")
                   + row("2_1", "5", "1.0", technique="1"))
    out = tmp_path / "recordings.csv"
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "captaincook4d.py"), str(source), str(out)],
                          capture_output=True, text=True, check=True)
    assert "4 recordings of 2 activities, 2 wrong" in done.stdout
    rows = list(csv.DictReader(out.open()))
    assert [(r["recording_id"], r["activity"], r["steps"], r["wrong"], r["kinds"]) for r in rows] == [
        ("1_7", "1", "1 3", "0", ""), ("1_10", "1", "1", "1", "missing"), ("1_11", "1", "3 1", "1", "order"),
        ("2_1", "2", "5", "0", "")]  # a technique error cannot be seen in the steps' order


def test_the_shipped_captaincook4d_recordings_are_the_datasets_384() -> None:
    studies = read_recordings(CAPTAINCOOK4D)
    assert len(studies) == 24 and sum(len(s.recordings) for s in studies) == 384
    assert sum(int(s.wrong.sum()) for s in studies) == 189
    assert {s.n_steps for s in studies} <= set(range(7, 26))


def test_on_real_recordings_the_default_is_ahead_of_counting_steps() -> None:
    studies = [s for s in read_recordings(CAPTAINCOOK4D) if s.activity in {"2", "3", "4", "7", "12", "18", "27"}]
    summary = {row["method"]: row for row in pooled(studies, run_recorded_detection(studies, ["default", "longest"]))}
    assert summary["default"]["f1"] > summary["longest"]["f1"]
    assert summary["default"]["mean_auroc"] > summary["longest"]["mean_auroc"]


def test_the_recordings_command_writes_its_tables_and_refuses_bad_input(tmp_path: Path, capsys) -> None:
    small = tmp_path / "small.csv"
    lines = CAPTAINCOOK4D.read_text().splitlines()
    write(small, "\n".join([lines[0], *(l for l in lines[1:] if l.split(",")[1] in ("9", "12"))]) + "\n")
    assert main(["experiment", "recordings", str(small), "--out", str(tmp_path / "out"),
                 "--methods", "default,longest"]) == 0
    assert "default" in capsys.readouterr().out
    results = list(csv.DictReader((tmp_path / "out" / "results.csv").open()))
    assert {r["activity"] for r in results} == {"9", "12"} and {r["method"] for r in results} == {"default", "longest"}
    assert (tmp_path / "out" / "summary.csv").is_file()
    for argv, problem in ((["--methods", "ileed"], "unknown method 'ileed'"), ([], "no such file")):
        target = tmp_path / "missing.csv" if problem == "no such file" else small
        assert main(["experiment", "recordings", str(target), "--out", str(tmp_path / "bad"), *argv]) == 2
        assert problem in capsys.readouterr().err
    assert not (tmp_path / "bad").exists()
    only_right = write(tmp_path / "right.csv", "recording_id,activity,steps,wrong\na,t,x y,0\nb,t,y x,0\n")
    assert main(["experiment", "recordings", str(only_right), "--out", str(tmp_path / "bad")]) == 2
    assert "nothing to detect" in capsys.readouterr().err


def test_recordings_that_forget_the_same_step_do_not_vouch_for_each_other() -> None:
    """CaptainCook4D's recipe 26: three recordings end without step 302 (the last), which the other 14 all take;
    under leave-one-out the two of them that are alike vouch for each other, so the least surprising
    set kept them (F1 0.75) until no reading may trust what ``auto`` flags."""
    import learners

    study = next(s for s in read_recordings(CAPTAINCOOK4D) if s.activity == "26")
    wrong = study.wrong
    learner = learners.RMaxEnt(learners.PrecedenceFeatures(study.n_steps), n_trusted=int((~wrong).sum()),
                               detector="support", skip_idle_steps=True, model_termination=True)
    learner.fit(study.arrays())
    assert ((learner.weights_ < 0.5) == wrong).all()
    forgot = {r.id for r in study.recordings if "302" not in r.steps}
    assert forgot == {"26_29", "26_36", "26_136"}
    from learners.demos import stack_demos
    from learners.order_rules import OrderRules
    from learners.support import eliminate, self_surprise

    rules = OrderRules.from_stacked(stack_demos(study.arrays(), study.n_steps), study.n_steps)
    by_elimination = eliminate(rules, int((~wrong).sum()))
    trusted_forgetters = {r.id for r, t in zip(study.recordings, by_elimination) if t and r.id in forgot}
    assert trusted_forgetters == {"26_36", "26_136"}  # the pair that vouch for each other
    assert self_surprise(rules, by_elimination) < self_surprise(rules, ~wrong)  # and J alone prefers them


def test_two_recordings_that_stray_alike_are_found_by_their_departure() -> None:
    """CaptainCook4D's recipe 3: 3_46 and 3_49 take the steps in one wrong order (the same person twice,
    it seems), so under leave-one-out each vouches for the other on every rule, and the searches by the
    worst rule keep one or both. Re-fitting by the departure (every rule counted, a little each) finds
    exactly the seven wrong, and J, which still chooses, prefers that set."""
    import learners
    from learners.demos import stack_demos
    from learners.order_rules import OrderRules
    from learners.support import SEARCHES, self_surprise

    study = next(s for s in read_recordings(CAPTAINCOOK4D) if s.activity == "3")
    wrong, n_trusted = study.wrong, int((~study.wrong).sum())
    rules = OrderRules.from_stacked(stack_demos(study.arrays(), study.n_steps), study.n_steps)
    found = {name: search(rules, n_trusted) for name, search in SEARCHES.items()}
    for name in ("eliminate", "refit"):
        assert {r.id for r, t in zip(study.recordings, found[name]) if t and r.id in {"3_46", "3_49"}}
    assert (~found["refit by departure"] == wrong).all()
    assert self_surprise(rules, found["refit by departure"]) < min(self_surprise(rules, found[n]) for n in ("eliminate", "refit"))
    learner = learners.RMaxEnt(learners.PrecedenceFeatures(study.n_steps), n_trusted=n_trusted,
                               detector="support", skip_idle_steps=True, model_termination=True)
    learner.fit(study.arrays())
    assert ((learner.weights_ < 0.5) == wrong).all()


def test_detect_reads_unlabelled_recordings_and_says_why_it_flags(tmp_path: Path, capsys) -> None:
    import json

    rows = ["recording_id,activity,steps"]
    orders = ["a b c d e", "b a c d e", "a b c e d", "b a c e d", "a b c d e", "b a c d e", "a b c e d", "a b c d"]
    rows += [f"r{i},chores,{order}" for i, order in enumerate(orders)]
    source = write(tmp_path / "chores.csv", "\n".join(rows) + "\n")
    assert main(["detect", str(source)]) == 0
    out = capsys.readouterr().out
    assert "activity chores: 8 recordings of 5 steps: 7 trusted, 1 flagged" in out
    assert "r7" in out and "ends without e" in out
    assert main(["detect", str(source), "--trusted", "6", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)["activities"][0]
    flagged = [r for r in report["recordings"] if r["verdict"] == "flagged"]
    assert report["n_trusted"] == 6 and len(flagged) == 2 and "r7" in {r["id"] for r in flagged}
    assert main(["detect", str(source), "--trusted", "7", "--graph", str(tmp_path / "chores.dot")]) == 0
    dot = (tmp_path / "chores.dot").read_text()
    assert "2 [label=c," in dot and "2 -> 3 [" in dot and "2 -> 4 [" in dot  # c before d and e, by their names
    capsys.readouterr()
    for argv, problem in ((["--trusted", "9"], "has 8 recordings"), (["--trusted", "labels"], "not every recording"),
                          (["--trusted", "x"], "whole number, 'auto' or 'labels'"), (["--activity", "tea"], "no activity 'tea'")):
        assert main(["detect", str(source), *argv]) == 2
        assert problem in capsys.readouterr().err


def test_the_experiment_refuses_unlabelled_recordings(tmp_path: Path, capsys) -> None:
    source = write(tmp_path / "u.csv", "recording_id,activity,steps,wrong\na,t,x y,1\nb,t,y x,\n")
    assert main(["experiment", "recordings", str(source), "--out", str(tmp_path / "out")]) == 2
    assert "teabot detect reads unlabelled recordings" in capsys.readouterr().err
