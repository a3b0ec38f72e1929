"""Seeded, human-like perturbations of a scripted motion.

A person who makes tea twice never moves the same way twice: the hand aims a few
millimetres off, moves a little faster or slower, tilts the kettle a bit more or less.
:class:`MotionNoise` draws such deviations from truncated normal distributions,

    waypoint  p' = p + scale * clip(N(0, sigma_p^2 I), ±2 sigma_p)      (per axis, metres)
    speed     v' = v * exp(scale * clip(N(0, sigma_v^2), ±2 sigma_v))   (likewise durations of waits)
    angle     a' = a + scale * clip(N(0, sigma_a^2), ±2 sigma_a)         (pour tilt, rad)

so that ``scale = 0`` is the clean script and every deviation stays bounded (the
clip keeps the worst case at twice sigma, where the primitives still succeed). The
default scale, :data:`DEFAULT_NOISE_SCALE` = 1, is an attentive human: 3 mm aim,
±10 % speed, ±3° tilt (1 sigma).
"""

from __future__ import annotations

import math

import numpy as np

DEFAULT_NOISE_SCALE = 1.0
CLIP_SIGMAS = 2.0


class MotionNoise:
    """Perturbations of waypoints, speeds and pour angles, drawn from ``rng``.

    Parameters
    ----------
    rng : the generator every draw comes from (``env.rng``: seeded, reproducible).
    scale : multiplies every deviation; 0 returns the inputs unchanged and draws nothing.
    waypoint_sigma : per-axis standard deviation of a waypoint (m) at scale 1.
    speed_sigma : standard deviation of the log duration factor at scale 1.
    angle_sigma : standard deviation of a pour angle (rad) at scale 1.
    """

    def __init__(
        self,
        rng: np.random.Generator,
        scale: float = DEFAULT_NOISE_SCALE,
        waypoint_sigma: float = 0.003,
        speed_sigma: float = 0.10,
        angle_sigma: float = math.radians(3.0),
    ) -> None:
        if not scale >= 0.0 or not math.isfinite(scale):
            raise ValueError(f"noise scale must be a finite number >= 0, got {scale}")
        self.rng = rng
        self.scale = float(scale)
        self.waypoint_sigma = waypoint_sigma
        self.speed_sigma = speed_sigma
        self.angle_sigma = angle_sigma

    def _deviation(self, sigma: float, size: int | None = None) -> np.ndarray | float:
        """``scale * clip(N(0, sigma^2), ±CLIP_SIGMAS sigma)``; zero without a draw at scale 0."""
        if self.scale == 0.0:
            return np.zeros(size) if size else 0.0
        draw = np.clip(self.rng.normal(0.0, sigma, size), -CLIP_SIGMAS * sigma, CLIP_SIGMAS * sigma)
        return self.scale * draw

    def waypoint(self, position: np.ndarray, fraction: float = 1.0) -> np.ndarray:
        """A perturbed copy of a 3-D target position (m); ``fraction`` scales the deviation
        (people aim more carefully at what they are about to touch)."""
        return np.asarray(position, dtype=float) + fraction * self._deviation(self.waypoint_sigma, 3)

    def speed(self, speed: float) -> float:
        """A perturbed speed: the same motion done a little faster or slower."""
        return float(speed * math.exp(self._deviation(self.speed_sigma)))

    def duration(self, seconds: float) -> float:
        """A perturbed duration of a wait (a pour held a little longer or shorter)."""
        return float(seconds * math.exp(self._deviation(self.speed_sigma)))

    def angle(self, radians: float) -> float:
        """A perturbed tilt angle (rad)."""
        return float(radians + self._deviation(self.angle_sigma))
