"""Detection on generated procedures: the support and surprise detectors, the named wrong step, the
learned task graph, the study and its command."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest

import learners
from tasks.procedures import ProcedureStudyDesign, generate_procedure_study
from teabot.cli import main
from teabot.experiments.procedure_detection import COLUMNS, ProcedureStudyConfig, run_procedure_detection


def study(k: int = 8, mistakes: tuple[str, ...] = ("early", "swap"), seed: int = 11, n: int = 10, d: int = 24):
    return generate_procedure_study(ProcedureStudyDesign(n_steps=n, n_demos=d, n_wrong=k, mistakes=mistakes,
                                                         seed=seed, dispersion=0.3))


def test_surprise_detector_flags_disagreeing_order_mistakes_and_names_their_step() -> None:
    s = study()
    learner = learners.SurpriseDetector(learners.PrecedenceFeatures(10), n_trusted=16, skip_idle_steps=True,
                                        model_termination=True).fit(s.arrays())
    flagged = learner.weights_ < 0.5
    assert flagged.sum() == 8 and (flagged & s.wrong).sum() >= 6
    caught = np.flatnonzero(flagged & s.wrong)
    assert np.mean([learner.wrong_steps_[i] == s.demos[i].mistake.at for i in caught]) >= 0.8
    assert all(learner.wrong_steps_[i] is None for i in np.flatnonzero(~flagged))
    assert learner.predict_proba(s.arrays()[0][0]).shape == (11, 10)


def test_surprise_detector_checks_its_options() -> None:
    demos = study(k=0).arrays()
    with pytest.raises(ValueError, match="rare must be in"):
        learners.SurpriseDetector(learners.PrecedenceFeatures(10), rare=1.5).fit(demos)
    with pytest.raises(ValueError, match="n_refits"):
        learners.SurpriseDetector(learners.PrecedenceFeatures(10), n_refits=-1).fit(demos)
    assert learners.SurpriseDetector(learners.PrecedenceFeatures(10), n_trusted=24).fit(demos).weights_.min() == 1


def test_wrong_steps_for_any_weights_and_bad_weights() -> None:
    s = study(k=4, mistakes=("double", "stop"))
    named = learners.wrong_steps(s.arrays(), (~s.wrong).astype(float), 10)
    for demo, step in zip(s.demos, named):
        assert (step is None) == (demo.mistake is None)
        if demo.mistake:
            assert step == demo.mistake.at
    with pytest.raises(ValueError, match="one entry per demonstration"):
        learners.wrong_steps(s.arrays(), np.ones(3), 10)


def test_longest_trusts_the_longest() -> None:
    s = study(k=6, mistakes=("stop",))
    learner = learners.LongestDemos(learners.PrecedenceFeatures(10), n_trusted=18).fit(s.arrays())
    lengths = np.array([len(d.steps) for d in s.demos])
    assert lengths[learner.weights_ == 1].min() >= lengths[learner.weights_ == 0].max()


def test_library_study_rows_and_scores() -> None:
    config = ProcedureStudyConfig(shapes=((6, 10),), k_shares=(0.0, 0.3), mixtures=("order",), seeds=1,
                                  first_seed=900, methods=("default", "surprise", "longest"))
    rows = run_procedure_detection(config)
    assert len(rows) == 2 * 2 * 3 and all(set(row) == set(COLUMNS) for row in rows)  # people × k × methods
    assert {row["people"] for row in rows} == {"few", "each"}
    for row in rows:
        assert row["k"] in (0, 3) and row["exact"] in (0, 1)
        assert row["k"] == 0 or 0.0 <= row["auroc"] <= 1.0
        assert 0.0 <= row["edge_f1"] <= 1.0


def test_command_writes_results_and_versions(tmp_path: Path, capsys) -> None:
    out = tmp_path / "procedures"
    assert main(["experiment", "procedures", "--out", str(out), "--shapes", "6x10", "--k-shares", "0.3",
                 "--mixtures", "order", "--methods", "default,surprise", "--seeds", "1", "--first-seed", "900",
                 "--people", "each"]) == 0
    assert {p.name for p in out.iterdir()} == {"results.csv", "summary.csv", "versions.json"}
    rows = list(csv.DictReader((out / "results.csv").open()))
    assert [row["method"] for row in rows] == ["default", "surprise"]
    assert "surprise" in capsys.readouterr().out


def test_order_rules_need_final_states() -> None:
    states, actions = study(k=0).arrays()[0]
    with pytest.raises(ValueError, match="final state"):
        learners.SurpriseDetector(learners.PrecedenceFeatures(10)).fit([(states[:-1], actions)])


@pytest.mark.slow
def test_the_default_is_ahead_of_the_invariants_and_the_longest_on_generated_procedures() -> None:
    """Seeds 300-303, 12 steps x 24 demonstrations, k = 7 and 14, every mistake mixed: the default's
    (support) mean F1 and AUROC are above the invariants' and the M-longest baseline's."""
    config = ProcedureStudyConfig(shapes=((12, 24),), k_shares=(0.3, 0.6), mixtures=("mixed",), seeds=4,
                                  first_seed=300, methods=("default", "invariants", "longest"), people=("few",))
    rows = run_procedure_detection(config)
    mean = {m: {c: np.mean([r[c] for r in rows if r["method"] == m]) for c in ("f1", "auroc")}
            for m in ("default", "invariants", "longest")}
    for baseline in ("invariants", "longest"):
        assert mean["default"]["f1"] > mean[baseline]["f1"] + 0.05, (baseline, mean)
        assert mean["default"]["auroc"] > mean[baseline]["auroc"] + 0.05, (baseline, mean)


@pytest.mark.parametrize("seed", [5000, 5003])
def test_a_shared_explanation_that_trusts_a_recording_auto_flags_gives_way(seed: int) -> None:
    """24 of 40 demonstrations stop early, each at its own step: the majority's goal then lacks the
    late steps, and the invariants find a short, exact explanation that excludes 24 but trusts four
    or five that stop early (``auto`` flags exactly the 24). With M known that explanation may not
    hold: the trusted set is then exactly the 16 correct ones."""
    from learners.demos import stack_demos
    from learners.invariants import RuleTable, detect
    from learners.order_rules import OrderRules
    from learners.support import _auto_flags, detect_by_support, shared_mistake_rest

    study = generate_procedure_study(ProcedureStudyDesign(n_steps=20, n_demos=40, n_wrong=24, mistakes=("stop",), seed=seed))
    stacked = stack_demos(study.arrays(), 20)
    table, rules = RuleTable.from_stacked(stacked, 20), OrderRules.from_stacked(stacked, 20)
    alike = detect(table, 16)
    flagged, _ = _auto_flags(rules)
    assert shared_mistake_rest(table, rules, alike) is not None  # short and exact, so it held before
    assert (flagged == study.wrong).all() and (flagged & (alike.weights >= 1.0)).sum() >= 4
    assert ((detect_by_support(stacked, 20, 16).detection.weights < 0.5) == study.wrong).all()


def test_a_flag_auto_would_raise_is_a_cost_not_a_veto() -> None:
    """18 of 40 demonstrations (each by its own participant) take a step twice that is not
    repeatable; nobody forgets a required step, so the eight ``auto`` flags are recordings that
    leave out an optional step most take, six of them correct. Excluding all eight first (a veto)
    loses six correct ones; with each costing FLAG_COST in J, the trusted set is exactly the 22
    correct."""
    from learners.demos import stack_demos
    from learners.order_rules import OrderRules
    from learners.support import _auto_flags, detect_by_support

    study = generate_procedure_study(ProcedureStudyDesign(n_steps=20, n_demos=40, n_wrong=18, participants=40,
                                                          mistakes=("double",), seed=9001))
    stacked = stack_demos(study.arrays(), 20)
    flagged, _ = _auto_flags(OrderRules.from_stacked(stacked, 20))
    assert flagged.sum() == 8 and (flagged & ~study.wrong).sum() == 6
    assert ((detect_by_support(stacked, 20, 22).detection.weights < 0.5) == study.wrong).all()


def test_a_habit_shared_with_a_wrong_demonstration_leaves_the_correct_one_trusted() -> None:
    """Ten of 40 demonstrations take a step twice that is not repeatable. Step 19 may be repeated,
    and two repeat it: a correct one and a wrong one (which also doubles step 18). Every search
    that re-estimates excludes the wrong one first, and the correct one then looks as if it too
    doubled a step; scored once against everyone, they share the habit, and the trusted set is
    exactly the 30 correct."""
    from learners.demos import stack_demos
    from learners.order_rules import OrderRules
    from learners.support import SEARCHES, detect_by_support

    study = generate_procedure_study(ProcedureStudyDesign(n_steps=20, n_demos=40, n_wrong=10, mistakes=("double",),
                                                          seed=9000))
    stacked = stack_demos(study.arrays(), 20)
    rules = OrderRules.from_stacked(stacked, 20)
    repeaters = np.flatnonzero(rules.broken[:, rules.rules.index(("once", 19, -1))])
    assert sorted(study.wrong[repeaters].tolist()) == [False, True]
    exact = [name for name, search in SEARCHES.items() if ((~search(rules, 30)) == study.wrong).all()]
    assert exact == ["against everyone"]
    detection = detect_by_support(stacked, 20, 30)
    assert detection.reading == "against everyone"
    assert ((detection.detection.weights < 0.5) == study.wrong).all()
