"""The procedure generators (tasks.procedures): graphs, habits, mistakes, studies; seeded and checked."""

from __future__ import annotations

import numpy as np
import pytest

from tasks.procedures import (LENGTH_KEEPING, MISTAKE_KINDS, ProcedureStudyDesign, TaskGraph, generate_procedure_study,
                              random_task_graph)


def chain(n: int) -> TaskGraph:
    return TaskGraph(tuple(frozenset() if s == 0 else frozenset({s - 1}) for s in range(n)))


def test_graph_rejects_a_cycle_naming_it_and_steps_out_of_range() -> None:
    needs = [frozenset(), frozenset({2}), frozenset({3}), frozenset({1}), frozenset()]
    with pytest.raises(ValueError, match="cycle: 1 needs 2 needs 3 needs 1"):
        TaskGraph(tuple(needs))
    with pytest.raises(ValueError, match="5 to 30 steps, got 4"):
        chain(4)
    with pytest.raises(ValueError, match="5 to 30 steps, got 31"):
        random_task_graph(31, np.random.default_rng(0))
    with pytest.raises(ValueError, match="needs optional"):
        TaskGraph(chain(5).needs, optional=frozenset({1}))


def test_first_violation_finds_the_first_wrong_step() -> None:
    graph = TaskGraph(chain(5).needs, repeatable=frozenset({2}))
    assert graph.first_violation([0, 1, 2, 3, 4]) is None
    assert graph.first_violation([0, 1, 2, 2, 3, 4]) is None  # a repeatable step repeated
    assert graph.first_violation([0, 2, 1, 3, 4]) == 1  # a step before one it needs
    assert graph.first_violation([0, 1, 1, 2, 3, 4]) == 2  # done twice
    assert graph.first_violation([0, 1, 2]) == 3  # stops early


def test_random_graphs_vary_in_depth_and_are_acyclic() -> None:
    depths = {random_task_graph(20, np.random.default_rng(seed)).depth for seed in range(20)}
    assert len(depths) > 5 and min(depths) >= 2
    assert random_task_graph(10, np.random.default_rng(0), depth=10).depth == 10  # a chain


def test_study_is_deterministic_and_labels_match_the_graph() -> None:
    design = ProcedureStudyDesign(n_steps=12, n_demos=30, n_wrong=18, seed=7)
    one, two = generate_procedure_study(design), generate_procedure_study(design)
    assert [d.steps for d in one.demos] == [d.steps for d in two.demos]
    assert one.wrong.sum() == 18
    for demo in one.demos:
        at = one.graph.first_violation(demo.steps)
        if demo.label == "correct":
            assert at is None and demo.mistake is None
        else:
            assert at == demo.mistake.at and demo.mistake.kind in MISTAKE_KINDS
            if at < len(demo.steps):
                assert demo.mistake.step == demo.steps[at]
    states, actions = one.demos[0].arrays()
    assert states.shape == (len(actions) + 1, 12) and set(np.unique(states)) <= {0, 1}
    assert np.array_equal(np.flatnonzero(states[-1]), np.unique(actions))


def test_wrong_demonstrations_disagree_and_order_mistakes_keep_the_length() -> None:
    design = ProcedureStudyDesign(n_steps=15, n_demos=40, n_wrong=24, mistakes=LENGTH_KEEPING, seed=3)
    study = generate_procedure_study(design)
    pairs = [demo.mistake.involves for demo in study.demos if demo.mistake]
    assert len(set(pairs)) == len(pairs)  # each wrong demonstration its own pair
    # the same trials done right (a trial's script does not depend on which go wrong)
    right = generate_procedure_study(ProcedureStudyDesign(**{**design.__dict__, "n_wrong": 0})).demos
    for demo, same_trial in zip(study.demos, right):
        assert sorted(demo.steps) == sorted(same_trial.steps)  # a permutation: counting steps cannot tell
        assert (demo.steps == same_trial.steps) == (demo.mistake is None)


def wrong_beside_right(design: ProcedureStudyDesign):
    """The study of ``design`` and, per wrong demonstration, the same trial done right (a trial's
    script does not depend on which go wrong): ``(study, [(wrong demo, right demo), ...])``."""
    study = generate_procedure_study(design)
    right = generate_procedure_study(ProcedureStudyDesign(**{**design.__dict__, "n_wrong": 0})).demos
    return study, [(demo, same) for demo, same in zip(study.demos, right) if demo.mistake is not None]


def test_compound_mistakes_are_two_mistakes_in_one_demonstration() -> None:
    study, pairs = wrong_beside_right(ProcedureStudyDesign(n_steps=12, n_demos=20, n_wrong=10, mistakes=("compound",), seed=5))
    for demo, same_trial in pairs:
        assert demo.mistake.kind == "compound" and study.graph.first_violation(demo.steps) == demo.mistake.at
        assert len(demo.mistake.involves) >= 2 and demo.steps != same_trial.steps


@pytest.mark.parametrize("kind", MISTAKE_KINDS)
def test_every_kind_of_mistake_is_made(kind: str) -> None:
    study = generate_procedure_study(ProcedureStudyDesign(n_steps=10, n_demos=12, n_wrong=6, mistakes=(kind,), seed=1))
    assert [d.mistake.kind for d in study.demos if d.mistake] == [kind] * 6


@pytest.mark.parametrize("design, message", [
    (dict(n_steps=4), "n_steps must be an integer in 5 ... 30"),
    (dict(n_steps=31), "n_steps must be an integer in 5 ... 30"),
    (dict(n_demos=10, n_wrong=11), "k must be at most D"),
    (dict(mistakes=("forget",)), "unknown mistake kind 'forget'"),
    (dict(n_demos=0), "n_demos must be an integer in 1"),
])
def test_bad_designs_say_which(design: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        ProcedureStudyDesign(**design)


def test_a_late_step_is_put_off_until_after_a_step_that_needs_it() -> None:
    study, pairs = wrong_beside_right(ProcedureStudyDesign(n_steps=12, n_demos=16, n_wrong=8, mistakes=("late",), seed=2))
    assert len(pairs) == 8
    for demo, same_trial in pairs:
        late, needing = demo.mistake.involves
        assert late in study.graph.ancestors[needing]
        before, after = list(same_trial.steps), list(demo.steps)
        assert before.index(late) < before.index(needing) and after.index(late) == after.index(needing) + 1
        assert [s for s in after if s != late] == [s for s in before if s != late]  # only the late step moved
        assert study.graph.first_violation(after) == demo.mistake.at < after.index(late)
