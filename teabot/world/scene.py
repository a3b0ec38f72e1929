"""Compose the tea scene with ``mujoco.MjSpec``: arena + YuMi + props, attached, not copied.

The arena (``assets/arena.xml``) is the parent spec. The robot (``assets/yumi.xml``, which
places its base body 0.10 m above its world plane) is attached at the world origin, so it
stands on the table top (z = 0) facing +x, and brings its keyframes along. Each prop file
``assets/props/<entry>.xml`` is attached in a frame at the entry's position on the table;
the kettle and the milk jug are turned about z so that their spouts point at the cup. All
files name their elements in full (``cup``, ``tcp_l``, ``water_012``), so they are attached
with an empty prefix.

On top of the files the composition adds what only the whole scene knows: the physics
options and, per hand and graspable prop, an inactive weld ``grasp_{l,r}_<prop>`` from the
hand body to the prop (see :mod:`teabot.robot.grasp`).
"""

from __future__ import annotations

import contextlib
import math
import warnings
from dataclasses import dataclass
from typing import Iterator, Mapping

import mujoco

from teabot.assets import ASSETS

from teabot.world.layout import XY
from teabot.robot.model import ARMS, gripper_body_name
from teabot.props import CUP, GRASPABLE, PROP_FILES, PROPS

ARENA_FILE = ASSETS / "arena.xml"
ROBOT_FILE = ASSETS / "yumi.xml"
SPOUTED = tuple(prop.name for prop in PROPS if prop.spouted)  # turned to point their spout (+x) at the cup

# Physics: 4 ms steps, implicit-in-velocity integration (the robot's servo damping), the
# CG solver (about 6 iterations per step on average over an episode, up to the cap of 50
# in a disturbed pile of particles; the cap bounds a bad step: at 20 a squeezed sugar cube
# could slip out of the pinch), and sleeping, so that props and liquid at rest drop out of
# the pipeline until something touches them. At 4 ms Newton costs about twice CG's time
# per episode here (a pile of 56 awake particles in the cup: ~180 contacts); at 2 ms the
# ranking was the other way round. MuJoCo raises any contact time constant below two
# steps (solref 4-5 ms on the particles, cubes, teabag, cup and the robot's default) to
# 8 ms: those contacts are softer than at 2 ms, and a pinched cube or tag sinks a few
# millimetres into the pads (the gripper's stall test allows for it). The sleep
# tolerance is 3 mm/s instead of MuJoCo's 1 mm/s: a pile of frictionless particles
# creeps at 1-2 mm/s for many seconds (its container rocks by hundredths of a degree),
# which kept the whole jug awake. Friction cones stay MuJoCo's default (pyramidal,
# impratio 1): elliptic cones with impratio 10 stop a friction grasp from creeping, but in
# this scene they are unstable (pressing the kettle's button with 6 N launched the kettle
# off the table at impratio >= 5); held props are kept by the grasp weld instead.
TIMESTEP = 0.004
SLEEP_TOLERANCE = 0.003
SOLVER_ITERATIONS = 50
LINESEARCH_ITERATIONS = 10

_EMPTY_PREFIX_WARNING = "Attaching a spec with an empty prefix"


@dataclass(frozen=True)
class Scene:
    """A compiled tea scene.

    ``groups`` maps each layout entry to the free bodies its file holds (the kettle and its
    water particles, the bowl and its cubes, ...): they are placed, and jittered, together.
    """

    model: mujoco.MjModel
    groups: dict[str, tuple[str, ...]]


def spout_yaw(position: XY, target: XY) -> float:
    """The rotation about z (rad) that turns a prop's +x axis from ``position`` to ``target``."""
    return math.atan2(target[1] - position[1], target[0] - position[0])


def build_scene(layout: Mapping[str, XY], sleep: bool = True) -> Scene:
    """Compose and compile the scene with each entry of ``layout`` at its (x, y) position.

    ``layout`` must name every entry of :data:`teabot.props.PROP_FILES` (see
    :func:`teabot.world.layout.validate_layout`). ``sleep`` enables MuJoCo's sleeping islands.
    """
    missing = [name for name in PROP_FILES if name not in layout]
    if missing:
        raise ValueError(f"layout lacks {', '.join(missing)}")
    spec = mujoco.MjSpec.from_file(str(ARENA_FILE))
    _set_physics(spec, sleep)
    groups: dict[str, tuple[str, ...]] = {}
    with _empty_prefix_allowed():
        robot = mujoco.MjSpec.from_file(str(ROBOT_FILE))
        robot.option.timestep = TIMESTEP  # the file's own 2 ms would conflict with the scene's step
        spec.attach(robot, frame=spec.worldbody.add_frame(), prefix="")
        for name in PROP_FILES:
            prop = mujoco.MjSpec.from_file(str(ASSETS / "props" / f"{name}.xml"))
            groups[name] = tuple(body.name for body in prop.worldbody.bodies)
            x, y = layout[name]
            yaw = spout_yaw((x, y), layout[CUP.name]) if name in SPOUTED else 0.0
            frame = spec.worldbody.add_frame(pos=[x, y, 0.0], quat=[math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)])
            spec.attach(prop, frame=frame, prefix="")
        _add_grasp_welds(spec)
        model = spec.compile()
    return Scene(model=model, groups=groups)


def _set_physics(spec: mujoco.MjSpec, sleep: bool) -> None:
    option = spec.option
    option.timestep = TIMESTEP
    option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    option.solver = mujoco.mjtSolver.mjSOL_CG
    option.iterations = SOLVER_ITERATIONS
    option.ls_iterations = LINESEARCH_ITERATIONS
    option.sleep_tolerance = SLEEP_TOLERANCE
    if sleep:
        option.enableflags |= mujoco.mjtEnableBit.mjENBL_SLEEP
    else:
        option.enableflags &= ~int(mujoco.mjtEnableBit.mjENBL_SLEEP)


def _add_grasp_welds(spec: mujoco.MjSpec) -> None:
    """An inactive weld per (hand, graspable prop); its relative pose is set when it engages."""
    for hand in ARMS:
        hand_body = gripper_body_name(hand)
        for prop in GRASPABLE:
            spec.add_equality(
                name=f"grasp_{hand}_{prop}",
                type=mujoco.mjtEq.mjEQ_WELD,
                objtype=mujoco.mjtObj.mjOBJ_BODY,
                name1=hand_body,
                name2=prop,
                active=False,
            )


@contextlib.contextmanager
def _empty_prefix_allowed() -> Iterator[None]:
    """Silence MuJoCo's one warning about empty attach prefixes, pass every other on.

    The files name their elements in full, so the empty prefix is intended; the warning
    concerns saving the composed spec back to XML, which the scene never does.
    """
    previous = mujoco.get_mju_user_warning()

    def forward(message: str) -> None:
        if not message.startswith(_EMPTY_PREFIX_WARNING):
            warnings.warn(f"MuJoCo: {message}", RuntimeWarning, stacklevel=2)

    mujoco.set_mju_user_warning(forward)
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=_EMPTY_PREFIX_WARNING)
            yield
    finally:
        mujoco.set_mju_user_warning(previous)
