"""The electric kettle's heating model: a latching switch, a heater and Newton cooling.

The water in the kettle has one temperature T (°C). The switch latches *on* when the
push button is pressed at least ``latch_depth`` deep (a rising edge of the button's slide
joint, read off the physics), and the heater then raises T at ``heating_rate`` (°C per
simulated second; time-compressed, so that 20 °C water boils in about 3 s instead of
3 minutes). At ``boil_at`` the kettle switches itself off, like a real one. At all times
the water loses heat to the room by Newton's law,

    dT/dt = heating_rate · [on] − (T − ambient) / cooling_time,

integrated exactly over each step it is given for the cooling part (cooling_time is real: a
kettle of boiled water stays above 90 °C for about ten simulated minutes).

Like a real kettle's dry-boil guard, the switch does not latch while the kettle holds (almost)
no water, and the heater cuts out when it runs dry: ``water_hot`` means that there is, or was
just poured, water at 90 °C — an empty kettle switched on heats nothing. T is then the
temperature of the water the kettle last held.
"""

from __future__ import annotations

import math

import numpy as np

from teabot.props import KETTLE_BUTTON_LATCH_DEPTH

AMBIENT_C = 20.0
HOT_C = 90.0  # the task's water_hot threshold


class KettleHeater:
    """The heater state (switch and water temperature), advanced once per control tick.

    Parameters are hyper-parameters of the model; ``temperature_`` and ``on_`` are the state.
    """

    def __init__(
        self,
        heating_rate: float = 25.0,
        boil_at: float = 100.0,
        ambient: float = AMBIENT_C,
        cooling_time: float = 4500.0,
        latch_depth: float = KETTLE_BUTTON_LATCH_DEPTH,
    ) -> None:
        self.heating_rate = heating_rate
        self.boil_at = boil_at
        self.ambient = ambient
        self.cooling_time = cooling_time
        self.latch_depth = latch_depth
        self.reset()

    def reset(self, temperature: float | None = None) -> None:
        """Switch off, water at ``temperature`` (default: room temperature), button released."""
        self.temperature_ = self.ambient if temperature is None else float(temperature)
        self.on_ = False
        self.pressed_ = False  # the button was down at the last update (the latch acts on a fresh press)

    @property
    def boil_time(self) -> float:
        """Seconds of heating from room temperature to the boil (ignoring the slow cooling)."""
        return (self.boil_at - self.ambient) / self.heating_rate

    def update(self, button_depth: float, dt: float, holds_water: bool = True) -> None:
        """Advance by ``dt`` seconds with the button pressed ``button_depth`` metres deep;
        ``holds_water``: the kettle holds enough water to heat (the physics says, see the env)."""
        pressed = button_depth >= self.latch_depth
        if pressed and not self.pressed_ and self.temperature_ < self.boil_at:
            self.on_ = True
        if not holds_water:
            self.on_ = False  # run dry: the guard cuts the heater out
        self.pressed_ = pressed
        decay = math.exp(-dt / self.cooling_time)
        self.temperature_ = self.ambient + (self.temperature_ - self.ambient) * decay
        if self.on_:
            self.temperature_ = min(self.temperature_ + self.heating_rate * dt, self.boil_at)
            if self.temperature_ >= self.boil_at:
                self.on_ = False

    @property
    def hot(self) -> bool:
        """The task's ``water_hot``: the water is at least 90 °C."""
        return self.temperature_ >= HOT_C


class ParticleTemperatures:
    """The temperature of each water particle (°C).

    A particle inside the kettle takes the kettle's water temperature; outside it cools to
    the room by Newton's law with ``cooling_time`` (a small volume: faster than the kettle).
    """

    def __init__(self, n_particles: int, ambient: float = AMBIENT_C, cooling_time: float = 900.0) -> None:
        self.n_particles = n_particles
        self.ambient = ambient
        self.cooling_time = cooling_time
        self.reset()

    def reset(self) -> None:
        """Every particle at room temperature."""
        self.temperatures_ = np.full(self.n_particles, self.ambient)

    def update(self, in_kettle: np.ndarray, kettle_temperature: float, dt: float) -> None:
        """Advance by ``dt`` seconds; ``in_kettle`` is a boolean mask over the particles."""
        decay = math.exp(-dt / self.cooling_time)
        temperatures = self.temperatures_  # in place: this runs at every survey (25 Hz)
        temperatures -= self.ambient
        temperatures *= decay
        temperatures += self.ambient
        temperatures[in_kettle] = kettle_temperature
