"""What the recorder and its lanes read from an environment: :class:`RecordableEnv` (``teabot.TeaEnv`` is one)."""

from __future__ import annotations

from typing import Any, Protocol

import mujoco


class RecordableEnv(Protocol):
    """What the recorder reads from an environment (``teabot.TeaEnv`` provides it)."""

    model: mujoco.MjModel
    data: mujoco.MjData
    kettle: Any  # the heating model; ``kettle.temperature_`` is its water's temperature (°C)
    readout: Any  # the cup's readout and the stirring tracker (teabot.state), for :mod:`.task_lanes`
    stir: Any

    @property
    def sim_time(self) -> float: ...

    @property
    def actor(self) -> Any: ...  # the robot acting in the scene: its ``motion`` feeds the IK lanes

    def add_observer(self, callback: Any) -> None: ...

    def remove_observer(self, callback: Any) -> None: ...

    def state(self) -> tuple[int, ...]: ...

    def water_temperature(self) -> float | None: ...
