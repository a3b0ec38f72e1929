"""The learner in the recording: the weight of each demonstration, and the demonstrations themselves.

- ``learner/weights``: the weights as a plain ``BarChart`` (bar i is demonstration i);
- ``learner/weight_bars``: the same bars drawn as labelled 2-D boxes (a ``BarChart`` has
  neither labels nor a colour per bar): bar i spans x ∈ [i − 0.4, i + 0.4], its height is
  the weight (scaled by :data:`BAR_HEIGHT`), its label the demonstration's id, its colour
  the demonstration's label (correct / adversarial / unknown), and a flagged one (weight
  below the trust threshold) carries a dark mark under its bar and ``⚑`` in its label;
  ``learner/trust_threshold`` is the threshold as a line across the bars;
- ``learner/summary``: a markdown table of the demonstrations: bar, id, participant,
  actions, weight, flagged, label;
- ``learner/task_graph``: the task the trusted demonstrations agree on, for Rerun's graph view
  (nodes: the actions, green when required, in layers; directed edges: "a needs b"), and
  ``learner/broken_edges``: the edges the flagged demonstrations broke, in red, with a table of who
  broke which (``learner/broken_edges/who``).

Everything is static: the weights are the learner's verdict before the episode starts.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from teabot.recording.remote import RemoteStream, rerun_call

BAR_HEIGHT = 10.0  # drawing units per unit of weight (a bar is 0.8 wide): the bars read as bars
LABEL_RGBA = {"correct": 0x43A047FF, "adversarial": 0xE53935FF}
UNKNOWN_RGBA, FLAG_RGBA, THRESHOLD_RGBA = 0x9E9E9EFF, 0x212121FF, 0xFDD835FF
REQUIRED_RGBA, OPTIONAL_RGBA, BROKEN_RGBA = 0x43A047FF, 0x9E9E9EFF, 0xE53935FF
GRAPH_SPACING = 120.0  # graph-view units between layers and between the nodes of a layer


def log_learner(
    stream: RemoteStream,
    ids: Sequence[str],
    weights: Sequence[float],
    flagged: Sequence[str] = (),
    labels: Sequence[str | None] | None = None,
    participants: Sequence[str | None] | None = None,
    actions: Sequence[Sequence[str]] | None = None,
    threshold: float | None = None,
) -> None:
    """Log the weights, the labelled bars and the table (see the module docstring)."""
    n = len(ids)
    if len(weights) != n:
        raise ValueError(f"{n} demonstration ids but {len(weights)} weights")
    labels = list(labels) if labels is not None else [None] * n
    participants = list(participants) if participants is not None else [None] * n
    actions = list(actions) if actions is not None else [None] * n
    for name, column in (("labels", labels), ("participants", participants), ("actions", actions)):
        if len(column) != n:
            raise ValueError(f"{n} demonstration ids but {len(column)} {name}")
    values = np.asarray(weights, dtype=float)
    stream.log("learner/weights", rerun_call.BarChart(values), static=True)
    is_flagged = np.array([demo in set(flagged) for demo in ids], dtype=bool)
    x = np.arange(n, dtype=float)
    heights = np.maximum(values, 0.0) * BAR_HEIGHT
    stream.log("learner/weight_bars", rerun_call.Boxes2D(
        mins=np.column_stack([x - 0.4, -heights]), sizes=np.column_stack([np.full(n, 0.8), heights]),
        colors=[LABEL_RGBA.get(label or "", UNKNOWN_RGBA) for label in labels],
        labels=[f"{demo} ⚑" if flag else demo for demo, flag in zip(ids, is_flagged)],
        show_labels=True), static=True)  # y grows downwards in a 2-D view: bars go up from y = 0
    if is_flagged.any():
        stream.log("learner/weight_bars/flagged", rerun_call.Boxes2D(
            mins=np.column_stack([x[is_flagged] - 0.4, np.full(is_flagged.sum(), 0.3)]),
            sizes=np.tile([0.8, 0.6], (int(is_flagged.sum()), 1)), colors=FLAG_RGBA), static=True)
    if threshold is not None:
        stream.log("learner/weight_bars/trust_threshold", rerun_call.LineStrips2D(
            [[[-0.6, -threshold * BAR_HEIGHT], [n - 0.4, -threshold * BAR_HEIGHT]]], colors=THRESHOLD_RGBA,
            labels=[f"trust threshold {threshold}"]), static=True)
    stream.log("learner/summary", rerun_call.TextDocument(demonstration_table(ids, values, is_flagged, labels, participants,
                                                                       actions), media_type=rerun_call.MediaType.MARKDOWN),
               static=True)


def demonstration_table(ids: Sequence[str], weights: np.ndarray, flagged: np.ndarray, labels: Sequence[str | None],
                        participants: Sequence[str | None], actions: Sequence[Sequence[str] | None]) -> str:
    """The demonstrations as a markdown table, one row each, in bar order."""
    rows = [
        f"| {i} | {demo} | {who or ''} | {' → '.join(steps) if steps is not None else ''} | {w:.3f} | "
        f"{'⚑ yes' if flag else ''} | {label or ''} |"
        for i, (demo, w, flag, label, who, steps) in enumerate(zip(ids, weights, flagged, labels, participants, actions))
    ]
    header = ["| bar | demonstration | participant | actions | weight | flagged | label |", "|---|---|---|---|---|---|---|"]
    return "\n".join([*header, *rows])


def log_task_graph(stream: RemoteStream, graph: Any, names: Sequence[str],
                   broken: Mapping[str, Sequence[tuple[int, int]]]) -> None:
    """Log the learned task graph and the edges the flagged broke (see the module docstring)."""
    from teabot.task_graph import broken_by, nodes_of, positions

    placed = positions(graph)
    nodes = nodes_of(graph)
    required = set(graph.required)
    stream.log("learner/task_graph", rerun_call.GraphNodes(
        [names[n] for n in nodes], labels=[names[n] for n in nodes], show_labels=True,
        positions=[(GRAPH_SPACING * placed[n][0], GRAPH_SPACING * placed[n][1]) for n in nodes],
        colors=[REQUIRED_RGBA if n in required else OPTIONAL_RGBA for n in nodes]), static=True)
    stream.log("learner/task_graph", rerun_call.GraphEdges([(names[b], names[a]) for b, a in graph.edges],
                                                   graph_type=rerun_call.GraphType.Directed), static=True)
    who = broken_by(broken)
    if not who:
        return
    ends = sorted({n for edge in who for n in edge})
    stream.log("learner/broken_edges", rerun_call.GraphNodes(
        [names[n] for n in ends], labels=[names[n] for n in ends], show_labels=True,
        positions=[(GRAPH_SPACING * placed[n][0], GRAPH_SPACING * placed[n][1]) for n in ends],
        colors=[BROKEN_RGBA] * len(ends)), static=True)
    stream.log("learner/broken_edges", rerun_call.GraphEdges([(names[b], names[a]) for b, a in who],
                                                     graph_type=rerun_call.GraphType.Directed), static=True)
    rows = "\n".join(f"| {names[b]} → {names[a]} | {', '.join(demos)} |" for (b, a), demos in who.items())
    stream.log("learner/broken_edges/who", rerun_call.TextDocument(
        "| edge of the task | broken by |\n|---|---|\n" + rows, media_type=rerun_call.MediaType.MARKDOWN), static=True)
