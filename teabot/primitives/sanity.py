"""What must hold for an action's outcome to be believed: the props stand, the physics is sound.

Two checks that :meth:`teabot.primitives.Robot.execute` makes around every primitive, whatever it
reports of itself:

- **Knocked over.** A prop (:data:`STANDING`: the cup, kettle, jug, sugar bowl and spoon) whose
  z axis is more than :data:`FALLEN_TILT` from the vertical lies on its side. An action that
  needs it (:data:`NEEDS`: a pour needs its container and the cup, ``stir`` the spoon, the
  kettle's switch the kettle, ...) does not start when it already lies so — a person would
  see that (a spoon lying down is not in its holder: its handle cannot be taken from above,
  which ended in ``grasp_failed``), and the arm would only push into it (the audit found ``timeout``
  and ``unreachable`` there) — and an action that knocks a prop over has failed, even if
  its bit went to 1.
- **Unstable.** MuJoCo counts its warnings in ``data.warning`` (``mjWARN_BADCTRL`` for a NaN
  or huge servo target, ``mjWARN_BADQACC`` for a blown-up step, which also resets the
  state, ``mjWARN_CONTACTFULL``, ...). Any warning raised during the action fails it: what
  the physics shows after it cannot be trusted. A servo target, position or velocity that is
  not a finite number already (:func:`unsound`) fails it before it moves.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from teabot.props import CUP, KETTLE, MILK_JUG, SPOON, SUGAR_BOWL

if TYPE_CHECKING:
    from teabot.world.env import TeaEnv

# A prop tilted this far no longer stands on its base (the spoon: no longer stands in its holder,
# which keeps it within a few degrees of upright, handle up; the primitive takes it from above).
FALLEN_TILT = math.radians(45.0)
# The props an action may knock over: those whose z axis stands up when they are where they belong.
STANDING: tuple[str, ...] = (CUP.name, KETTLE.name, MILK_JUG.name, SUGAR_BOWL.name, SPOON.name)
NEEDS: dict[str, tuple[str, ...]] = {
    "switch_kettle": (KETTLE.name,),
    "add_water": (KETTLE.name, CUP.name),
    "add_milk": (MILK_JUG.name, CUP.name),
    "add_sugar": (SUGAR_BOWL.name, CUP.name),  # the cube is taken from the bowl
    "add_teabag": (CUP.name,),
    "stir": (SPOON.name, CUP.name),  # a spoon lying down cannot be taken by its handle from above
}
WARNING_NAMES: tuple[str, ...] = tuple(mujoco.mjtWarning(i).name for i in range(mujoco.mjtWarning.mjNWARNING.value))


def tilt(env: TeaEnv, body: str) -> float:
    """Angle (rad) between ``body``'s z axis and the world's vertical, read off the physics."""
    return float(math.acos(float(np.clip(env.data.body(body).xmat[8], -1.0, 1.0))))


def lying(env: TeaEnv, props: tuple[str, ...]) -> dict[str, float]:
    """Those of ``props`` that lie on their side, with their tilt (degrees)."""
    tilts = {name: tilt(env, name) for name in props}
    return {name: math.degrees(angle) for name, angle in tilts.items() if angle > FALLEN_TILT}


def describe_lying(fallen: dict[str, float], when: str) -> str:
    """``the cup lies on its side (tilted 88 deg) before add_water began``."""
    props = ", ".join(f"the {name.replace('_', ' ')} (tilted {angle:.0f} deg)" for name, angle in fallen.items())
    return f"{props} {'lies' if len(fallen) == 1 else 'lie'} on {'its' if len(fallen) == 1 else 'their'} side {when}"


def warning_counts(env: TeaEnv) -> np.ndarray:
    """MuJoCo's warning counters now (one per ``mjtWarning``), a copy."""
    return np.array([env.data.warning[i].number for i in range(len(WARNING_NAMES))])


def new_warnings(before: np.ndarray, env: TeaEnv) -> str | None:
    """``None`` when MuJoCo raised no warning since ``before`` (:func:`warning_counts`), else which
    and how often, e.g. ``mjWARN_BADCTRL x255``."""
    raised = warning_counts(env) - before
    if not raised.any():
        return None
    return "MuJoCo warned: " + ", ".join(f"{WARNING_NAMES[i]} x{int(n)}" for i, n in enumerate(raised) if n > 0)


def unsound(env: TeaEnv) -> str | None:
    """``None`` when every servo target, position and velocity is a finite number, else which is not.

    Checked before an action moves: a NaN servo target would make MuJoCo warn
    (``mjWARN_BADCTRL``) at every step, and the motion layer, which resumes from the servo
    targets, cannot plan from one."""
    for name in ("ctrl", "qpos", "qvel"):
        bad = np.flatnonzero(~np.isfinite(getattr(env.data, name)))
        if bad.size:
            return f"{name}[{int(bad[0])}] is {getattr(env.data, name)[bad[0]]} ({bad.size} not finite) before the action"
    return None
