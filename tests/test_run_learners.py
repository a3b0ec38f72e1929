"""BC copies a systematic adversary that R-MaxEnt distrusts (the documented seed of the README).

Study: the paper's 3 × 12 demonstrations, K = 12 adversarial, spread ``systematic``,
seed 1 — participant p2 always forgets the water. Once sugar, milk and the teabag are in
(and the kettle on), p2's twelve demonstrations stir, outnumbering the ten correct ones
that pour the water there: a learner that trusts every step (BC) stirs and never pours;
R-MaxEnt gives p2's demonstrations weight 0 and plans correct tea.
"""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import pytest

from tasks import generate_study, rollout
from tasks.task import BIT_INDEX
from teabot.cli import EXIT_FAILED, EXIT_OK, main
from teabot.run.learning import fit_learner, make_learner, plan_makes_tea, plan_tea

SEED = 1
STUDY = dict(participants=3, trials=12, adversarial=12, spread="systematic", seed=SEED)


@pytest.fixture(scope="module")
def demos() -> list:
    return generate_study(**STUDY)


def test_the_adversaries_agree(demos: list) -> None:
    adversarial = [d for d in demos if d.label == "adversarial"]
    assert {d.participant for d in adversarial} == {"p2"}
    assert {tuple(d.meta["adversary"]["left_out"]) for d in adversarial} == {("add_water",)}


def test_bc_follows_the_adversarial_majority_where_rmaxent_plans_tea(demos: list) -> None:
    bc_plan = plan_tea(fit_learner(make_learner("bc", seed=SEED), demos))
    rmaxent = fit_learner(make_learner("rmaxent", n_trusted=24, seed=SEED), demos)
    assert not plan_makes_tea(bc_plan) and "add_water" not in bc_plan
    assert plan_makes_tea(plan_tea(rmaxent))
    flagged = {d.id for d, w in zip(demos, rmaxent.weights_) if w < 0.5}
    assert flagged == {d.id for d in demos if d.label == "adversarial"}
    # Somewhere on BC's path the adversaries are the majority of what was demonstrated,
    # and BC does what they do, which no correct demonstration does there.
    misled = []
    for state, action in zip(rollout(bc_plan), bc_plan):
        seen = Counter((step.action, demo.label) for demo in demos for step in demo.steps if step.state == state)
        wrong = sum(n for (_, label), n in seen.items() if label == "adversarial")
        if wrong > sum(seen.values()) - wrong and seen[(action, "adversarial")] and not seen[(action, "correct")]:
            misled.append((state, action))
    assert misled == [((1, 0, 1, 1, 1, 0), "stir")]


@pytest.mark.slow
@pytest.mark.parametrize(("learner", "code"), [("bc", EXIT_FAILED), ("rmaxent", EXIT_OK)])
def test_on_the_robot_bc_makes_no_tea_where_rmaxent_does(
    learner: str, code: int, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / learner
    argv = ["run", "--seed", str(SEED), "--spread", "systematic", "--learner", learner, "--no-record", "--out", str(out)]
    assert main(argv) == code, capsys.readouterr().out
    report = json.loads((out / "report.json").read_text())
    assert report["plan_makes_tea"] is (learner == "rmaxent")
    assert report["success"] is (learner == "rmaxent")
    if learner == "bc":
        assert report["final_state"][BIT_INDEX["cup_water"]] == 0
