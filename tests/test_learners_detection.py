"""Detection by the invariants of the majority (learners.invariants) and the default tea learner.

Generic checks on a task without tea names, then the tea studies: nothing flagged without
wrong demonstrations, agreeing wrong demonstrations caught, a benign extra stir kept, and
mistakes the study generator never makes, written by hand from correct demonstrations.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import learners
from learners.demos import stack_demos
from learners.invariants import UNEXPLAINED_COST, RuleTable, detect, explain
from tasks import ACTION_INDEX, BIT_INDEX, Demonstration, generate_study, rollout, steps_from
from teabot.run.learning import TRUST_THRESHOLD, demo_arrays, fit_learner, make_learner, plan_makes_tea, plan_tea

# --- a generic task: five bits, one action each, action 2 only once bit 0 is set, action 4 last


def generic_demo(order: list[int]) -> tuple[np.ndarray, np.ndarray]:
    state = np.zeros(5, dtype=int)
    states = [state.copy()]
    for action in order:
        state[action] = 1
        states.append(state.copy())
    return np.array(states), np.array(order)


def generic_study(seed: int, n: int = 24) -> list[tuple[np.ndarray, np.ndarray]]:
    """Correct orders: 0, 1, 2, 3 in any order with 0 before 2, then 4."""
    rng = np.random.default_rng(seed)
    demos = []
    while len(demos) < n:
        order = [int(a) for a in rng.permutation(4)]
        if order.index(0) < order.index(2):
            demos.append(generic_demo([*order, 4]))
    return demos


def flags(weights: np.ndarray) -> set[int]:
    return set(np.flatnonzero(np.asarray(weights) < TRUST_THRESHOLD).tolist())


def test_generic_task_without_mistakes_flags_nothing_with_m_equal_d_and_with_auto() -> None:
    for seed in range(5):
        table = RuleTable.from_stacked(stack_demos(generic_study(seed), 5), 5)
        assert flags(detect(table, None).weights) == set()
        assert flags(detect(table, 24.0).weights) == set()


def test_generic_task_goal_and_order_mistakes_are_found_and_explained() -> None:
    demos = generic_study(0)
    demos[3] = generic_demo([0, 1, 2, 4])  # never sets bit 3: misses the goal
    demos[10] = generic_demo([2, 0, 1, 3, 4])  # 2 before 0: breaks an order every other keeps
    demos[17] = generic_demo([1, 2, 3, 0, 4])
    table = RuleTable.from_stacked(stack_demos(demos, 5), 5)
    auto = detect(table, None)
    assert flags(auto.weights) == {3}  # without M only the goal is decided
    known = detect(table, 21.0)
    assert flags(known.weights) == {3, 10, 17}
    assert table.rules[known.reasons[3][0]] == ("end", -1, 3)
    assert [table.rules[r] for r in known.reasons[10]] == [("after", 2, 0)]
    assert known.reasons[0] == ()


def test_fractional_m_gives_one_fractional_weight_and_the_weights_sum_to_m() -> None:
    demos = generic_study(1)
    demos[5] = generic_demo([0, 1, 2, 4])
    table = RuleTable.from_stacked(stack_demos(demos, 5), 5)
    weights = detect(table, 22.5).weights
    assert weights.sum() == pytest.approx(22.5)
    assert sorted(set(weights.round(6))) == [0.0, 0.5, 1.0]
    assert weights[5] == 0.0  # the certain one is out entirely


def test_the_rules_need_binary_states_and_final_states() -> None:
    states, actions = generic_demo([0, 1, 2, 3, 4])
    with pytest.raises(ValueError, match="binary"):
        RuleTable.from_stacked(stack_demos([(states * 0.5, actions)], 5), 5)
    with pytest.raises(ValueError, match="final state"):
        RuleTable.from_stacked(stack_demos([(states[:-1], actions)], 5), 5)
    with pytest.raises(ValueError, match="detector"):
        learners.RMaxEnt(learners.PrecedenceFeatures(5), detector="oracle").fit([(states, actions)])


def brute_force_cost(applies: np.ndarray, broken: np.ndarray, k: int, max_rules: int) -> float:
    """The least cost over every rule set of up to ``max_rules`` candidate rules (explain's objective)."""
    keeps = applies & ~broken
    candidates = [r for r in range(broken.shape[1])
                  if 0 < broken[:, r].sum() <= k and keeps[:, r].sum() > broken[:, r].sum()]
    best = UNEXPLAINED_COST * k
    for size in range(1, max_rules + 1):
        for rules in itertools.combinations(candidates, size):
            covered = broken[:, list(rules)].any(axis=1).sum()
            if covered <= k:
                best = min(best, size + UNEXPLAINED_COST * (k - covered))
    return best


def test_explain_finds_the_least_cost_explanation_on_small_random_problems() -> None:
    rng = np.random.default_rng(0)
    for trial in range(60):
        n_rows, n_rules = int(rng.integers(6, 12)), int(rng.integers(3, 9))
        broken = rng.random((n_rows, n_rules)) < rng.uniform(0.05, 0.4)
        applies = broken | (rng.random((n_rows, n_rules)) < 0.9)
        k = int(rng.integers(1, n_rows // 2 + 1))
        explanation = explain(applies, broken, k, max_rules=4, beam=64)
        covered = broken[:, list(explanation.rules)].any(axis=1).sum() if explanation.rules else 0
        cost = len(explanation.rules) + UNEXPLAINED_COST * (k - covered)
        assert cost == pytest.approx(brute_force_cost(applies, broken, k, max_rules=4)), trial
        assert len(explanation.excluded) == k == len(set(explanation.excluded))


# --- the tea task


def default_learner(demos: list[Demonstration], n_trusted: float | str) -> learners.RMaxEnt:
    return fit_learner(make_learner("rmaxent", n_trusted=n_trusted), demos)


def wrong_ids(demos: list[Demonstration]) -> set[int]:
    return {i for i, d in enumerate(demos) if d.label == "adversarial"}


@pytest.mark.parametrize("shape", [(3, 12), (5, 8), (10, 4)])
def test_without_wrong_demonstrations_nothing_is_flagged(shape: tuple[int, int]) -> None:
    for seed in range(300, 306):
        demos = generate_study(*shape, adversarial=0, seed=seed, hesitation=0.2)
        assert flags(default_learner(demos, "auto").weights_) == set()
        assert flags(default_learner(demos, len(demos)).weights_) == set()


@pytest.mark.parametrize("kind", ["missing", "cold"])
def test_agreeing_wrong_demonstrations_are_caught(kind: str) -> None:
    """A whole participant and part of another make the same mistake every time."""
    for seed, k in [(310, 12), (311, 15), (312, 17)]:
        demos = generate_study(adversarial=k, kind=kind, spread="systematic", seed=seed, hesitation=0.1)
        learner = default_learner(demos, len(demos) - k)
        assert flags(learner.weights_) == wrong_ids(demos), (seed, k)
        assert plan_makes_tea(plan_tea(learner))
        # Without M a mistake a minority makes alike is, on the symbols alone, a habit: auto flags
        # no correct one, and lists the wrong ones that it does not flag apart (unsure, weight ½).
        auto = default_learner(demos, "auto")
        doubted = {d for d, w in enumerate(auto.weights_) if w < 1.0}
        assert flags(auto.weights_) <= wrong_ids(demos)
        assert set(auto.unsure_) == doubted - flags(auto.weights_)
        if kind == "missing":
            assert wrong_ids(demos) <= doubted
        assert plan_makes_tea(plan_tea(auto))


def test_a_benign_extra_stir_is_kept_and_the_wrong_demonstration_flagged() -> None:
    """The study the paper's objective got wrong: p2-t07 stirs twice on the way, p3-t12 has no milk."""
    demos = generate_study(adversarial=9, spread="random", hesitation=0.1, seed=100)
    ids = [d.id for d in demos]
    extra = demos[ids.index("p2-t07")]
    assert [s.action for s in extra.steps].count("stir") >= 3 and extra.label == "correct"
    for n_trusted in (27, "auto"):
        learner = default_learner(demos, n_trusted)
        assert learner.weights_[ids.index("p2-t07")] == 1.0
        assert learner.weights_[ids.index("p3-t12")] == 0.0
    assert flags(default_learner(demos, 27).weights_) == wrong_ids(demos)


def hand_made(demo: Demonstration, actions: list[str], suffix: str) -> Demonstration:
    states = rollout(actions)
    return Demonstration(id=f"{demo.id}-{suffix}", participant=demo.participant, label="adversarial",
                         source="symbolic", steps=steps_from(states[:-1], actions), final_state=states[-1])


def plan_of(demo: Demonstration) -> list[str]:
    return [step.action for step in demo.steps]


def stir_before_last_ingredient(actions: list[str]) -> list[str]:
    plain = [a for a in actions if a != "stir"]
    last = max(i for i, a in enumerate(plain) if a.startswith("add_"))
    return plain[:last] + ["stir"] + plain[last:]


MISTAKES = {
    # the final state is not all ones
    "stir before the last ingredient": stir_before_last_ingredient,
    "kettle never switched on": lambda a: [x for x in a if x != "switch_kettle"],
    "two ingredients left out": lambda a: [x for x in a if x not in ("add_milk", "add_sugar")],
    "never stirred": lambda a: [x for x in a if x != "stir"],
    # the water poured cold first, the kettle boiled and poured again after
    "cold pour, then a hot one": lambda a: ["add_water"] + a,
}
NEEDS_M = {"cold pour, then a hot one"}


@pytest.mark.parametrize("mistake", sorted(MISTAKES))
def test_mistakes_the_generator_never_makes_are_caught(mistake: str) -> None:
    """Three correct demonstrations of different participants rewritten by hand into a mistake."""
    for seed in (320, 321):
        demos = generate_study(adversarial=0, seed=seed, hesitation=0.1)
        rewrite = MISTAKES[mistake]
        chosen = [2, 17, 30]
        for i in chosen:
            demos[i] = hand_made(demos[i], rewrite(plan_of(demos[i])), "wrong")  # label checked by Demonstration
        assert flags(default_learner(demos, len(demos) - 3).weights_) == set(chosen), (mistake, seed)
        auto = flags(default_learner(demos, "auto").weights_)
        assert auto == (set() if mistake in NEEDS_M else set(chosen)), (mistake, seed)


def test_legal_variants_the_generator_never_makes_are_kept() -> None:
    """More of an ingredient, stirred again after it, and a hesitation at the very end are correct tea."""
    demos = generate_study(adversarial=3, seed=330, hesitation=0.1)
    correct = [i for i, d in enumerate(demos) if d.label == "correct"]
    variants = {correct[0]: lambda a: a + ["add_milk", "stir"], correct[5]: lambda a: a + ["do_nothing"],
                correct[9]: lambda a: a[:1] + ["stir"] + a[1:]}
    for i, rewrite in variants.items():
        states = rollout(rewrite(plan_of(demos[i])))
        demos[i] = Demonstration(id=demos[i].id, participant=demos[i].participant, label="correct",
                                 source="symbolic", steps=steps_from(states[:-1], rewrite(plan_of(demos[i]))),
                                 final_state=states[-1])
    learner = default_learner(demos, len(demos) - 3)
    assert flags(learner.weights_) == wrong_ids(demos)


def test_the_reasons_name_the_broken_rule() -> None:
    demos = generate_study(adversarial=2, kind="missing", seed=340, hesitation=0.1)
    learner = default_learner(demos, "auto")
    for d in wrong_ids(demos):
        left_out = demos[d].meta["adversary"]["left_out"]
        named = {learner.rules_[r] for r in learner.reasons_[d]}
        assert {("end", -1, BIT_INDEX[{"add_water": "cup_water", "add_milk": "cup_milk", "add_sugar": "cup_sugar",
                                        "add_teabag": "cup_teabag"}[a]]) for a in left_out} <= named
    cold = generate_study(adversarial=2, kind="cold", seed=340, hesitation=0.1)
    learner = default_learner(cold, len(cold) - 2)
    for d in wrong_ids(cold):
        assert [learner.rules_[r] for r in learner.reasons_[d]] == [
            ("after", ACTION_INDEX["add_water"], BIT_INDEX["water_hot"])]


def test_the_faithful_set_up_stays_available() -> None:
    demos = generate_study(adversarial=6, seed=350)
    paper = make_learner("rmaxent", n_trusted=30, features="tpg")
    assert paper.detector == "likelihood" and make_learner("rmaxent").detector == "support"
    fit_learner(paper, demos)
    assert paper.weights_.sum() == pytest.approx(30)
    assert not hasattr(paper, "reasons_")
    assert demo_arrays(demos)[0][0].shape[0] == len(demos[0].steps) + 1


def test_the_order_rules_look_at_the_step_whose_effect_lasts() -> None:
    """An extra stir that a later ingredient undoes breaks no rule the same order without it
    keeps; the first of two pours, made cold, is the one that put the water in, and breaks
    'water after the kettle'. (Every demonstration breaks the rules of orders it did not
    take: 'the kettle after the water' here.)"""
    correct = ["switch_kettle", "add_water", "add_milk", "add_sugar", "add_teabag", "stir"]
    extra_stir = ["switch_kettle", "add_water", "stir", "add_milk", "add_sugar", "add_teabag", "stir"]
    two_pours = ["add_water", "switch_kettle", "add_water", "add_milk", "add_sugar", "add_teabag", "stir"]
    demos = []
    for actions in (correct, extra_stir, two_pours):
        states = rollout(actions)
        demos.append(Demonstration(id=str(len(demos)), participant="p", label=None, source="symbolic",
                                   steps=steps_from(states[:-1], actions), final_state=states[-1]))
    table = RuleTable.from_stacked(stack_demos(demo_arrays(demos), 7), 7)
    broken = [{table.rules[r] for r in np.flatnonzero(row)} for row in table.broken]
    assert broken[1] == broken[0]
    assert broken[2] - broken[0] == {("after", ACTION_INDEX["add_water"], BIT_INDEX["water_hot"])}
    assert broken[0] - broken[2] == {("after", ACTION_INDEX["switch_kettle"], BIT_INDEX["cup_water"])}


def test_a_bit_that_drifts_back_once_keeps_its_order_rules() -> None:
    """Robot-performed demonstrations can lose a bit by the physics: here the kettle's water
    cools below the threshold during a hesitation and the demonstrator boils it again. That one
    drift must not cost water_hot its order rules (cold water must still be caught), and the
    demonstration that re-boiled is correct tea."""
    demos = generate_study(adversarial=3, kind="cold", spread="random", seed=360, hesitation=0.1)
    arrays = demo_arrays(demos)
    drifted = next(i for i, d in enumerate(demos) if d.label == "correct")
    states, actions = arrays[drifted]
    hot, switch = BIT_INDEX["water_hot"], ACTION_INDEX["switch_kettle"]
    after = int(np.flatnonzero(actions == switch)[0]) + 1  # the step after the kettle boiled
    cooled = states[after].copy()
    cooled[hot] = 0
    states = np.vstack([states[:after + 1], cooled, states[after:]])  # ... hesitate (it cools), boil again, ...
    actions = np.concatenate([actions[:after], [ACTION_INDEX["do_nothing"], switch], actions[after:]])
    arrays[drifted] = (states, actions)
    learner = learners.RMaxEnt(learners.PrecedenceFeatures(7), n_trusted=33, detector="invariants",
                               skip_idle_steps=True, model_termination=True).fit(arrays)
    assert flags(learner.weights_) == wrong_ids(demos)
