"""``teabot experiment classic``: a small run writes its files; bad input is exit 2; the full sweep (slow)."""

import csv

import numpy as np
import pytest

from learners import MaxEnt, StateActionFeatures
from teabot.experiments.classic import adversarial_demos, expert_demos, get_task
from teabot.experiments.classic.study import COLUMNS, DEFAULT_ALPHA, ClassicStudy, n_trusted, run_study
from teabot.cli import main


def _rows(path):
    with path.open() as handle:
        return list(csv.DictReader(handle))


def test_small_run_finishes_and_writes_results_and_plots(tmp_path, capsys):
    out = tmp_path / "classic"
    code = main(["experiment", "classic", "--env", "mountaincar", "--out", str(out), "--seeds", "1",
                 "--adversarial", "0,2", "--episodes", "3"])
    assert code == 0
    written = sorted(p.name for p in out.iterdir())
    assert written == ["fit_times.png", "results.csv", "returns.png", "timings.csv", "versions.json"]
    rows = _rows(out / "results.csv")
    assert tuple(rows[0]) == COLUMNS
    assert len(rows) == 2 * 3  # two sweep points, three learners
    assert {r["learner"] for r in rows} == {"rmaxent", "maxent", "bc"}
    assert all(float(row["fit_seconds"]) > 0 for row in _rows(out / "timings.csv"))
    for row in rows:
        k = int(row["n_adversarial"])
        assert float(row["expert_return"]) > float(row["random_return"])
        assert 0 <= float(row["accuracy"]) <= 1
        trusted = int(row["trusted_expert"]) + int(row["trusted_adversarial"])
        assert trusted == (n_trusted(k, 6) if row["learner"] == "rmaxent" else 6)
    # With the adversary in the minority R-MaxEnt trusts no adversarial demonstration.
    rmaxent = [r for r in rows if r["learner"] == "rmaxent"]
    assert all(r["trusted_adversarial"] == "0" for r in rmaxent)
    assert "rmaxent" in capsys.readouterr().out


@pytest.mark.parametrize("argv", [
    ["--env", "cartpole"],
    ["--env", "acrobot", "--seeds", "0"],
    ["--env", "acrobot", "--features", "tiles"],
    ["--env", "acrobot", "--adversarial", "0,7"],
    ["--env", "acrobot", "--adversarial", "two"],
    ["--env", "acrobot", "--alpha", "-1"],
    ["--env", "acrobot", "--episodes", "0"],
])
def test_bad_input_is_one_line_and_exit_2_before_any_work(tmp_path, capsys, argv):
    out = tmp_path / "never"
    assert main(["experiment", "classic", "--out", str(out), *argv]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert not out.exists()


def test_out_that_is_a_file_is_exit_2(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["experiment", "classic", "--env", "acrobot", "--out", str(blocker)]) == 2
    assert "not a folder" in capsys.readouterr().err
    assert main(["experiment", "classic", "--env", "acrobot", "--out", str(blocker / "sub")]) == 2


def test_k6_trusts_one_demo():
    assert [n_trusted(k, 6) for k in range(7)] == [6, 5, 4, 3, 2, 1, 1]


@pytest.mark.parametrize("env", ["mountaincar", "acrobot"])
def test_the_action_reversing_adversary_is_less_self_consistent_than_the_expert(env):
    """Why R-MaxEnt drops even a majority of adversaries here: damped to the bottom, the
    adversary flips its action on a near-zero velocity, which a log-linear policy cannot fit."""
    task = get_task(env)
    seeds = range(6)

    def mean_loglik(episodes):
        demos = [(task.normalise(e.states), e.actions) for e in episodes]
        return MaxEnt(StateActionFeatures(task.n_actions), alpha=DEFAULT_ALPHA).fit(demos).demo_loglik_.mean()

    assert mean_loglik(expert_demos(task, seeds)) > mean_loglik(adversarial_demos(task, seeds)) + 0.2


@pytest.mark.slow
@pytest.mark.parametrize("env", ["mountaincar", "acrobot"])
@pytest.mark.parametrize("features", ["onehot", "rbf"])
def test_full_sweep_reproduces_the_papers_shape(env, features):
    rows = run_study(ClassicStudy(env=env, seeds=5, features=features))

    def mean(learner, k, column):
        return np.mean([r[column] for r in rows if r["learner"] == learner and r["n_adversarial"] == k])

    expert, random = np.mean([r["expert_return"] for r in rows]), np.mean([r["random_return"] for r in rows])
    for k in range(3):  # adversaries in the minority: R-MaxEnt drops them and stays near the expert
        assert mean("rmaxent", k, "trusted_adversarial") == 0
        assert mean("rmaxent", k, "return_mean") > expert - 0.25 * (expert - random)
    assert mean("bc", 5, "return_mean") < mean("bc", 0, "return_mean")  # BC degrades with adversaries
    for learner in ("rmaxent", "maxent", "bc"):  # all adversarial: nothing to learn the task from
        assert mean(learner, 6, "return_mean") < expert - 0.5 * (expert - random)
