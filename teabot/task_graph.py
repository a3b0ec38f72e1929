"""The learned task graph, drawn: Graphviz DOT (pydot), SVG or PNG (networkx and matplotlib).

:func:`learners.learn_task_graph` gives the graph the trusted demonstrations agree on (a needs b,
transitively reduced; the required actions). Here it is laid out in layers — the actions nothing
needs first, then those needing only them, and so on (topological generations) — and
written by the file's suffix: ``.dot``/``.gv`` (DOT text, for Graphviz), ``.svg`` or ``.png``
(drawn by matplotlib: no Graphviz binary needed). An edge that a flagged demonstration broke is
drawn red and labelled with those demonstrations. A file is written whole or not at all.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Mapping, Sequence

GRAPH_SUFFIXES = (".dot", ".gv", ".svg", ".png")
REQUIRED_COLOUR, OPTIONAL_COLOUR, BROKEN_COLOUR, EDGE_COLOUR = "#A5D6A7", "#E0E0E0", "#E53935", "#424242"
NODE_SIZE = 3200  # points², a box wide enough for an action's name at font size 7


def check_graph_path(path: Path) -> None:
    """``ValueError`` unless ``path`` ends in one of :data:`GRAPH_SUFFIXES`."""
    if path.suffix.lower() not in GRAPH_SUFFIXES:
        raise ValueError(f"a task graph is written as {', '.join(GRAPH_SUFFIXES)} (by the suffix), got {path.name!r}")


def nodes_of(graph: Any) -> list[int]:
    """The actions drawn: every action that sets something (:attr:`LearnedTaskGraph.effects`)."""
    return [a for a, effect in enumerate(graph.effects) if effect >= 0]


def layers(graph: Any) -> list[list[int]]:
    """The nodes in layers (topological generations): each needs only actions of the layers before
    it. Plain Python, not networkx: ``teabot run`` lays the graph out for its recording."""
    needs = {node: {b for b, a in graph.edges if a == node} for node in nodes_of(graph)}
    placed: set[int] = set()
    out = []
    while len(placed) < len(needs):
        layer = sorted(node for node, before in needs.items() if node not in placed and before <= placed)
        if not layer:  # a learned graph is acyclic (learn_task_graph drops pairs seen both ways)
            raise ValueError("the task graph has a cycle")
        out.append(layer)
        placed.update(layer)
    return out


def positions(graph: Any) -> dict[int, tuple[float, float]]:
    """(x, y) of each node: x its layer, y its place in the layer (centred)."""
    placed = {}
    for x, layer in enumerate(layers(graph)):
        for i, node in enumerate(layer):
            placed[node] = (float(x), float(i) - (len(layer) - 1) / 2)
    return placed


def broken_by(broken: Mapping[str, Sequence[tuple[int, int]]]) -> dict[tuple[int, int], list[str]]:
    """Edge → the demonstrations that broke it, from demonstration → its broken edges."""
    edges: dict[tuple[int, int], list[str]] = {}
    for demo, pairs in broken.items():
        for pair in pairs:
            edges.setdefault(tuple(pair), []).append(demo)
    return edges


def to_dot(graph: Any, names: Sequence[str], broken: Mapping[str, Sequence[tuple[int, int]]] | None = None) -> str:
    """The graph as DOT text: required actions filled green, optional grey; broken edges red."""
    import pydot

    dot = pydot.Dot("task", graph_type="digraph", rankdir="LR")
    required = set(graph.required)
    for node in nodes_of(graph):
        dot.add_node(pydot.Node(str(node), label=names[node], style="filled", shape="box",
                                fillcolor=REQUIRED_COLOUR if node in required else OPTIONAL_COLOUR))
    who = broken_by(broken or {})
    for (b, a), support in zip(graph.edges, graph.support):
        attributes: dict[str, str] = {"tooltip": f"kept by the {support} trusted that do {names[a]}"}
        if (b, a) in who:
            attributes.update(color=BROKEN_COLOUR, fontcolor=BROKEN_COLOUR, label="broken by " + ", ".join(who[(b, a)]))
        dot.add_edge(pydot.Edge(str(b), str(a), **attributes))
    return dot.to_string()


def draw(graph: Any, names: Sequence[str], path: Path, broken: Mapping[str, Sequence[tuple[int, int]]] | None) -> None:
    """The graph drawn by matplotlib into ``path`` (SVG or PNG by its suffix)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import networkx as nx

    placed = positions(graph)
    n_layers = 1 + max((x for x, _ in placed.values()), default=0)
    height = 1 + max((abs(y) for _, y in placed.values()), default=0)
    figure, axes = plt.subplots(figsize=(max(4.0, 2.2 * n_layers), max(2.5, 1.4 * height + 1.5)))
    digraph = nx.DiGraph()
    digraph.add_nodes_from(placed)
    digraph.add_edges_from(graph.edges)
    who = broken_by(broken or {})
    required = set(graph.required)
    nx.draw_networkx_nodes(digraph, placed, ax=axes, node_shape="s", node_size=NODE_SIZE,
                           node_color=[REQUIRED_COLOUR if n in required else OPTIONAL_COLOUR for n in digraph])
    nx.draw_networkx_labels(digraph, placed, ax=axes, labels={n: names[n] for n in digraph}, font_size=7)
    edges = list(digraph.edges)
    nx.draw_networkx_edges(digraph, placed, ax=axes, edgelist=edges, arrows=True, arrowsize=14,
                           node_size=NODE_SIZE, node_shape="s", width=[2.5 if e in who else 1.0 for e in edges],
                           edge_color=[BROKEN_COLOUR if e in who else EDGE_COLOUR for e in edges])
    nx.draw_networkx_edge_labels(digraph, placed, ax=axes, font_size=7, font_color=BROKEN_COLOUR,
                                 edge_labels={e: f"broken by {len(who[e])}" for e in edges if e in who})
    listed = [f"{names[b]} → {names[a]}: {', '.join(who[(b, a)])}" for b, a in edges if (b, a) in who]
    if listed:
        figure.text(0.01, 0.01, "broken by the flagged: " + "; ".join(listed), fontsize=7, color=BROKEN_COLOUR,
                    wrap=True)
    axes.set_title("the task the trusted demonstrations agree on (green: required; red: broken by a flagged one)",
                   fontsize=9)
    axes.axis("off")
    figure.tight_layout()
    figure.savefig(path, format=path.suffix.lower().lstrip("."))
    plt.close(figure)


