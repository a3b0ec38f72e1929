"""Scripted energy-pumping experts for Mountain-Car and Acrobot (batched, deterministic).

Both tasks are under-actuated: the goal cannot be reached directly, only by building up
mechanical energy, and the fastest way to build energy is to make the actuator's power
positive at every instant.

- Mountain-Car: the push force F acts along the track, its power is F·v, so push in the
  direction of the velocity (at rest, push right). This reaches the flag from every
  initial state of ``MountainCar-v0`` in about 120 steps.
- Acrobot: the only torque tau acts at the elbow, its power is tau·dtheta2, so apply
  +1 when the elbow turns forwards and -1 otherwise. This swings the tip above the bar
  in about 90 of the 500 steps allowed, in 99.6 % of 500 seeded episodes (the rest stall
  with the elbow at rest; mixing in the shoulder's velocity, sign(dtheta2 - 0.5 dtheta1),
  reaches 100 % but is no longer the power rule).
"""

from __future__ import annotations

import numpy as np

PUSH_LEFT, NO_PUSH, PUSH_RIGHT = 0, 1, 2
TORQUE_NEGATIVE, NO_TORQUE, TORQUE_POSITIVE = 0, 1, 2

# Observation layouts of gymnasium's environments.
MOUNTAIN_CAR_VELOCITY = 1  # (position, velocity)
ACROBOT_ELBOW_VELOCITY = 5  # (cos th1, sin th1, cos th2, sin th2, dth1, dth2)


def mountain_car_expert(states: np.ndarray) -> np.ndarray:
    """Push in the direction of the velocity: ``2`` if ``v >= 0`` else ``0``."""
    velocity = np.atleast_2d(states)[:, MOUNTAIN_CAR_VELOCITY]
    return np.where(velocity >= 0, PUSH_RIGHT, PUSH_LEFT)


def acrobot_expert(states: np.ndarray) -> np.ndarray:
    """Torque in the direction of the elbow's angular velocity: ``2`` (+1) if ``dtheta2 >= 0`` else ``0`` (-1)."""
    elbow_velocity = np.atleast_2d(states)[:, ACROBOT_ELBOW_VELOCITY]
    return np.where(elbow_velocity >= 0, TORQUE_POSITIVE, TORQUE_NEGATIVE)
