"""Scripted participants, adversaries and studies: labels, habits and rates, statistically."""

from __future__ import annotations

import dataclasses
import itertools
import time
from collections import Counter

import numpy as np
import pytest
from scipy.stats import binomtest, chisquare

from tasks import (
    INGREDIENT_ACTIONS,
    PAPER_PARTICIPANTS,
    Demonstration,
    Participant,
    adversary_count,
    generate_study,
    make_participants,
    plan_study,
)


def ingredient_order(demo: Demonstration) -> tuple[str, ...]:
    return tuple(a for a in demo.actions if a in INGREDIENT_ACTIONS)


def test_the_default_study_is_the_papers_36_with_ids_and_all_correct() -> None:
    demos = generate_study()
    assert len(demos) == 36
    assert [d.id for d in demos[:2]] == ["p1-t01", "p1-t02"] and demos[-1].id == "p3-t12"
    assert Counter(d.participant for d in demos) == {"p1": 12, "p2": 12, "p3": 12}
    assert all(d.label == "correct" and d.is_correct() and d.source == "symbolic" for d in demos)


@pytest.mark.parametrize("kind", ["missing", "cold"])
@pytest.mark.parametrize("spread", ["random", "systematic"])
@pytest.mark.parametrize("k", [1, 12, 20, 36])
def test_every_label_agrees_with_the_correctness_predicate(kind: str, spread: str, k: int) -> None:
    demos = generate_study(adversarial=k, kind=kind, spread=spread, seed=k)
    adversarial = [d for d in demos if d.label == "adversarial"]
    assert len(adversarial) == k
    assert all(not d.is_correct() for d in adversarial)
    assert all(d.is_correct() for d in demos if d.label == "correct")
    for d in adversarial:
        if kind == "cold":  # all ingredients in and stirred last, only the water was cold
            assert d.final_state == (1, 1, 1, 1, 1, 1) and d.meta["adversary"]["kind"] == "cold"
        else:
            left_out = d.meta["adversary"]["left_out"]
            assert left_out and not set(left_out) & set(d.actions)


def test_an_adversary_changes_only_its_mistake() -> None:
    clean = {d.id: d for d in generate_study(seed=4)}
    for d in generate_study(adversarial=10, seed=4):
        twin = clean[d.id]
        assert d.meta["order"] == twin.meta["order"]
        if d.label == "correct":
            assert d == twin
        elif d.meta["adversary"]["kind"] == "missing":
            assert ingredient_order(d) == tuple(
                a for a in ingredient_order(twin) if a not in d.meta["adversary"]["left_out"]
            )


def test_a_cold_adversary_only_switches_the_kettle_on_after_pouring() -> None:
    clean = {d.id: d for d in generate_study(seed=6)}
    for d in generate_study(adversarial=36, kind="cold", seed=6):
        twin = clean[d.id]
        assert ingredient_order(d) == ingredient_order(twin)
        core = [a for a in d.actions if a in INGREDIENT_ACTIONS or a == "switch_kettle"]
        assert core.index("switch_kettle") == core.index("add_water") + 1  # the next thing after pouring


def test_systematic_adversaries_agree_with_each_other_and_fill_participants_in_turn() -> None:
    demos = generate_study(adversarial=18, spread="systematic", seed=3)
    wrong = [d for d in demos if d.label == "adversarial"]
    by_person = Counter(d.participant for d in wrong)
    assert sorted(by_person.values()) == [6, 12]  # one whole participant, then half of the next
    for person in by_person:
        mistakes = {tuple(d.meta["adversary"]["left_out"]) for d in wrong if d.participant == person}
        assert len(mistakes) == 1  # always forgets the same ingredient


def test_random_adversaries_spread_over_participants_and_mistakes() -> None:
    wrong = [d for seed in range(20) for d in generate_study(adversarial=6, seed=seed) if d.label == "adversarial"]
    assert set(Counter(d.participant for d in wrong)) == {"p1", "p2", "p3"}
    assert {d.meta["adversary"]["left_out"][0] for d in wrong} == set(INGREDIENT_ACTIONS)


