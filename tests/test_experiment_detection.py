"""``teabot experiment detection`` (a small sweep here; the README's table is the full one)."""

from __future__ import annotations

from pathlib import Path

import pytest

from study_checks import read_rows
from teabot.cli import main
from teabot.experiments.detection import COLUMNS, DetectionStudy
from teabot.experiments.study_engine import flag_scores as detection_scores


def test_small_sweep_writes_results_plot_and_table(tmp_path: Path, capsys) -> None:
    out = tmp_path / "det"
    assert main(["experiment", "detection", "--out", str(out), "--seeds", "2", "--first-seed", "500",
                 "--k", "0,3,12,40", "--learners", "rmaxent,rmaxent-auto,rmaxent-paper,maxent"]) == 0
    rows = read_rows(out / "results.csv")
    assert list(rows[0]) == list(COLUMNS)
    assert len(rows) == 2 * 2 * 2 * 3 * 4  # kinds × spreads × seeds × k ≤ 36 × learners
    assert (out / "detection.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    ours = [r for r in rows if r["learner"] == "rmaxent"]
    assert all(r["exact"] == "1" and r["plan_ok"] == "1" for r in ours)
    # without M, a missing ingredient is flagged where the wrong ones disagree; where a whole participant
    # makes it alike, auto lists them as unsure instead (a minority's habit, on the symbols alone)
    assert all(r["exact"] == "1" for r in rows
               if r["learner"] == "rmaxent-auto" and r["kind"] == "missing" and r["spread"] == "random")
    assert all(r["precision"] in ("1.0", "nan") and r["plan_ok"] == "1" for r in rows if r["learner"] == "rmaxent-auto")
    assert all(r["f1"] == "nan" for r in rows if r["k"] == "0")
    assert all(r["exact"] == "0" for r in rows if r["learner"] == "maxent" and r["k"] != "0")
    printed = capsys.readouterr().out
    assert "k=12" in printed and "ex% F1" in printed
    from teabot.experiments.replot import read_results, replot

    again = read_results(out / "results.csv")  # the figure again from the file, as the docs' figures are made
    assert again[0]["k"] == 0 and again[0]["participants"] == 3 and again[0]["learner"] == "rmaxent"
    replot("detection", out / "results.csv", tmp_path / "again.png")
    assert (tmp_path / "again.png").read_bytes() == (out / "detection.png").read_bytes()


def test_scores_of_the_flags() -> None:
    labels = ["adversarial", "correct", "adversarial", "correct"]
    assert detection_scores([0, 1, 0, 1], labels) == {"precision": 1.0, "recall": 1.0, "f1": 1.0, "exact": 1,
                                                      "auc": 1.0}
    half = detection_scores([0, 0, 1, 1], labels)
    assert (half["precision"], half["recall"], half["f1"], half["exact"]) == (0.5, 0.5, 0.5, 0)
    assert detection_scores([1, 1, 1, 1], labels)["f1"] == 0.0
    ranked = detection_scores([0.6, 0.9, 0.7, 0.8], labels)  # nothing flagged, but the wrong ones weigh less
    assert ranked["f1"] == 0.0 and ranked["auc"] == 1.0


def test_cells_are_every_condition_and_learner_in_the_order_of_the_results() -> None:
    from teabot.experiments.study_engine import cells

    study = DetectionStudy(seeds=2, first_seed=7, kinds=("cold",), spreads=("random",), ks=(0, 3, 99),
                           learners=("rmaxent", "maxent"))
    keys = [cell.key for cell in cells(study)]
    assert keys == [("fit", "cold", "random", 0.1, seed, k, name) for seed in (7, 8) for k in (0, 3)
                    for name in ("rmaxent", "maxent")]
    assert study.design("cold", "random", 0.1, 7, 3) == dict(participants=3, trials=12, adversarial=3, kind="cold",
                                                             spread="random", seed=7, hesitation=0.1)