def trusted_task_graph(arrays: Sequence[Any], weights: Sequence[float], n_actions: int,
                       threshold: float, ids: Sequence[str]) -> tuple[Any, dict[str, list[tuple[int, int]]]]:
    """The task graph of the demonstrations weighing at least ``threshold``
    (:func:`learners.learn_task_graph`; ``arrays``: each ``(states with the final one, actions)``)
    and, per one below it (by ``ids``), the edges it breaks, where it breaks any."""
    from learners import broken_edges, learn_task_graph

    graph = learn_task_graph(arrays, n_actions, weights, threshold=threshold)
    broken = {ids[i]: broken_edges(graph, arrays[i]) for i, w in enumerate(weights) if w < threshold}
    return graph, {demo: pairs for demo, pairs in broken.items() if pairs}


def write_task_graph(graph: Any, names: Sequence[str], path: Path,
                     broken: Mapping[str, Sequence[tuple[int, int]]] | None = None) -> Path:
    """Write ``graph`` (a :class:`learners.LearnedTaskGraph`; ``names[a]``: action a's name) to
    ``path`` by its suffix, through a temporary file beside it: whole or not at all."""
    check_graph_path(path)
    partial = path.with_name(f".{path.name}.partial{path.suffix}")
    try:
        if path.suffix.lower() in (".dot", ".gv"):
            partial.write_text(to_dot(graph, names, broken))
        else:
            draw(graph, names, partial, broken)
        os.replace(partial, path)
    finally:
        partial.unlink(missing_ok=True)
    return path
