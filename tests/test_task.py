import pytest

from tasks import ACTIONS, BITS, EMPTY_CUP, TEA_MADE, is_correct, transition


def test_names_and_orders_follow_the_contract():
    assert BITS == ("water_hot", "cup_water", "cup_milk", "cup_sugar", "cup_teabag", "stirred")
    assert ACTIONS == (
        "switch_kettle", "add_water", "add_milk", "add_sugar", "add_teabag", "stir", "do_nothing",
    )


def test_ingredient_clears_stirred_and_do_nothing_changes_nothing():
    stirred = (1, 1, 0, 0, 0, 1)
    assert transition(stirred, "add_milk") == (1, 1, 1, 0, 0, 0)
    assert transition(stirred, "add_water") == (1, 1, 0, 0, 0, 0)
    assert transition(stirred, "do_nothing") == stirred
    assert transition(EMPTY_CUP, "switch_kettle") == (1, 0, 0, 0, 0, 0)


def test_correctness_needs_hot_water_and_stirring_last():
    actions = ["switch_kettle", "add_water", "add_milk", "add_sugar", "add_teabag", "stir"]
    states = [EMPTY_CUP]
    for a in actions:
        states.append(transition(states[-1], a))
    assert states[-1] == TEA_MADE
    assert is_correct(states[:-1], actions, states[-1])
    cold = ["add_water", "switch_kettle", "add_milk", "add_sugar", "add_teabag", "stir"]
    states = [EMPTY_CUP]
    for a in cold:
        states.append(transition(states[-1], a))
    assert not is_correct(states[:-1], cold, states[-1])


@pytest.mark.parametrize("bad", [(0, 0, 0), (0, 0, 0, 0, 0, 2), (0, 0, 0, 0, 0, True)])
def test_bad_states_are_rejected(bad):
    with pytest.raises(ValueError):
        transition(bad, "stir")


def test_unknown_action_is_rejected():
    with pytest.raises(ValueError, match="unknown action"):
        transition(EMPTY_CUP, "add_lemon")


def test_rollout_visits_one_state_more_than_there_are_actions():
    from tasks import rollout

    states = rollout(["switch_kettle", "do_nothing", "add_milk"])
    assert states == [EMPTY_CUP, (1, 0, 0, 0, 0, 0), (1, 0, 0, 0, 0, 0), (1, 0, 1, 0, 0, 0)]
    assert rollout([], start=TEA_MADE) == [TEA_MADE]
