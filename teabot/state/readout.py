"""The task state read off the physics: what is in the cup, and where the spoon tip is.

The cup's inner volume is the cylinder site ``cup_inner`` (radius r, half-height h, centre
c, orientation R, all from the model and the current pose): a point p is *in the cup* when
its coordinates q = Rᵀ(p − c) satisfy q_x² + q_y² ≤ r² and |q_z| ≤ h, i.e. between the
inner bottom and the rim, whether the cup stands upright or not. Points are centres of
mass: particle centres, a sugar cube's centre, the teabag's centre of mass.

Bits (``tasks.task.BITS`` order):
- ``water_hot``: the kettle has brought water to at least 90 °C (see :mod:`teabot.state.kettle`;
  its dry-boil guard: an empty kettle heats nothing);
- ``cup_water`` / ``cup_milk``: at least ``min_fraction`` (25 %) of that liquid's particles
  are in the cup — a real pour, not a stray drop;
- ``cup_sugar``: a sugar cube is in the cup; ``cup_teabag``: the teabag is;
- ``stirred``: from :class:`teabot.state.stirring.StirTracker`.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import mujoco
import numpy as np

from teabot.props import (
    CUP_INNER,
    KETTLE_INNER,
    KETTLE_SPOUT_INNER,
    MILK_PREFIX,
    SPOON_TIP,
    SUGAR_CUBES,
    TEABAG,
    WATER_PREFIX,
)


class Contents(NamedTuple):
    """How many of each kind of thing are in the cup."""

    water: int
    milk: int
    sugar: int
    teabag: int


def particle_bodies(model: mujoco.MjModel, prefix: str) -> np.ndarray:
    """Ids of the bodies named ``prefix`` + digits (``water_012``; not ``milk_jug``), in id order."""
    names = ((b, model.body(b).name) for b in range(model.nbody))
    return np.array([b for b, name in names if name.startswith(prefix) and name[len(prefix) :].isdigit()], dtype=int)


def inside_cylinder(local: np.ndarray, radius2: np.ndarray | float, half_height: np.ndarray | float) -> np.ndarray:
    """The containment test: which points ``local`` (..., 3), each in its cylinder's frame, lie
    inside a cylinder of squared radius ``radius2`` and half-height ``half_height`` (broadcast)."""
    radial = local[..., 0] * local[..., 0] + local[..., 1] * local[..., 1]
    return (radial <= radius2) & (np.abs(local[..., 2]) <= half_height)


class CylinderVolume:
    """The inside of a cylinder site, following the site's pose."""

    def __init__(self, model: mujoco.MjModel, site: str) -> None:
        self.site_id = model.site(site).id
        if model.site_type[self.site_id] != mujoco.mjtGeom.mjGEOM_CYLINDER:
            raise ValueError(f"site {site!r} must be a cylinder to describe a volume")
        self.radius, self.half_height = (float(v) for v in model.site_size[self.site_id, :2])

    def local(self, data: mujoco.MjData, points: np.ndarray) -> np.ndarray:
        """``points`` (N, 3) in world coordinates, expressed in the site's frame."""
        rotation = data.site_xmat[self.site_id].reshape(3, 3)
        return (points.reshape(-1, 3) - data.site_xpos[self.site_id]) @ rotation

    def holds(self, local: np.ndarray) -> np.ndarray:
        """Boolean mask: which of the points ``local`` (N, 3), in the site's frame, are inside."""
        return inside_cylinder(local, self.radius**2, self.half_height)

    def contains(self, data: mujoco.MjData, points: np.ndarray) -> np.ndarray:
        """Boolean mask: which of ``points`` (N, 3), in world coordinates, are inside."""
        return self.holds(self.local(data, points))


class CupReadout:
    """Counts the cup's contents and follows the spoon tip, from body and site poses."""

    def __init__(self, model: mujoco.MjModel, min_fraction: float = 0.25) -> None:
        self.cup = CylinderVolume(model, CUP_INNER)
        self.kettle = (CylinderVolume(model, KETTLE_INNER), CylinderVolume(model, KETTLE_SPOUT_INNER))
        self.water = particle_bodies(model, WATER_PREFIX)
        self.milk = particle_bodies(model, MILK_PREFIX)
        self.sugar = np.array([model.body(cube).id for cube in SUGAR_CUBES])
        self.teabag = np.array([model.body(TEABAG.name).id])
        self.spoon_tip = model.site(SPOON_TIP).id
        self.min_water = math.ceil(min_fraction * len(self.water))
        self.min_milk = math.ceil(min_fraction * len(self.milk))
        # Every body whose presence is counted, kind after kind (Contents order), so that one
        # vectorised test per call covers them all; _starts[k] is where kind k begins.
        kinds = (self.water, self.milk, self.sugar, self.teabag)
        self._counted = np.concatenate(kinds)
        self._starts = np.cumsum([0, *(len(kind) for kind in kinds[:-1])])
        # survey()'s scratch: the counted bodies' centres of mass, then the spoon tip.
        self._points = np.empty((len(self._counted) + 1, 3))
        volumes = (self.cup, *self.kettle)
        self._survey_sites = np.array([volume.site_id for volume in volumes])
        self._survey_radius2 = np.array([[volume.radius**2] for volume in volumes])
        self._survey_half_height = np.array([[volume.half_height] for volume in volumes])

    def contents(self, data: mujoco.MjData) -> Contents:
        """What is in the cup now."""
        inside = self.cup.contains(data, data.xipos[self._counted])
        return Contents(*(int(n) for n in np.add.reduceat(inside.astype(int), self._starts)))

    def survey(self, data: mujoco.MjData) -> tuple[np.ndarray, Contents, np.ndarray | None]:
        """What the env's survey needs (every second control tick), in one pass: the mask of
        the water particles in the kettle (its body or its spout), the cup's contents
        (as :meth:`contents`) and the spoon tip in the cup's frame (origin mid-height on the
        axis), or ``None`` when the tip is outside the cup. The containment test
        (:func:`inside_cylinder`) is done here for all points and all three volumes in one
        batched transform."""
        points, n = self._points, len(self._counted)
        np.take(data.xipos, self._counted, axis=0, out=points[:n])
        points[n] = data.site_xpos[self.spoon_tip]
        # Every point in the frames of the three volumes at once (cup, kettle, spout).
        centres = data.site_xpos[self._survey_sites]
        rotations = data.site_xmat[self._survey_sites].reshape(-1, 3, 3)
        local = np.matmul(points[None] - centres[:, None], rotations)
        inside = inside_cylinder(local, self._survey_radius2, self._survey_half_height)
        in_cup = inside[0]
        contents = Contents(*np.add.reduceat(in_cup[:n].astype(int), self._starts).tolist())
        tip = local[0, n] if in_cup[n] else None
        water = slice(0, len(self.water))  # water is the first kind counted
        return inside[1, water] | inside[2, water], contents, tip

    def water_in_cup(self, data: mujoco.MjData) -> np.ndarray:
        """Boolean mask over the water particles: in the cup."""
        return self.cup.contains(data, data.xipos[self.water])

    def bits(self, contents: Contents, water_hot: bool, stirred: bool) -> tuple[int, int, int, int, int, int]:
        """The six task bits from the cup's contents, the kettle and the stirring tracker."""
        return (
            int(water_hot),
            int(contents.water >= self.min_water),
            int(contents.milk >= self.min_milk),
            int(contents.sugar >= 1),
            int(contents.teabag >= 1),
            int(stirred),
        )
