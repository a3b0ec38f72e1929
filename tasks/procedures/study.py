"""A study of a procedure: D demonstrations by a few participants with habits, k of them wrong.

:func:`generate_procedure_study` draws the task (:func:`random_task_graph`), a habit per
participant, the trials (participants take turns), which k trials go wrong and how
(:mod:`tasks.procedures.mistakes`; the kinds of the mixture in turn, each wrong demonstration
its own mistake). Randomness comes in independent streams keyed by ``(seed, stream, ...)``, so
the same design gives the same study.

The demonstrations are what the learners read (:mod:`learners.demos`): ``arrays()`` gives
``(states (T + 1, n), actions (T,))``, the state before each step and the final state, one bit
per step ("done so far"), action ``s`` doing step ``s``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Hashable, Sequence

import numpy as np

from tasks.procedures.graph import MAX_STEPS, MIN_STEPS, TaskGraph, random_task_graph
from tasks.procedures.habits import Habit, make_habit
from tasks.procedures.mistakes import MISTAKE_KINDS, Mistake, check_kinds, make_mistake

MAX_PROCEDURE_DEMOS = 1000
_GRAPH, _HABIT, _TRIAL, _ASSIGN, _MISTAKE = range(5)


def _stream(seed: int, *key: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=key))


def done_so_far(steps: Sequence[int], n_steps: int) -> np.ndarray:
    """The states of a sequence of steps, ``(T + 1, n)`` of 0/1: the steps done before each one, then at the end."""
    states = np.zeros((len(steps) + 1, n_steps), dtype=np.int8)
    for t, s in enumerate(steps):
        states[t + 1] = states[t]
        states[t + 1, s] = 1
    return states


@dataclass(frozen=True)
class ProcedureDemo:
    """One demonstration: who, the steps taken, ``label`` (``"correct"`` or ``"adversarial"``) and,
    when wrong, its :class:`Mistake`."""

    id: str
    participant: str
    steps: tuple[int, ...]
    n_steps: int
    label: str
    mistake: Mistake | None = None

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """``(states (T + 1, n), actions (T,))`` as :mod:`learners` reads them."""
        return done_so_far(self.steps, self.n_steps), np.asarray(self.steps, dtype=int)


def _integer(name: str, value: object, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not low <= value <= high:
        raise ValueError(f"{name} must be an integer in {low} ... {high}, got {value!r}")
    return int(value)


@dataclass(frozen=True)
class ProcedureStudyDesign:
    """``n_steps`` (5 ... 30), ``n_demos`` D, ``n_wrong`` k (0 ... D), ``mistakes`` (the kinds the
    wrong ones take in turn), ``participants`` (default: one per six demonstrations, at least two),
    ``seed``; ``dispersion`` (how much a participant's order varies between trials), ``depth``
    (layers of the task graph; ``None``: drawn), ``optional_share``, ``repeatable_share``."""

    n_steps: int = 10
    n_demos: int = 20
    n_wrong: int = 0
    mistakes: tuple[str, ...] = MISTAKE_KINDS
    participants: int | None = None
    seed: int = 0
    dispersion: float = 0.6
    depth: int | None = None
    optional_share: float = 0.1
    repeatable_share: float = 0.1

    def __post_init__(self) -> None:
        object.__setattr__(self, "mistakes", tuple(self.mistakes))
        _integer("n_steps", self.n_steps, MIN_STEPS, MAX_STEPS)
        _integer("n_demos", self.n_demos, 1, MAX_PROCEDURE_DEMOS)
        if isinstance(self.n_wrong, (int, np.integer)) and not isinstance(self.n_wrong, bool) and self.n_wrong > self.n_demos:
            raise ValueError(f"n_wrong = {self.n_wrong} wrong demonstrations of n_demos = {self.n_demos}: "
                             "k must be at most D")
        _integer("n_wrong", self.n_wrong, 0, self.n_demos)
        _integer("seed", self.seed, 0, 2**63 - 1)
        _integer("participants", self.n_participants, 1, self.n_demos)
        if self.depth is not None:
            _integer("depth", self.depth, 2, self.n_steps)
        check_kinds(self.mistakes)
        if self.n_wrong and not self.mistakes:
            raise ValueError("n_wrong > 0 needs at least one mistake kind")
        if not self.dispersion >= 0:
            raise ValueError(f"dispersion must be >= 0, got {self.dispersion}")

    @property
    def n_participants(self) -> int:
        return self.participants if self.participants is not None else max(2, min(self.n_demos, round(self.n_demos / 6)))


@dataclass(frozen=True)
class ProcedureStudy:
    """The design, the task, each participant's habit and the demonstrations (participants in turn)."""

    design: ProcedureStudyDesign
    graph: TaskGraph
    habits: tuple[Habit, ...]
    demos: tuple[ProcedureDemo, ...]

    def arrays(self) -> list[tuple[np.ndarray, np.ndarray]]:
        return [demo.arrays() for demo in self.demos]

    @property
    def wrong(self) -> np.ndarray:
        """(D,) bool: which demonstrations are wrong."""
        return np.array([demo.label == "adversarial" for demo in self.demos], dtype=bool)

    @property
    def groups(self) -> list[str]:
        return [demo.participant for demo in self.demos]


def generate_procedure_study(design: ProcedureStudyDesign) -> ProcedureStudy:
    """The study of ``design`` (see the module docstring)."""
    graph = random_task_graph(design.n_steps, _stream(design.seed, _GRAPH), depth=design.depth,
                              optional_share=design.optional_share, repeatable_share=design.repeatable_share)
    habits = tuple(make_habit(graph, _stream(design.seed, _HABIT, p), design.dispersion)
                   for p in range(design.n_participants))
    assign = _stream(design.seed, _ASSIGN)
    wrong = set(int(d) for d in assign.choice(design.n_demos, size=design.n_wrong, replace=False))
    kinds = [design.mistakes[i % len(design.mistakes)] for i in assign.permutation(max(design.n_wrong, 1))]
    used: set[Hashable] = set()
    demos = []
    width = len(str(design.n_demos))
    for d in range(design.n_demos):
        p = d % design.n_participants
        steps = habits[p].perform(graph, _stream(design.seed, _TRIAL, d))
        label, mistake = "correct", None
        if d in wrong:
            rng = _stream(design.seed, _MISTAKE, d)
            kind = kinds[len([w for w in wrong if w < d])]
            for option in (kind, *(k for k in MISTAKE_KINDS if k != kind)):  # one that this sequence admits
                made = make_mistake(option, graph, steps, rng, used)
                if made is not None:
                    steps, mistake = made
                    break
            label = "adversarial"
        demos.append(ProcedureDemo(id=f"d{d:0{width}d}", participant=f"p{p + 1}", steps=tuple(steps),
                                   n_steps=design.n_steps, label=label, mistake=mistake))
    return ProcedureStudy(design=design, graph=graph, habits=habits, demos=tuple(demos))
