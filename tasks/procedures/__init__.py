"""Procedures beyond tea: tasks as partial orders of steps, participants with habits, mistakes of many kinds,
and real recordings of procedures read from a file (:mod:`tasks.procedures.recordings`).

No tea and no MuJoCo here: a task is a :class:`TaskGraph` of n steps, the state the steps done so
far, and a study (:func:`generate_procedure_study`) gives demonstrations in the learners' own
``(states, actions)`` form, each wrong one with its :class:`Mistake` (kind, and where it goes wrong).
"""

from tasks.procedures.graph import MAX_STEPS, MIN_STEPS, TaskGraph, find_cycle, random_task_graph, topological_order
from tasks.procedures.habits import Habit, make_habit
from tasks.procedures.mistakes import KNOWN_KINDS, LENGTH_KEEPING, MISTAKE_KINDS, Mistake, make_mistake
from tasks.procedures.recordings import RecordedStudy, Recording, RecordingsError, read_recordings, write_recordings
from tasks.procedures.study import (ProcedureDemo, ProcedureStudy, ProcedureStudyDesign, done_so_far,
                                    generate_procedure_study)

__all__ = [
    "KNOWN_KINDS",
    "LENGTH_KEEPING",
    "MAX_STEPS",
    "MIN_STEPS",
    "MISTAKE_KINDS",
    "Habit",
    "Mistake",
    "ProcedureDemo",
    "ProcedureStudy",
    "ProcedureStudyDesign",
    "RecordedStudy",
    "Recording",
    "RecordingsError",
    "TaskGraph",
    "done_so_far",
    "find_cycle",
    "generate_procedure_study",
    "make_habit",
    "make_mistake",
    "random_task_graph",
    "read_recordings",
    "topological_order",
    "write_recordings",
]
