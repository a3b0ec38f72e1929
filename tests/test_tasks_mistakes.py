"""tasks.mistakes: the step at which each adversarial demonstration of a study made its mistake."""

from __future__ import annotations

import pytest

from tasks.demonstration import Demonstration, Step
from tasks.mistakes import NO_MISTAKE, episode_labels, mistake_of
from tasks.study import generate_study
from tasks.task import BIT_INDEX


def divergence(a: tuple[str, ...], b: tuple[str, ...]) -> int:
    """The first index at which two action sequences differ."""
    return next(i for i, (x, y) in enumerate(zip(a, b)) if x != y)


@pytest.mark.parametrize("seed", range(6))
def test_a_missing_ingredient_is_placed_where_the_demo_departs_from_its_correct_twin(seed: int) -> None:
    twins = {d.id: d for d in generate_study(seed=seed)}
    wrong = generate_study(adversarial=36, missing=1 + seed % 2, seed=seed)
    assert len(wrong) == 36
    for d in wrong:
        mistake = mistake_of(d)
        assert mistake.kind == "missing" and set(mistake.left_out) == set(d.meta["adversary"]["left_out"])
        assert mistake.step == divergence(d.actions, twins[d.id].actions), d.id  # the twin of the other study
        # the twin adds a forgotten ingredient at that point (after a hesitation, perhaps)
        assert set(twins[d.id].actions[mistake.step:mistake.step + 2]) & set(mistake.left_out), d.id


@pytest.mark.parametrize("seed", range(4))
def test_a_cold_mistake_is_the_pour_with_the_kettle_off(seed: int) -> None:
    twins = {d.id: d for d in generate_study(seed=seed)}
    for d in generate_study(adversarial=36, kind="cold", seed=seed):
        mistake = mistake_of(d)
        assert mistake.kind == "cold" and mistake.left_out == ()
        assert d.actions[mistake.step] == "add_water"
        assert d.states[mistake.step][BIT_INDEX["water_hot"]] == 0
        assert "add_water" not in d.actions[:mistake.step]
        assert mistake.step >= divergence(d.actions, twins[d.id].actions)


def test_correct_demos_have_no_mistake_and_the_labels_name_the_trial() -> None:
    demos = generate_study(adversarial=5, seed=3)
    for d in demos:
        labels = episode_labels(d, step_start_frames=[10 * i for i in range(len(d.actions))])
        assert labels["participant"] == d.participant and labels["trial"] == int(d.id[-2:])
        assert labels["adversarial"] == labels["planned_adversarial"] == (d.label == "adversarial")
        if d.label == "correct":
            assert mistake_of(d) == NO_MISTAKE
            assert labels["mistake_kind"] is None and labels["mistake_step"] is None and labels["mistake_frame"] is None
        else:
            assert labels["mistake_kind"] == "missing" and labels["mistake_frame"] == 10 * labels["mistake_step"]
    assert sum(episode_labels(d)["adversarial"] for d in demos) == 5


def test_a_mistake_the_actions_do_not_show_is_refused() -> None:
    steps = (Step((0,) * 6, "switch_kettle"), Step((1, 0, 0, 0, 0, 0), "add_water"))
    hot = Demonstration(id="x", participant="p", label=None, source="symbolic", steps=steps,
                        final_state=(1, 1, 0, 0, 0, 0), meta={"adversary": {"kind": "cold", "left_out": []}})
    with pytest.raises(ValueError, match="poured hot"):
        mistake_of(hot)
    added = Demonstration(id="y", participant="p", label=None, source="symbolic", steps=steps,
                          final_state=(1, 1, 0, 0, 0, 0),
                          meta={"adversary": {"kind": "missing", "left_out": ["add_water"], "departs_at": 1}})
    with pytest.raises(ValueError, match="but added"):
        mistake_of(added)
    beyond = Demonstration(id="z", participant="p", label=None, source="symbolic", steps=steps,
                           final_state=(1, 1, 0, 0, 0, 0),
                           meta={"adversary": {"kind": "missing", "left_out": ["add_milk"], "departs_at": 2}})
    with pytest.raises(ValueError, match="step index 0..1"):
        mistake_of(beyond)
