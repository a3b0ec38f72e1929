"""Mistakes in a procedure: what a wrong demonstration does differently from a correct one.

Each kind turns a correct sequence of steps into a wrong one:

* ``skip`` — one required step left out; ``skip-several`` — two or three;
* ``early`` — a step moved to just before a step it needs (the sequence keeps its length);
* ``late`` — a step put off until just after a step that needs it, directly or not (the length
  kept): a step forgotten, then caught up with. In CaptainCook4D's order errors the step furthest
  from where the correct recordings take it is taken late in 77 of 117 recordings (early in 40),
  a median 43 % of the recording away;
* ``swap`` — a step and one it needs, directly or not, exchanged (the length kept);
* ``double`` — a step that is not repeatable done a second time, later;
* ``stop`` — the demonstration stops while a required step is still to do;
* ``compound`` — two of ``skip``, ``early``, ``late``, ``swap``, ``double``, one after the other: a
  demonstration wrong in more than one way (not in :data:`MISTAKE_KINDS`, the single mistakes).

Wrong demonstrations of one study disagree: a mistake's *signature* (the step left out, the
pair put out of order — ``early``, ``late`` and ``swap`` share the pairs —, the step doubled, where it
stops) is not reused while an unused one exists. The ground truth of each mistake is where the
demonstration first goes wrong, read off the task graph (:meth:`TaskGraph.first_violation`):
the index of the step taken wrongly, or the length of the demonstration when it only ends wrong.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Hashable, Sequence

import numpy as np

from tasks.procedures.graph import TaskGraph

MISTAKE_KINDS: tuple[str, ...] = ("skip", "skip-several", "early", "late", "swap", "double", "stop")
# Two single mistakes in one demonstration, drawn from these.
COMPOUND_PARTS: tuple[str, ...] = ("skip", "early", "late", "swap", "double")
KNOWN_KINDS: tuple[str, ...] = (*MISTAKE_KINDS, "compound")
# Kinds after which the demonstration has as many steps as a correct one could.
LENGTH_KEEPING: tuple[str, ...] = ("early", "late", "swap")


@dataclass(frozen=True)
class Mistake:
    """``kind`` (of :data:`MISTAKE_KINDS`); ``at``: the index of the first wrong step (the
    demonstration's length when it only ends wrong); ``step``: the step taken there (``None`` at
    the end); ``involves``: the steps the mistake is about (left out, out of order, doubled)."""

    kind: str
    at: int
    step: int | None
    involves: tuple[int, ...]


def check_kinds(kinds: Sequence[str]) -> tuple[str, ...]:
    """``kinds`` as a tuple, each one of :data:`KNOWN_KINDS`, else ``ValueError`` naming it."""
    for kind in kinds:
        if kind not in KNOWN_KINDS:
            raise ValueError(f"unknown mistake kind {kind!r}; known: {', '.join(KNOWN_KINDS)}")
    return tuple(kinds)


Candidate = tuple[Hashable, Callable[[list[int]], list[int]], tuple[int, ...]]


def _candidates(kind: str, graph: TaskGraph, steps: list[int], rng: np.random.Generator) -> list[Candidate]:
    """Every way (or, for ``skip-several``, a sample of ways) to make ``kind`` of mistake in
    ``steps``: (signature, how, steps involved)."""
    present = sorted(set(steps))
    first: dict[int, int] = {}
    for i, s in enumerate(steps):
        first.setdefault(s, i)
    required = [s for s in present if s in graph.required]
    if kind == "skip":
        return [(("skip", s), lambda q, s=s: [x for x in q if x != s], (s,)) for s in required]
    if kind == "skip-several":
        out: list[Candidate] = []
        for _ in range(3 * len(required)):
            if len(required) < 2:
                break
            chosen = tuple(sorted(int(s) for s in rng.choice(required, size=min(len(required), int(rng.integers(2, 4))),
                                                             replace=False)))
            out.append((("skip", *chosen), lambda q, c=chosen: [x for x in q if x not in c], chosen))
        return out
    if kind == "early":
        return [(("pair", u, v), lambda q, u=u, v=v: _move(q, first[v], first[u]), (u, v))
                for u, v in graph.edges if u in first and v in first]
    if kind == "late":
        return [(("pair", x, y), lambda q, x=x, y=y: _move(q, first[x], first[y]), (x, y))
                for y in present for x in sorted(graph.ancestors[y]) if x in first and first[x] < first[y]]
    if kind == "swap":
        return [(("pair", x, y), lambda q, x=x, y=y: _swap(q, first[x], first[y]), (x, y))
                for y in present for x in sorted(graph.ancestors[y]) if x in first]
    if kind == "double":
        return [(("double", s, p), lambda q, s=s, p=p: q[:p] + [s] + q[p:], (s,))
                for s in present if s not in graph.repeatable for p in range(first[s] + 1, len(steps) + 1)]
    if kind == "stop":
        return [(("stop", p), lambda q, p=p: q[:p], tuple(steps[p:]))
                for p in range(max(1, len(steps) // 2), len(steps))]
    raise ValueError(f"unknown mistake kind {kind!r}; known: {', '.join(MISTAKE_KINDS)}")


def _move(steps: list[int], source: int, target: int) -> list[int]:
    """``steps`` with the step at ``source`` taken out and put back at index ``target``: just before
    the step that was there when it comes from later (``early``), just after it when it comes from
    earlier (``late``)."""
    out = list(steps)
    out.insert(target, out.pop(source))
    return out


def _swap(steps: list[int], i: int, j: int) -> list[int]:
    out = list(steps)
    out[i], out[j] = out[j], out[i]
    return out


def _same_signature(signature: Hashable, used: set[Hashable]) -> bool:
    """Whether a mistake like this one was made already: the same step doubled (wherever) counts."""
    if signature in used:
        return True
    return signature[0] == "double" and any(u[0] == "double" and u[1] == signature[1] for u in used)  # type: ignore[index]


def make_mistake(kind: str, graph: TaskGraph, steps: Sequence[int], rng: np.random.Generator,
                 used: set[Hashable]) -> tuple[list[int], Mistake] | None:
    """``steps`` made wrong by a mistake of ``kind`` that no demonstration made yet (its signature is
    not in ``used``, which is updated), or one already made when every one was; ``None`` when the
    sequence admits no such mistake (nothing to double, nothing after which to stop)."""
    if kind == "compound":
        return _compound(graph, steps, rng, used)
    candidates = _candidates(kind, graph, list(steps), rng)
    order = rng.permutation(len(candidates))
    fresh = [candidates[i] for i in order if not _same_signature(candidates[i][0], used)]
    stale = [candidates[i] for i in order if _same_signature(candidates[i][0], used)]
    for signature, how, involves in fresh + stale:
        wrong = how(list(steps))
        at = graph.first_violation(wrong)
        if at is None:
            continue
        used.add(signature)
        return wrong, Mistake(kind=kind, at=at, step=wrong[at] if at < len(wrong) else None, involves=involves)
    return None


def _compound(graph: TaskGraph, steps: Sequence[int], rng: np.random.Generator,
              used: set[Hashable]) -> tuple[list[int], Mistake] | None:
    """Two different single mistakes of :data:`COMPOUND_PARTS`, the second made in the result of
    the first; ``at`` is where the result first goes wrong, ``involves`` both mistakes' steps."""
    for first_kind, second_kind in (tuple(pair) for pair in rng.permutation(
            [(a, b) for a in COMPOUND_PARTS for b in COMPOUND_PARTS if a != b])):
        first = make_mistake(str(first_kind), graph, steps, rng, used)
        if first is None:
            continue
        second = make_mistake(str(second_kind), graph, first[0], rng, used)
        if second is None:
            continue
        wrong = second[0]
        at = graph.first_violation(wrong)
        if at is None:
            continue
        involves = tuple(sorted(set(first[1].involves) | set(second[1].involves)))
        return wrong, Mistake(kind="compound", at=at, step=wrong[at] if at < len(wrong) else None, involves=involves)
    return None
