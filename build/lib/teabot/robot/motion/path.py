"""Straight-line Cartesian paths with a minimum-jerk time law.

A TCP moves from pose ``(p0, R0)`` to ``(p1, R1)`` as

    p(t) = p0 + s(t) (p1 - p0),     R(t) = R0 exp(s(t) log(R0^T R1)),

a straight segment in space and a single-axis rotation (geodesic on SO(3)), both timed by the
minimum-jerk law ``s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5`` with ``tau = t / T``. It starts and
ends at rest with zero acceleration; its peak rate is ``15/8`` of the mean rate, so a duration
``T = 15/8 * max(|p1 - p0| / v_max, angle / w_max)`` keeps the TCP below both speed limits.
"""

from __future__ import annotations

import mink
import numpy as np

PEAK_TO_MEAN_RATE: float = 15.0 / 8.0


def min_jerk(tau: float) -> float:
    """Minimum-jerk progress s in [0, 1] at normalised time tau (clipped to [0, 1])."""
    tau = min(max(tau, 0.0), 1.0)
    return tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau))


def min_jerk_rate(tau: float) -> float:
    """ds/dtau of :func:`min_jerk`: 30 tau^2 (1 - tau)^2 (zero outside [0, 1])."""
    if not 0.0 < tau < 1.0:
        return 0.0
    return 30.0 * tau**2 * (1.0 - tau) ** 2


def as_rotation(orientation: np.ndarray) -> mink.SO3:
    """An SO3 from a unit quaternion (w, x, y, z) or a 3x3 rotation matrix."""
    orientation = np.asarray(orientation, dtype=float)
    if orientation.shape == (4,):
        return mink.SO3(wxyz=orientation / np.linalg.norm(orientation))
    if orientation.shape == (3, 3):
        return mink.SO3.from_matrix(orientation)
    raise ValueError(
        f"orientation must be a quaternion (4,) or a rotation matrix (3, 3), got shape {orientation.shape}"
    )


class CartesianPath:
    """A straight, minimum-jerk-timed TCP path between two world poses.

    Args:
        start, end: the poses at t = 0 and t = duration.
        max_speed: TCP speed limit (m/s).
        max_angular_speed: TCP rotation-rate limit (rad/s).
        min_duration: shortest duration (s), so that tiny moves still settle.
    """

    def __init__(
        self, start: mink.SE3, end: mink.SE3, max_speed: float, max_angular_speed: float, min_duration: float
    ) -> None:
        self.start_position = start.translation()
        self.delta_position = end.translation() - self.start_position
        self.start_rotation = start.rotation()
        self.rotation_vector = (self.start_rotation.inverse() @ end.rotation()).log()
        self.distance = float(np.linalg.norm(self.delta_position))
        self.angle = float(np.linalg.norm(self.rotation_vector))
        self.duration = max(
            PEAK_TO_MEAN_RATE * self.distance / max_speed,
            PEAK_TO_MEAN_RATE * self.angle / max_angular_speed,
            min_duration,
        )

    def stretch_to(self, duration: float) -> None:
        """Slow down to last at least ``duration`` (s), e.g. to arrive together with another path."""
        self.duration = max(self.duration, duration)

    def pose_at(self, t: float) -> mink.SE3:
        """The TCP pose at time t (s); held at the end pose after the duration."""
        s = min_jerk(t / self.duration)
        rotation = self.start_rotation @ mink.SO3.exp(s * self.rotation_vector)
        return mink.SE3.from_rotation_and_translation(rotation, self.start_position + s * self.delta_position)
