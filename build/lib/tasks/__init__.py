"""The symbolic tea task: bits, actions, rules, demonstration files and generators (no MuJoCo)."""

from tasks.adversaries import KINDS, SPREADS, Adversary, adversary_count, assign_adversaries
from tasks.demo_file import FORMAT, DemoFileError, read_demos, write_demos
from tasks.demonstration import LABELS, SOURCES, Demonstration, Step, steps_from
from tasks.orders import MallowsOrder, kendall_distance
from tasks.participants import KETTLE_HABITS, PAPER_PARTICIPANTS, Participant, Script, make_participants
from tasks.study import StudyDesign, Trial, generate_study, plan_study, symbolic_demonstration
from tasks.task import (
    ACTION_BIT,
    ACTION_INDEX,
    ACTIONS,
    BIT_INDEX,
    BITS,
    EMPTY_CUP,
    INGREDIENT_ACTIONS,
    TEA_MADE,
    State,
    is_correct,
    is_terminal,
    rollout,
    transition,
    validate_action,
    validate_state,
    water_was_hot,
)

__all__ = [
    # the task
    "ACTIONS",
    "ACTION_BIT",
    "ACTION_INDEX",
    "BITS",
    "BIT_INDEX",
    "EMPTY_CUP",
    "INGREDIENT_ACTIONS",
    "TEA_MADE",
    "State",
    "is_correct",
    "is_terminal",
    "rollout",
    "transition",
    "validate_action",
    "validate_state",
    "water_was_hot",
    # demonstrations and their file
    "FORMAT",
    "LABELS",
    "SOURCES",
    "DemoFileError",
    "Demonstration",
    "Step",
    "read_demos",
    "steps_from",
    "write_demos",
    # participants, adversaries, studies
    "KETTLE_HABITS",
    "KINDS",
    "PAPER_PARTICIPANTS",
    "SPREADS",
    "Adversary",
    "MallowsOrder",
    "Participant",
    "Script",
    "StudyDesign",
    "Trial",
    "adversary_count",
    "assign_adversaries",
    "generate_study",
    "kendall_distance",
    "make_participants",
    "plan_study",
    "symbolic_demonstration",
]
