"""The task the trusted demonstrations agree on: which action needs which, and which are required.

From weighted demonstrations (binary states; each action's effect is the coordinate it sets,
:func:`learners.tpg.discover_effects`), with T the trusted ones (weight ≥ ``threshold``):

* **b → a** ("a needs b") when b's effect is set at a's lasting step in *every* demonstration of
  T that takes a (:func:`learners.tpg.build_precedence_graph` at support 1), and at least
  ``min_demos`` of them take a — an order that a single demonstration shows is no evidence;
* the edges are **transitively reduced** (the Hasse diagram): b → a is left out when b → c → a;
* **required**: the actions whose effect every demonstration of T ends with.

:func:`broken_edges` names, for any demonstration, the edges it breaks: a's effect came about
while b's was not set, or a was done and b never. Nothing here knows what an action means.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from learners.demos import Demo, check_demo_weights, stack_demos
from learners.tpg import build_precedence_graph


@dataclass(frozen=True)
class LearnedTaskGraph:
    """``edges`` (b, a): a needs b, transitively reduced; ``support[i]``: how many trusted
    demonstrations take the edge's a; ``required``: actions every trusted one ends with the
    effect of; ``effects[a]``: the coordinate a sets (-1: none)."""

    n_actions: int
    effects: tuple[int, ...]
    edges: tuple[tuple[int, int], ...]
    support: tuple[int, ...]
    required: tuple[int, ...]

    def closure(self) -> np.ndarray:
        """(A, A) bool: ``[b, a]`` when a needs b, directly or not."""
        return transitive_closure(self.edges, self.n_actions)


def transitive_closure(edges: Sequence[tuple[int, int]], n: int) -> np.ndarray:
    """(n, n) bool reachability of the directed ``edges`` (Warshall)."""
    reach = np.zeros((n, n), dtype=bool)
    for b, a in edges:
        reach[b, a] = True
    for c in range(n):
        reach |= reach[:, [c]] & reach[[c], :]
    return reach


def transitive_reduction(edges: Sequence[tuple[int, int]], n: int) -> list[tuple[int, int]]:
    """The edges of an acyclic ``edges`` that no longer path implies, sorted."""
    reach = transitive_closure(edges, n)
    implied = (reach.astype(int) @ reach.astype(int)) > 0  # a path of two or more edges
    return sorted((b, a) for b, a in set(edges) if not implied[b, a])


def learn_task_graph(demos: Sequence[Demo], n_actions: int, weights: np.ndarray | Sequence[float] | None = None,
                     threshold: float = 0.5, min_demos: int = 2) -> LearnedTaskGraph:
    """The task graph of the demonstrations whose weight is at least ``threshold`` (all, by
    default); each must carry its final state. ``ValueError`` when no demonstration is trusted."""
    stacked = stack_demos(demos, n_actions)
    w = check_demo_weights(weights, stacked.n_demos)
    trusted = (w >= threshold).astype(float)
    if not trusted.any():
        raise ValueError(f"no demonstration has a weight of at least {threshold}: nothing to learn a task from")
    graph = build_precedence_graph(stacked, n_actions, trusted, min_support=1.0)
    takes = np.zeros((stacked.n_demos, n_actions), dtype=bool)
    takes[stacked.demo_index, stacked.actions] = True
    support = (trusted @ takes).astype(int)
    raw = {(b, a) for a in range(n_actions) for b in graph.predecessors[a] if support[a] >= min_demos}
    acyclic = [(b, a) for b, a in raw if (a, b) not in raw]  # both ways: neither order is needed
    edges = tuple(transitive_reduction(acyclic, n_actions))
    ends = np.cumsum(stacked.lengths) - 1
    final = stacked.next_states[ends] > 0.5
    required = tuple(a for a, e in enumerate(graph.effects) if e >= 0 and bool(final[trusted > 0, e].all()))
    return LearnedTaskGraph(n_actions=n_actions, effects=graph.effects, edges=edges,
                            support=tuple(int(support[a]) for _, a in edges), required=required)


def broken_edges(graph: LearnedTaskGraph, demo: Demo) -> list[tuple[int, int]]:
    """The edges (b, a) of ``graph`` that ``demo`` (states (T + 1, n) with its final state,
    actions (T,)) breaks: a's effect came about, for the last time, while b's was not set; or
    a's effect came about and b's never did."""
    states, actions = np.asarray(demo[0]) > 0.5, np.asarray(demo[1], dtype=int)
    broken = []
    for b, a in graph.edges:
        ea, eb = graph.effects[a], graph.effects[b]
        rises = [t for t, act in enumerate(actions) if act == a and not states[t, ea] and states[t + 1, ea]]
        if rises and not states[rises[-1], eb]:
            broken.append((b, a))
    return broken


def edge_scores(learned: Sequence[tuple[int, int]], true: Sequence[tuple[int, int]]) -> dict[str, float]:
    """Precision, recall and F1 of ``learned`` edges against ``true`` ones (each a set of pairs;
    compare Hasse diagrams with Hasse diagrams). Empty sets count as perfect on their side."""
    learned_set, true_set = set(learned), set(true)
    hits = len(learned_set & true_set)
    precision = hits / len(learned_set) if learned_set else 1.0
    recall = hits / len(true_set) if true_set else 1.0
    f1 = 2 * precision * recall / (precision + recall) if precision + recall else 0.0
    return {"precision": precision, "recall": recall, "f1": f1}
