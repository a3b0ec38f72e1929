"""Feature maps and task precedence graphs."""

from __future__ import annotations

import numpy as np
import pytest

import learners
from test_learners_data import FINISH, IDLE, N_ACTIONS, N_BITS, chain_demo, chain_study


def test_state_action_features_are_state_times_one_hot_action_plus_bias() -> None:
    demos, _ = chain_study(2, 0)
    features = learners.StateActionFeatures(N_ACTIONS).fit(demos)
    state = np.array([1, 0, 1, 0, 0])
    f = features.transform(state[None])[0]
    assert f.shape == (N_ACTIONS, N_ACTIONS * (N_BITS + 1))
    for a in range(N_ACTIONS):
        block = f[a, a * (N_BITS + 1):(a + 1) * (N_BITS + 1)]
        assert np.array_equal(block, [*state, 1])
        assert np.count_nonzero(f[a]) == np.count_nonzero(block)


def test_tpg_discovers_effects_and_precedence_of_the_chain_task() -> None:
    demos, _ = chain_study(12, 0, idle_rate=0.2)
    graph = learners.TPGFeatures(N_ACTIONS, min_support=1.0).fit(demos).graph_
    assert graph.effects == (0, 1, 2, 3, 4, -1)  # the idle action changes nothing
    assert set(graph.predecessors[FINISH]) == {0, 1, 2, 3}
    assert all(graph.predecessors[a] == () for a in (0, 1, 2, 3))  # random orders: no edge among them
    assert graph.successors[0] == (FINISH,)


def test_a_wrong_demonstration_breaks_an_edge_unless_it_is_weighted_out() -> None:
    demos, wrong = chain_study(8, 1)
    features = learners.PrecedenceFeatures(N_ACTIONS)
    assert len(features.fit(demos).graph_.predecessors[FINISH]) == 3
    trusted = features.fit(demos, weights=(~wrong).astype(float)).graph_
    assert set(trusted.predecessors[FINISH]) == {0, 1, 2, 3}


def test_precedence_threshold_falls_with_the_mean_trust() -> None:
    # At w ≡ M/D an edge contradicted by at most D - M demonstrations survives.
    demos, wrong = chain_study(8, 1)
    graph = learners.PrecedenceFeatures(N_ACTIONS).fit(demos, weights=np.full(9, 8 / 9)).graph_
    assert set(graph.predecessors[FINISH]) == {0, 1, 2, 3}


def test_an_extra_early_finish_does_not_hide_the_precedence() -> None:
    # Precedence is read at the last time an action is taken: an extra early "stir" is not the one that counts.
    states, actions = chain_demo([0, 1, 2, 3])
    early_states, early_actions = chain_demo([0, FINISH, 1, 2, 3])
    demos = [(states, actions), (early_states, early_actions)] * 3
    graph = learners.TPGFeatures(N_ACTIONS, min_support=1.0).fit(demos).graph_
    assert set(graph.predecessors[FINISH]) == {0, 1, 2, 3}


def test_the_final_state_reveals_the_last_action_effect() -> None:
    with_final = [chain_demo(list(order)) for order in ([0, 1, 2, 3], [3, 2, 1, 0])]
    without = [chain_demo(list(order), final_state=False) for order in ([0, 1, 2, 3], [3, 2, 1, 0])]
    assert learners.TPGFeatures(N_ACTIONS).fit(with_final).graph_.effects[FINISH] == FINISH
    assert learners.TPGFeatures(N_ACTIONS).fit(without).graph_.effects[FINISH] == -1


def test_drop_idle_steps_keeps_what_changed_the_state_and_the_final_state() -> None:
    states, actions = chain_demo([0, 1, 2, 3], idle_rate=0.5, rng=np.random.default_rng(3))
    assert IDLE in actions
    (kept_states, kept_actions), = learners.drop_idle_steps([(states, actions)])
    assert list(kept_actions) == [0, 1, 2, 3, FINISH]
    assert np.array_equal(kept_states[-1], states[-1]) and len(kept_states) == 6


def test_tpg_features_encode_predecessors_and_their_conjunction() -> None:
    demos, _ = chain_study(12, 0)
    features = learners.TPGFeatures(N_ACTIONS, min_support=1.0).fit(demos)
    names = features.feature_names_
    assert "a4: s0·s1·s2·s3" in names and "a4: 1" in names and f"a{IDLE}: 1" in names
    done = np.array([[1, 1, 1, 1, 0], [1, 1, 0, 1, 0]])
    f = features.transform(done)
    conjunction = names.index("a4: s0·s1·s2·s3")
    assert f[0, FINISH, conjunction] == 1 and f[1, FINISH, conjunction] == 0
    assert np.all(f[:, 0, conjunction] == 0)


def test_precedence_features_are_shared_by_all_actions() -> None:
    demos, _ = chain_study(12, 0)
    f = learners.PrecedenceFeatures(N_ACTIONS).fit(demos).transform(np.array([[1, 0, 0, 0, 0]]))[0]
    progress, enabled, both, violation, idle = f.T
    assert list(progress) == [0, 1, 1, 1, 1, 0]
    assert list(enabled) == [1, 1, 1, 1, 0, 0]
    assert list(both) == [0, 1, 1, 1, 0, 0]
    assert list(violation) == [0] * 6
    assert list(idle) == [0, 0, 0, 0, 0, 1]


@pytest.mark.parametrize("make", [learners.StateActionFeatures, learners.TPGFeatures, learners.PrecedenceFeatures])
def test_feature_maps_reject_bad_input(make) -> None:
    demos, _ = chain_study(3, 0)
    features = make(N_ACTIONS).fit(demos)
    with pytest.raises(ValueError, match="length 4, expected 5"):
        features.transform(np.zeros((2, 4)))
    with pytest.raises(ValueError, match="action index 6, which the feature map does not know"):
        make(N_ACTIONS).fit([(demos[0][0], np.r_[demos[0][1][:-1], 6])])
    with pytest.raises(ValueError, match="demonstration 1 has no steps"):
        make(N_ACTIONS).fit([demos[0], (np.zeros((0, 5)), np.zeros(0, dtype=int))])
    with pytest.raises(ValueError, match="demonstration 1 .*length 3, expected 5"):
        make(N_ACTIONS).fit([demos[0], (np.zeros((2, 3)), np.zeros(2, dtype=int))])
    with pytest.raises(ValueError, match="one entry per demonstration"):
        make(N_ACTIONS).fit(demos, weights=np.ones(2))