def test_missing_can_leave_out_several_ingredients() -> None:
    demos = generate_study(adversarial=36, missing=2, seed=1)
    assert all(len(d.meta["adversary"]["left_out"]) == 2 for d in demos)
    assert all(sum(d.final_state[1:5]) == 2 for d in demos)


@pytest.mark.parametrize(
    "k, total, expected", [(0, 36, 0), (36, 36, 36), (0.25, 36, 9), (0.5, 3, 2), (1.0, 36, 36), (0.0, 36, 0)]
)
def test_k_is_a_count_or_a_fraction(k: float, total: int, expected: int) -> None:
    assert adversary_count(k, total) == expected


@pytest.mark.parametrize("k, message", [(37, "only 36"), (-1, ">= 0"), (1.5, r"in \[0, 1\]"), (True, "a number"), ("3", "a number")])
def test_a_bad_k_is_a_clear_value_error(k: object, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        generate_study(adversarial=k)


@pytest.mark.parametrize(
    "arguments, message",
    [
        ({"kind": "spicy"}, "kind must be one of"),
        ({"spread": "clumped", "adversarial": 1}, "spread must be one of"),
        ({"trials": 0}, "trials"),
        ({"participants": 0}, "at least one participant"),
        ({"seed": -1}, "seed"),
        ({"hesitation": 1.5}, "hesitation"),
        ({"noise": -0.1}, "noise"),
        ({"missing": 5, "adversarial": 1}, "leaves out 1 to 4"),
    ],
)
def test_bad_study_arguments_are_refused(arguments: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        plan_study(**arguments)


def test_a_bad_participant_is_refused() -> None:
    with pytest.raises(ValueError, match="favourite must order"):
        Participant("x", ("add_water", "add_milk"))
    with pytest.raises(ValueError, match="kettle habit"):
        Participant("x", INGREDIENT_ACTIONS, kettle="after_water")
    with pytest.raises(ValueError, match="hesitation"):
        Participant("x", INGREDIENT_ACTIONS, hesitation=-0.1)


# -- habits, statistically -----------------------------------------------------------------

LONG = 600  # trials per participant for the statistical checks (fixed seed: deterministic)


@pytest.fixture(scope="module")
def long_study() -> list[Demonstration]:
    return generate_study(trials=LONG, seed=11)


def orders_fit(orders: list[tuple[str, ...]], person: Participant) -> float:
    """Chi-square p-value of observed ingredient orders against the participant's Mallows pmf."""
    model = person.order_model
    all_orders = list(itertools.permutations(INGREDIENT_ACTIONS))
    expected = np.array([len(orders) * model.probability(o) for o in all_orders])
    counts = Counter(orders)
    observed = np.array([counts[o] for o in all_orders])
    keep = expected >= 5
    observed = np.append(observed[keep], observed[~keep].sum())
    expected = np.append(expected[keep], expected[~keep].sum())
    return float(chisquare(observed, expected).pvalue)


@pytest.mark.parametrize("index", range(3))
def test_each_participants_orders_follow_its_own_habit_and_not_the_others(
    long_study: list[Demonstration], index: int
) -> None:
    person = PAPER_PARTICIPANTS[index]
    orders = [ingredient_order(d) for d in long_study if d.participant == person.name]
    assert Counter(orders).most_common(1)[0][0] == person.favourite
    assert orders_fit(orders, person) > 1e-3
    for other in PAPER_PARTICIPANTS:
        if other is not person:
            assert orders_fit(orders, other) < 1e-9


def test_the_papers_participants_disagree_on_their_orders() -> None:
    favourites = [p.favourite for p in PAPER_PARTICIPANTS]
    assert len(set(favourites)) == 3
    # Modal orders of a real-sized study differ too, not just the models.
    demos = generate_study(seed=0)
    modal = {p.name: Counter(ingredient_order(d) for d in demos if d.participant == p.name).most_common(1)[0][0]
             for p in PAPER_PARTICIPANTS}
    assert len(set(modal.values())) == 3


@pytest.mark.parametrize("index", range(3))
def test_the_kettle_goes_where_the_habit_says_and_always_before_the_water(
    long_study: list[Demonstration], index: int
) -> None:
    person = PAPER_PARTICIPANTS[index]
    for demo in (d for d in long_study if d.participant == person.name):
        core = [a for a in demo.actions if a in INGREDIENT_ACTIONS or a == "switch_kettle"]
        kettle = core.index("switch_kettle")
        order = tuple(a for a in core if a != "switch_kettle")
        water = order.index("add_water")
        expected = {"first": 0, "before_water": water}.get(person.kettle)
        if expected is None:  # right after a named ingredient, unless that comes after the water
            expected = min(order.index(person.kettle) + 1, water)
        assert kettle == expected
        assert kettle < core.index("add_water")


@pytest.mark.parametrize("index", range(3))
def test_hesitations_occur_at_each_participants_rate(long_study: list[Demonstration], index: int) -> None:
    person = PAPER_PARTICIPANTS[index]
    own = [d for d in long_study if d.participant == person.name]
    pauses = sum(d.actions.count("do_nothing") for d in own)
    actions = sum(len(d.actions) for d in own) - pauses
    assert binomtest(pauses, actions, person.hesitation).pvalue > 1e-3


@pytest.mark.parametrize("rate", [0.0, 0.1, 0.2])
def test_the_hesitation_override_sets_every_participants_rate(rate: float) -> None:
    demos = generate_study(trials=300, hesitation=rate, seed=2)
    pauses = sum(d.actions.count("do_nothing") for d in demos)
    actions = sum(len(d.actions) for d in demos) - pauses
    if rate == 0.0:
        assert pauses == 0
    else:
        assert binomtest(pauses, actions, rate).pvalue > 1e-3
        assert binomtest(pauses, actions, rate + 0.02).pvalue < 1e-3  # the test can tell rates apart


def test_extra_stirring_happens_at_its_rate_and_stirring_always_comes_last(long_study: list[Demonstration]) -> None:
    person = PAPER_PARTICIPANTS[1]
    own = [d for d in long_study if d.participant == person.name]
    assert all([a for a in d.actions if a != "do_nothing"][-1] == "stir" for d in long_study)
    extra = sum(d.actions.count("stir") - 1 for d in own)
    assert binomtest(extra, 3 * len(own), person.extra_stir).pvalue > 1e-3


def test_motion_noise_is_the_participants_tidiness_scaled() -> None:
    plan = plan_study(noise=2.0)
    for trial in plan:
        person = next(p for p in PAPER_PARTICIPANTS if p.name == trial.participant)
        assert trial.noise == pytest.approx(2.0 * person.motion_noise)
    assert len({t.seed for t in plan}) == len(plan)  # each trial its own simulator seed


def test_more_participants_are_distinct_fixed_people() -> None:
    people = make_participants(8)
    assert people[:3] == PAPER_PARTICIPANTS
    assert len({p.favourite for p in people}) == 8
    assert make_participants(8) == people
    demos = generate_study(participants=8, trials=2)
    assert [d.id for d in demos][-1] == "p8-t02"


def test_a_trials_script_does_not_depend_on_the_size_of_the_study() -> None:
    small = {d.id: d for d in generate_study(participants=2, trials=3, seed=9)}
    large = {d.id: d for d in generate_study(participants=5, trials=20, seed=9)}
    assert all(large[i] == d for i, d in small.items())


def test_custom_participants_are_used_as_given() -> None:
    solo = dataclasses.replace(PAPER_PARTICIPANTS[0], name="ann", dispersion=0.0, hesitation=0.0)
    demos = generate_study(participants=[solo], trials=5)
    assert {ingredient_order(d) for d in demos} == {solo.favourite}
    assert demos[0].id == "ann-t01"


def test_generating_the_papers_study_takes_well_under_a_second() -> None:
    generate_study(seed=0)  # warm-up
    times = []
    for seed in range(5):
        started = time.perf_counter()
        generate_study(adversarial=12, seed=seed)
        times.append(time.perf_counter() - started)
    assert float(np.median(times)) < 0.25


def test_a_study_larger_than_the_limit_is_refused_at_once() -> None:
    from tasks.study import MAX_DEMONSTRATIONS

    with pytest.raises(ValueError, match=f"more than the limit of {MAX_DEMONSTRATIONS}"):
        generate_study(trials=100_000)
    assert len(generate_study(participants=10, trials=1000, seed=0)) == MAX_DEMONSTRATIONS
