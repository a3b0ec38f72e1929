"""The symbolic tea task: bits, actions, rules, demonstration files and generators (no MuJoCo)."""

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
    transition,
    validate_action,
    validate_state,
    water_was_hot,
)

__all__ = [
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
    "transition",
    "validate_action",
    "validate_state",
    "water_was_hot",
]
