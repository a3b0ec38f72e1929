"""``TeaEnv``: the tea scene in MuJoCo, stepped with its heating, temperatures and stirring.

All stepping goes through :meth:`TeaEnv.step`. It advances MuJoCo in physics steps of
4 ms and, once every control tick (``control_dt`` = 20 ms of simulated time, 50 Hz), also
advances what MuJoCo does not model: the kettle's switch latch and heater
(:mod:`teabot.state.kettle`), every second tick the temperature of every water particle and the
stirring tracker (:mod:`teabot.state.stirring`), and then calls the observers. The six task bits are read off
the physics by :meth:`TeaEnv.state` (:mod:`teabot.state.readout`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any, Callable, Mapping, Protocol

import mujoco
import numpy as np

from teabot.robot.grasp import GraspWelds
from teabot.state.kettle import KettleHeater, ParticleTemperatures
from teabot.world.layout import DEFAULT_JITTER, XY, sample_offsets, validate_layout
from teabot.props import KETTLE_BUTTON_JOINT
from teabot.state.readout import Contents, CupReadout
from teabot.world.scene import build_scene
from teabot.state.stirring import StirTracker


class Actor(Protocol):
    """Whoever performs the task actions in a scene (``teabot.primitives.Robot``, which binds itself
    to it): the world knows it only by this, and needs nothing of the primitives."""

    def execute(self, action: str, noise: Any = None) -> Any: ...

CONTROL_DT = 0.02  # s of simulated time per control tick
# The survey of where things are (cup contents, water in the kettle, the spoon tip), which the
# particle temperatures and the stirring tracker follow, runs every this many ticks (25 Hz):
# the water's temperature changes over seconds and a stirring spoon turns a few degrees in
# 40 ms. The task state itself (state(), contents()) is always read afresh.
SURVEY_PERIOD_TICKS = 2


@dataclass(frozen=True)
class TeaOptions:
    """The options of :class:`TeaEnv` (keyword arguments after ``seed``).

    - ``jitter``: half-width (m) of the uniform square each prop's position is drawn from
      at every reset, around its nominal position;
    - ``positions``: nominal (x, y) positions (m) overriding the default layout, by prop;
    - ``sleep``: let MuJoCo put resting props and liquid to sleep (a large speed-up);
    - ``robot_pose``: the keyframe of ``assets/yumi.xml`` the robot starts in.
    """

    jitter: float = DEFAULT_JITTER
    positions: Mapping[str, XY] = field(default_factory=dict)
    sleep: bool = True
    robot_pose: str = "home"

    @classmethod
    def from_kwargs(cls, options: Mapping[str, Any]) -> TeaOptions:
        """Options from keyword arguments; an unknown name raises ``ValueError`` naming it."""
        known = [f.name for f in fields(cls)]
        unknown = [name for name in options if name not in known]
        if unknown:
            raise ValueError(f"unknown TeaEnv option {unknown[0]!r}; known: {', '.join(known)}")
        if "sleep" in options and not isinstance(options["sleep"], bool):
            raise ValueError(f"option sleep must be True or False, got {options['sleep']!r}")
        return cls(**options)


class TeaEnv:
    """The tea scene: a YuMi, a table and the props, with the task state read off the physics.

    ``model`` and ``data`` are the MuJoCo objects; ``rng`` is a ``numpy.random.Generator``
    seeded from ``seed`` (the layout jitter draws from it first, then whoever acts in the
    scene). ``kettle`` is the heating model and ``control_dt`` the tick of observers.
    """

    def __init__(self, seed: int = 0, **options: Any) -> None:
        self.options = TeaOptions.from_kwargs(options)
        layout = validate_layout(self.options.positions, self.options.jitter)
        scene = build_scene(layout, sleep=self.options.sleep)
        self.model: mujoco.MjModel = scene.model
        self.data = mujoco.MjData(self.model)
        self.grasps = GraspWelds(self.model)  # the grasp assist's welds (teabot.robot.grasp)
        keys = [self.model.key(k).name for k in range(self.model.nkey)]
        if self.options.robot_pose not in keys:
            raise ValueError(f"option robot_pose: unknown keyframe {self.options.robot_pose!r}; known: {', '.join(keys)}")
        self._robot_key = self.model.key(self.options.robot_pose).id
        self._group_qpos = {
            name: [int(self.model.jnt_qposadr[self.model.body_jntadr[self.model.body(b).id]]) for b in bodies]
            for name, bodies in scene.groups.items()
        }
        self.control_dt = CONTROL_DT
        self.steps_per_tick = max(1, round(CONTROL_DT / self.model.opt.timestep))
        self.readout = CupReadout(self.model)
        self.kettle = KettleHeater()
        self.water_temperatures = ParticleTemperatures(len(self.readout.water))
        self.stir = StirTracker()
        self._button_qpos = self.joint_qpos_address(KETTLE_BUTTON_JOINT)
        self._observers: list[Callable[[TeaEnv], None]] = []
        self._actor: Actor | None = None
        self.resets = 0  # how many times the scene was reset (construction is the first)
        self.reset(seed)

    # -- episode -----------------------------------------------------------------------
    def reset(self, seed: int | None = None) -> None:
        """Start over: robot in its keyframe, props at freshly jittered positions, cold water.

        ``seed`` reseeds ``rng`` (``None`` draws a fresh seed from the OS).
        """
        self.resets += 1
        self.rng = np.random.default_rng(seed)
        mujoco.mj_resetDataKeyframe(self.model, self.data, self._robot_key)
        self.grasps.reset()  # the welds are off again: so are their trees' kept-awake policies
        for name, (dx, dy) in sample_offsets(self.rng, self.options.jitter).items():
            for adr in self._group_qpos[name]:
                self.data.qpos[adr : adr + 2] += (dx, dy)
        mujoco.mj_forward(self.model, self.data)
        self._steps_into_tick = 0
        self._ticks_since_survey = 0
        self.kettle.reset()
        self.water_temperatures.reset()
        self.stir.reset(self.readout.contents(self.data))
        # Whether the kettle holds water enough to heat (its dry-boil guard): as much as makes
        # a cup's cup_water (25 %), refreshed with every survey.
        self.kettle_holds_water = int(self.readout.survey(self.data)[0].sum()) >= self.readout.min_water

    @property
    def sim_time(self) -> float:
        """Simulated seconds since the last reset."""
        return float(self.data.time)

    def step(self, n: int = 1) -> None:
        """Advance ``n`` physics steps (``model.opt.timestep`` each), ticking every ``control_dt``."""
        if n < 0:
            raise ValueError(f"step count must be >= 0, got {n}")
        while n > 0:
            chunk = min(n, self.steps_per_tick - self._steps_into_tick)
            mujoco.mj_step(self.model, self.data, nstep=chunk)
            n -= chunk
            self._steps_into_tick += chunk
            if self._steps_into_tick == self.steps_per_tick:
                self._steps_into_tick = 0
                self._tick()

    def _tick(self) -> None:
        # mj_step leaves frames at the configuration before its integration: refresh them.
        mujoco.mj_kinematics(self.model, self.data)
        self.kettle.update(button_depth=-float(self.data.qpos[self._button_qpos]), dt=self.control_dt,
                           holds_water=self.kettle_holds_water)
        self._ticks_since_survey += 1
        if self._ticks_since_survey == SURVEY_PERIOD_TICKS:
            self._ticks_since_survey = 0
            in_kettle, contents, spoon_tip = self.readout.survey(self.data)
            self.kettle_holds_water = int(in_kettle.sum()) >= self.readout.min_water
            self.water_temperatures.update(in_kettle, self.kettle.temperature_, SURVEY_PERIOD_TICKS * self.control_dt)
            self.stir.note_contents(contents)
            self.stir.update(spoon_tip)
        for observer in self._observers:
            observer(self)

    def add_observer(self, callback: Callable[[TeaEnv], None]) -> None:
        """Call ``callback(env)`` at every control tick, after the tick's updates."""
        self._observers.append(callback)

    def remove_observer(self, callback: Callable[[TeaEnv], None]) -> None:
        """Stop calling ``callback``."""
        self._observers.remove(callback)

    # -- state -------------------------------------------------------------------------
    def contents(self) -> Contents:
        """What is in the cup now (particles, cubes, teabag), from the current ``qpos``."""
        mujoco.mj_kinematics(self.model, self.data)
        return self.readout.contents(self.data)

    def state(self) -> tuple[int, int, int, int, int, int]:
        """The six task bits (``tasks.task.BITS`` order), read off the physics.

        A read only: nothing advances (the stirring tracker follows the survey in
        :meth:`step`). Something new in the cup since the last survey already reads as not
        stirred (:meth:`~teabot.state.stirring.StirTracker.stirred_with`)."""
        contents = self.contents()
        return self.readout.bits(contents, water_hot=self.kettle.hot, stirred=self.stir.stirred_with(contents))

    def water_temperature(self) -> float | None:
        """Mean temperature (°C) of the water particles in the cup; ``None`` when it holds none."""
        mujoco.mj_kinematics(self.model, self.data)
        in_cup = self.readout.water_in_cup(self.data)
        if not in_cup.any():
            return None
        return float(self.water_temperatures.temperatures_[in_cup].mean())

    def bind_actor(self, actor: Actor) -> None:
        """Let ``actor`` perform what :meth:`execute` is asked (``Robot(env)`` binds itself)."""
        self._actor = actor

    @property
    def actor(self) -> Actor | None:
        """The robot acting in this scene (``None`` until one is made)."""
        return self._actor

    def execute(self, action: str, noise: Any = None) -> Any:
        """Perform a task action with the robot bound to this scene (``teabot.primitives.Robot``) and
        return its ``Outcome``. Without one, a ``RuntimeError`` says how to make it."""
        if self._actor is None:
            raise RuntimeError("no robot acts in this TeaEnv: make one with teabot.primitives.Robot(env), "
                               "then call robot.execute(action) (or env.execute(action))")
        return self._actor.execute(action, noise)

    # -- lookup helpers ----------------------------------------------------------------
    def body_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World position (3,) and quaternion (w, x, y, z) of body ``name`` (copies)."""
        body = self.model.body(name).id
        return self.data.xpos[body].copy(), self.data.xquat[body].copy()

    def site_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World position (3,) and rotation matrix (3, 3) of site ``name`` (copies)."""
        site = self.model.site(name).id
        return self.data.site_xpos[site].copy(), self.data.site_xmat[site].reshape(3, 3).copy()

    def joint_qpos_address(self, name: str) -> int:
        """Index of joint ``name``'s first coordinate in ``data.qpos``."""
        return int(self.model.jnt_qposadr[self.model.joint(name).id])

    def joint_dof_address(self, name: str) -> int:
        """Index of joint ``name``'s first degree of freedom in ``data.qvel``."""
        return int(self.model.jnt_dofadr[self.model.joint(name).id])
