"""teabot: the embodiment — a simulated ABB YuMi that makes tea in MuJoCo.

One folder per concept: ``world`` (the scene, its props and ``TeaEnv``), ``state`` (the
six task bits read off the physics: readout, kettle, stirring), ``robot`` (the YuMi's
model, the grasp assist and the motion layer), ``primitives`` (one motion primitive per
action), ``run`` (closed-loop execution, demonstrations performed by the robot, the
learning glue and the ``teabot run`` pipeline), ``envs`` (the task as dm_env and Gymnasium
environments, Minari datasets), ``recording`` (Rerun), ``cli`` (the ``teabot`` command) and
``experiments`` (the paper's studies).
"""

from __future__ import annotations

import importlib
from typing import Any

from teabot.assets import ASSETS

# Public name -> the module that defines it. Imported on first use, so that MuJoCo and
# Rerun load only when needed and `teabot learn` and friends start fast.
_LAZY: dict[str, str] = {
    "TeaEnv": "teabot.world.env",
    "Recorder": "teabot.recording.recorder",
    "ClosedLoopExecutor": "teabot.run.closed_loop",
    "ClosedLoopEpisode": "teabot.run.closed_loop",
}

__all__ = ["ASSETS", *_LAZY]


# Gymnasium ids teabot/Tea-v0 and teabot/TeaControl-v0 (entry-point strings; no MuJoCo import),
# registered when Gymnasium is imported: not here, so that ``teabot``'s start is instant.
importlib.import_module("teabot.envs").register_when_imported()


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'teabot' has no attribute {name!r}")
