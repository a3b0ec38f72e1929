"""``teabot experiment adversarial`` (fast: a coarse sweep; the full one is slow)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from study_checks import read_rows as _read
from teabot.cli import main
from teabot.experiments.adversarial import COLUMNS, N_DEMOS, AdversarialStudy, run_adversarial
from teabot.experiments.study_engine import SweepOptions, iter_rows


def test_coarse_sweep_writes_results_and_plot(tmp_path: Path, capsys) -> None:
    out = tmp_path / "adv"
    assert main(["experiment", "adversarial", "--out", str(out), "--seeds", "1", "--k-step", "18",
                 "--hesitation", "0,0.2", "--learners", "rmaxent,maxent-paper,bc"]) == 0
    rows = _read(out / "results.csv")
    assert list(rows[0]) == list(COLUMNS)
    assert len(rows) == 2 * 2 * 3 * 3  # spreads × hesitations × k ∈ {0, 18, 36} × learners
    assert (out / "adversarial.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    clean = [r for r in rows if r["n_adversarial"] == "0"]
    assert all(float(r["accuracy"]) > 0.95 for r in clean if r["learner"] != "bc")
    assert all(r["recall"] == "nan" for r in clean)  # no positives: recall undefined
    assert "holds to k" in capsys.readouterr().out


def test_rmaxent_flags_the_adversaries_and_stays_accurate_below_half() -> None:
    sweep = AdversarialStudy(seeds=1, k_step=6, hesitations=(0.1,), spreads=("random", "systematic"), learners=("rmaxent",))
    for row in iter_rows(sweep):
        if 0 < row["n_adversarial"] < N_DEMOS / 2:
            assert row["plan_ok"] == 1 and row["accuracy"] == 1.0, row
        if row["n_adversarial"] in (6, 12) and row["spread"] == "random" or row["n_adversarial"] == 6:
            assert row["recall"] == 1.0 and row["precision"] == 1.0, row


def test_out_that_is_a_file_exits_2(tmp_path: Path) -> None:
    target = tmp_path / "file"
    target.write_text("x")
    assert main(["experiment", "adversarial", "--out", str(target)]) == 2


def test_the_study_is_a_library_function(tmp_path: Path) -> None:
    """From Python, without argparse: the rows come back and the files are written (as the command's)."""
    study = AdversarialStudy(seeds=1, k_step=36, hesitations=(0.1,), spreads=("random",), learners=("rmaxent",))
    results = run_adversarial(study, SweepOptions(out=tmp_path / "lib", workers=1))
    assert [(row["n_adversarial"], row["learner"]) for row in results.rows] == [(0, "rmaxent"), (36, "rmaxent")]
    assert [path.name for path in results.written] == ["results.csv", "timings.csv", "adversarial.png", "versions.json"]
    assert [row["n_adversarial"] for row in _read(tmp_path / "lib" / "results.csv")] == ["0", "36"]
    from teabot.usage import UsageError

    for bad in (SweepOptions(out=tmp_path / "never", source="robot"), SweepOptions(out=tmp_path / "never", workers=0),
                SweepOptions(out=tmp_path / "never", cache=tmp_path / "cache")):  # a cache without the robot
        with pytest.raises(UsageError):
            run_adversarial(study, bad)
    assert not (tmp_path / "never").exists()


@pytest.mark.slow
def test_full_experiment_rmaxent_holds_until_adversaries_are_the_majority(tmp_path: Path) -> None:
    out = tmp_path / "full"
    assert main(["experiment", "adversarial", "--out", str(out), "--seeds", "3"]) == 0
    rows = _read(out / "results.csv")
    assert len(rows) == 2 * 3 * 3 * (N_DEMOS + 1) * 6
    below = [r for r in rows if r["learner"] == "rmaxent" and int(r["n_adversarial"]) < N_DEMOS / 2]
    assert sum(float(r["accuracy"]) for r in below) / len(below) > 0.99
    recalls = [float(r["recall"]) for r in below if not math.isnan(float(r["recall"]))]
    assert sum(recalls) / len(recalls) > 0.9
