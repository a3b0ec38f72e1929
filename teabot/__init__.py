"""teabot: the embodiment — a simulated ABB YuMi that makes tea in MuJoCo."""

from __future__ import annotations

import importlib
from typing import Any

# Public name -> the module that defines it. Imported on first use, so that MuJoCo and
# Rerun load only when needed and `teabot learn` and friends start fast.
_LAZY: dict[str, str] = {
    "TeaEnv": "teabot.env",
    "Recorder": "teabot.recording",
    "ClosedLoopExecutor": "teabot.closed_loop",
    "Episode": "teabot.closed_loop",
}

__all__ = list(_LAZY)


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'teabot' has no attribute {name!r}")
