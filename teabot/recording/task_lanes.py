"""The task state in detail: how much liquid the cup holds, the kettle's switch and heater, the stir.

The bits say *whether*; these lanes say *how far*:

- ``state/cup_liquid`` (%): the share of the water and of the milk particles that are in the
  cup (:meth:`teabot.state.readout.CupReadout.contents`) against the threshold
  ``cup_water`` / ``cup_milk`` ask for (``min_water / n_water``, 25 % rounded up to a particle);
- ``state/kettle/switch`` (``pressed`` / ``released``: the button at least its latch depth
  down) and ``state/kettle/heater`` (``on`` / ``off``: :attr:`KettleHeater.on_`), lanes
  logged when they change;
- ``state/stirring`` (turns): the spoon tip's accumulated angle around the cup's axis,
  ``|A| / 2π`` (:class:`teabot.state.stirring.StirTracker`), against the one full turn
  ``stirred`` asks for.
"""

from __future__ import annotations

import math

import numpy as np

from teabot.recording.buffers import TIMELINE, ScalarBuffer
from teabot.recording.recordable import RecordableEnv
from teabot.recording.remote import RemoteStream, rerun_call

ON_RGBA, OFF_RGBA = 0x43A047FF, 0x9E9E9EFF


class TaskLanes:
    """Samples the cup's liquids, the kettle and the stirring tracker of a ``TeaEnv``."""

    def __init__(self, env: RecordableEnv, stream: RemoteStream) -> None:
        self.env = env
        readout = env.readout
        self.n_water, self.n_milk = max(len(readout.water), 1), max(len(readout.milk), 1)
        self.thresholds = (100.0 * readout.min_water / self.n_water, 100.0 * readout.min_milk / self.n_milk)
        self.liquid = ScalarBuffer("state/cup_liquid", 4)
        self.stirring = ScalarBuffer("state/stirring", 2)
        self.lanes: dict[str, str] = {}
        stream.log("state/cup_liquid", rerun_call.SeriesLines(
            names=["water in the cup", "milk in the cup", "cup_water threshold", "cup_milk threshold"],
            colors=np.array([0x1E88E5FF, 0xBDBDBDFF, 0x90CAF9FF, 0x757575FF], dtype=np.uint32)), static=True)
        stream.log("state/stirring", rerun_call.SeriesLines(names=["spoon angle (turns)", "full turn"]), static=True)
        for lane, values in (("switch", ["pressed", "released"]), ("heater", ["on", "off"])):
            stream.log(f"state/kettle/{lane}", rerun_call.StateConfiguration(values=values, colors=[ON_RGBA, OFF_RGBA]),
                       static=True)

    def sample(self, t: float, stream: RemoteStream) -> None:
        """Read the cup, the kettle and the stir at simulated time ``t`` (the env's frames current)."""
        env = self.env
        contents = env.readout.contents(env.data)
        self.liquid.append(t, [100.0 * contents.water / self.n_water, 100.0 * contents.milk / self.n_milk,
                               *self.thresholds])
        self.stirring.append(t, [abs(env.stir.angle_) / (2 * math.pi), env.stir.full_turn / (2 * math.pi)])
        self._lane(t, stream, "switch", "pressed" if env.kettle.pressed_ else "released")
        self._lane(t, stream, "heater", "on" if env.kettle.on_ else "off")

    def _lane(self, t: float, stream: RemoteStream, lane: str, value: str) -> None:
        if self.lanes.get(lane) != value:
            self.lanes[lane] = value
            stream.set_time(TIMELINE, duration=t)
            stream.log(f"state/kettle/{lane}", rerun_call.StateChange(state=value))

    def send(self, stream: RemoteStream) -> None:
        self.liquid.send(stream)
        self.stirring.send(stream)
