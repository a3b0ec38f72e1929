"""The Rerun recorder: one episode of the simulated YuMi written to a ``.rrd`` file.

A :class:`Recorder` attaches to a :class:`teabot.TeaEnv` through ``env.add_observer``
(called every control tick) and writes, without a viewer or a network:

- ``world/...``: the scene's geometry once (static), each geom in the frame of its body,
  and per sample only the world pose of each body (``Transform3D``) — a body's geometry
  never has to be re-sent, and a body that has not moved (resting props, sleeping
  particles) is not logged again;
- ``robot/joints/{left,right}`` (rad) and ``robot/gripper_opening`` (m, the sum of the
  two finger joints) as time series;
- ``state/bits/<bit>`` (a lane per bit, read off the physics), ``state/temperature/{kettle,cup}``
  (°C) and the task state's detail (:mod:`.task_lanes`: liquid in the cup, kettle, stirring);
- ``action/current`` and ``action/log``, fed by the executor through :meth:`Recorder.action_started`
  and :meth:`Recorder.action_finished`;
- contacts, forces and grasp welds (:mod:`.contacts`); TCP trails, IK targets, waypoints and
  servo tracking (:mod:`.motion_lanes`); the plan, π(a | s) and retries (:mod:`.decisions`);
  the learner's weights and the demonstrations (:mod:`.learner_view`); the recording's name
  and properties (:mod:`.identity`);
- ``world/camera``: an offscreen render (``mujoco.Renderer``, EGL) under the camera's pinhole,
  JPEG, paced by :mod:`.pacing` (fast while something falls); a frame is sent as the joint
  positions of its tick and drawn by the writer process;
- a default blueprint laying these out.

Everything is on the timeline ``sim_time`` (simulated seconds). The recorder only reads the
physics and *describes* what to log (:mod:`.remote`); the writer process (:mod:`.writer`)
imports rerun-sdk, makes the archetypes, draws the camera and writes the file on another
core. High-rate data (poses, joints) is buffered and sent in column batches
(``send_columns``), 10 simulated seconds at a time. That is what keeps the cost of recording
small next to the physics: on the shared 2-core machine a fresh ``teabot run`` takes 12–16 %
longer with every lane than without (``scripts/bench_run.py``; +27 to +43 % when all of it ran in
the physics' process).
"""

from __future__ import annotations

import functools
import os
import time
from pathlib import Path
from types import TracebackType
from typing import Any, Callable, Concatenate, Mapping, ParamSpec, Sequence, TypeVar

import numpy as np

from tasks.task import ACTIONS, BITS
from teabot.recording.buffers import TIMELINE, JointBuffer, PoseBuffer, RateLimiter, ScalarBuffer, joint_groups
from teabot.recording.camera import log_pinhole, pick_camera
from teabot.recording.closing import RecordingStatus
from teabot.recording.contacts import ContactLanes
from teabot.recording.decisions import DecisionLog
from teabot.recording.geometry import log_geometry, xyzw
from teabot.recording.identity import send_identity
from teabot.recording.learner_view import log_learner, log_task_graph
from teabot.recording.motion_lanes import MotionLanes
from teabot.recording.pacing import CameraPacer
from teabot.recording.recordable import RecordableEnv
from teabot.recording.remote import RemoteStream, WriterFault, rerun_call
from teabot.recording.task_lanes import TaskLanes

IDLE = "idle"  # the action lane between two actions
BIT_OFF_RGBA, BIT_ON_RGBA = 0x9E9E9EFF, 0x43A047FF  # grey, green
ACTION_RGBA = (0xE53935FF, 0x1E88E5FF, 0xFDD835FF, 0xFFFFFFFF, 0x8D6E63FF, 0x8E24AAFF, 0x616161FF)  # by ACTIONS


Params = ParamSpec("Params")
Result = TypeVar("Result")


def _timed(method: Callable[Concatenate[Recorder, Params], Result]) -> Callable[Concatenate[Recorder, Params], Result]:
    """Add the wall time of a :class:`Recorder` method to its ``wall_seconds`` (the run's ``record`` stage)."""

    @functools.wraps(method)
    def timed(self: Recorder, *args: Params.args, **kwargs: Params.kwargs) -> Result:
        started = time.perf_counter()
        try:
            return method(self, *args, **kwargs)
        finally:
            self.wall_seconds += time.perf_counter() - started

    return timed


class Recorder:
    """Writes one episode of ``env`` to the Rerun file ``path`` (see the module docstring).

    Parameters
    ----------
    path: the ``.rrd`` file. It is written as ``path`` + ``.partial`` and renamed on
        :meth:`close`, so a file under ``path`` is always a complete recording; an episode that
        raised or was interrupted (``with Recorder(...)`` left by an exception, Ctrl-C included)
        leaves the ``.partial`` file, readable as far as it got.
    env: the environment; the recorder registers itself with ``env.add_observer``.
    pose_hz: simulated rate of body poses and joint positions (the physics ticks at ~50 Hz).
    state_hz: rate at which the six bits and the temperatures are read.
    camera_hz: rate of the offscreen camera (0: no camera). Rendering dominates the cost
        of recording on a CPU renderer, hence the low default (a frame every 4 simulated s)...
    fast_camera_hz: ...and its rate while liquid or an ingredient is in flight (:mod:`.pacing`).
    contact_hz: rate of the contact, force and grasp-weld samples.
    camera_size: (height, width) of the camera image in pixels.
    camera: name of a camera of the model; ``None`` takes the scene's ``overview`` camera
        (the whole robot and table), else the model's first camera, else a free camera.
    jpeg_quality: quality of the JPEG-compressed camera frames.
    flush_every: number of buffered pose samples after which they are sent to the writer
        (the default is 10 simulated s at 25 Hz). Making the batch costs the writer ≈0.3 ms
        per moving body whatever its length; what is left at the close is what the run waits
        for, so the batches are short enough to keep that small.
    name, properties: the recording's name and run metadata (:func:`.identity.send_identity`).
    learner: whether a learner acts in this recording (``False``, a demonstration: its
        blueprint has no learner or policy tabs).
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        env: RecordableEnv,
        *,
        pose_hz: float = 25.0,
        state_hz: float = 5.0,
        camera_hz: float = 0.25,
        camera_size: tuple[int, int] = (240, 320),
        camera: str | None = None,
        jpeg_quality: int = 80,
        flush_every: int = 250,
        application_id: str = "teabot",
        fast_camera_hz: float = 5.0,
        contact_hz: float = 10.0,
        name: str | None = None,
        properties: Mapping[str, Any] | None = None,
        learner: bool = True,
    ) -> None:
        self.path = Path(path)
        if not self.path.parent.is_dir():
            raise ValueError(f"cannot record to {self.path}: folder {self.path.parent} does not exist")
        self.partial_path = self.path.with_name(self.path.name + ".partial")
        self.env = env
        self.model = env.model
        self.pose_rate = RateLimiter(pose_hz)
        self.state_rate = RateLimiter(state_hz)
        self.camera_rate = CameraPacer(self.model, camera_hz, fast_camera_hz)
        self.contact_rate = RateLimiter(contact_hz)
        self.flush_every = flush_every
        self.closed = False
        self.complete = False  # after close: the episode ran to its end and every byte reached the file
        self.error: str | None = None  # after close: why the file is not whole (a full disk), if it is not
        self.written = self.partial_path  # the file that holds the recording (``path`` once complete)
        started = time.perf_counter()

        # The camera first: an unknown camera name fails before any file is opened.
        view = pick_camera(self.model, camera) if camera_hz > 0 else None
        self.camera_on = view is not None
        self.stream = RemoteStream(application_id, self.partial_path, learner)
        try:
            send_identity(self.stream, name, properties)
            self.moving_bodies, self.body_paths = log_geometry(self.model, self.stream)
            self._log_lane_styles()
            if view is not None:
                self.stream.open_camera(self.model, camera, camera_size, jpeg_quality)
                log_pinhole(self.stream, self.model, view, camera_size)
            self.contacts = ContactLanes(self.model, self.stream)
            self.motion = MotionLanes(self.model, env, self.stream)
            self.task = TaskLanes(env, self.stream)
            self.decisions = DecisionLog(self.stream, ACTION_RGBA)
            self.poses = PoseBuffer(self.moving_bodies)
            self.joints = JointBuffer(joint_groups(self.model, self.stream))
            self.kettle_temperatures = ScalarBuffer("state/temperature/kettle", 1)
            self.cup_temperatures = ScalarBuffer("state/temperature/cup", 1)
            self.last_bits: tuple[int, ...] | None = None
            self.wall_seconds = time.perf_counter() - started  # time spent recording, for the run's timings
            self.observe(env)  # the initial frame
            env.add_observer(self.observe)
        except BaseException:  # a fault or a Ctrl-C while starting: no writer is left running
            self.closed = True
            self.error = self.stream.close().error or "the recording stopped while it started"
            raise

    # -- static content -------------------------------------------------------------
    def _log_lane_styles(self) -> None:
        """How the state-timeline lanes draw their values: a bit as off/on, an action by name."""
        bit_style = rerun_call.StateConfiguration(values=["0", "1"], labels=["0", "1"], colors=[BIT_OFF_RGBA, BIT_ON_RGBA])
        for name in BITS:
            self.stream.log(f"state/bits/{name}", bit_style, static=True)
        self.stream.log(
            "action/current",
            rerun_call.StateConfiguration(values=[*ACTIONS, IDLE], colors=[*ACTION_RGBA, BIT_OFF_RGBA]),
            static=True,
        )

    # -- per tick ---------------------------------------------------------------------
    @_timed
    def observe(self, env: RecordableEnv) -> None:
        """The observer callback: sample what is due at the current simulated time."""
        t = float(env.sim_time)
        if self.pose_rate.due(t):
            self._sample_kinematics(t)
        if self.state_rate.due(t):
            self._log_state(t)
        if self.contact_rate.due(t):
            self.contacts.sample(t, env.data, self.stream)
        if self.camera_on and self.camera_rate.due(t, env.data):
            self.stream.camera_frame(t, env.data)

    def _sample_kinematics(self, t: float, final: bool = False) -> None:
        data = self.env.data
        self.poses.sample(t, data.xpos, data.xquat)
        self.joints.sample(t, data.qpos)
        self.motion.sample(t, force_trail=final)
        if len(self.poses) >= self.flush_every:
            self._flush()

    def _log_state(self, t: float) -> None:
        bits = tuple(self.env.state())
        if bits != self.last_bits:  # a lane is logged on change only
            self.stream.set_time(TIMELINE, duration=t)
            for i, (name, bit) in enumerate(zip(BITS, bits)):
                if self.last_bits is None or self.last_bits[i] != bit:
                    self.stream.log(f"state/bits/{name}", rerun_call.StateChange(state=str(bit)))
            self.last_bits = bits
        self.kettle_temperatures.append(t, self.env.kettle.temperature_)
        temperature = self.env.water_temperature()
        if temperature is not None:
            self.cup_temperatures.append(t, temperature)
        self.task.sample(t, self.stream)

    def _flush(self) -> None:
        """Send the buffered poses, joint positions and temperatures as column batches."""
        if len(self.poses):
            self._send_poses()
        self.joints.send(self.stream)
        self.kettle_temperatures.send(self.stream)
        self.cup_temperatures.send(self.stream)
        for lanes in (self.contacts, self.motion, self.task):
            lanes.send(self.stream)
        self.decisions.send()
        self.stream.send()

    def _send_poses(self) -> None:
        """One ``Transform3D`` column batch per body, holding only the samples at which it moved."""
        times, positions, quaternions, moved = self.poses.drain()
        for column, body in enumerate(self.moving_bodies):
            rows = moved[:, column]
            if rows.any():
                self.stream.send_columns(
                    self.body_paths[body],
                    indexes=[rerun_call.TimeColumn(TIMELINE, duration=times[rows])],
                    columns=rerun_call.Transform3D.columns(
                        translation=positions[rows, column], quaternion=xyzw(quaternions[rows, column])
                    ),
                )

    # -- what the executor and the learner tell it -------------------------------------
    @_timed
    def action_started(self, action: str, attempt: int = 1) -> None:
        """Mark the start of ``action`` (its ``attempt``-th try) at the current simulated time."""
        self._at_now()
        self.motion.start_action(float(self.env.sim_time))
        self.decisions.started(float(self.env.sim_time), action, attempt)
        self.stream.log("action/current", rerun_call.StateChange(state=action))
        retry = f" (attempt {attempt})" if attempt > 1 else ""
        self.stream.log("action/log", rerun_call.TextLog(f"{action}{retry} started", level=rerun_call.TextLogLevel.INFO))

    @_timed
    def action_finished(self, action: str, outcome: Any) -> None:
        """Log the outcome of ``action`` (a :class:`teabot.primitives.outcome.Outcome`) and its whole TCP trail."""
        self._at_now()
        self.decisions.finished(action, outcome)
        self.motion.finish_action(float(self.env.sim_time))
        self.stream.log("action/current", rerun_call.StateChange(state=IDLE))
        if outcome.ok:
            text, level = f"{action} ok -> {list(outcome.state_after)}", rerun_call.TextLogLevel.INFO
        else:
            text, level = f"{action} FAILED ({outcome.reason}) -> {list(outcome.state_after)}", rerun_call.TextLogLevel.WARN
        self.stream.log("action/log", rerun_call.TextLog(f"{text}, {outcome.sim_time:.2f} s", level=level))

    @_timed
    def note(self, text: str, level: str = "INFO") -> None:
        """A line in the action log (e.g. the verdict of a run) at the current simulated time."""
        self._at_now()
        self.stream.log("action/log", rerun_call.TextLog(text, level=level))

    @_timed
    def log_weights(
        self,
        ids: Sequence[str],
        weights: Sequence[float],
        flagged: Sequence[str] = (),
        labels: Sequence[str | None] | None = None,
        **columns: Any,
    ) -> None:
        """The learner's weight of each demonstration and a table of them
        (:func:`.learner_view.log_learner`; ``columns``: its participants, actions, threshold)."""
        log_learner(self.stream, ids, weights, flagged, labels, **columns)

    @_timed
    def log_task_graph(self, graph: Any, names: Sequence[str], broken: Mapping[str, Sequence[tuple[int, int]]]) -> None:
        """The task the trusted demonstrations agree on, and the edges the flagged broke, in the
        graph view (:func:`.learner_view.log_task_graph`)."""
        log_task_graph(self.stream, graph, names, broken)

    @_timed
    def log_plan(self, plan: Sequence[str], makes_tea: bool, start: Sequence[int]) -> None:
        """The learner's plan from ``start`` (the empty cup) and whether it makes tea symbolically."""
        self.decisions.plan(plan, makes_tea, start)

    def deciding(self, policy: Callable[[Any], str], probabilities: Callable[[Any], np.ndarray]) -> Callable[[Any], str]:
        """``policy`` that also logs π(a | s) (``probabilities(s)``) and its choice at each decision."""

        def decide(state: Any) -> str:
            chosen = policy(state)
            self._log_decision(state, probabilities, chosen)
            return chosen

        return decide

    @_timed
    def _log_decision(self, state: Any, probabilities: Callable[[Any], np.ndarray], chosen: str) -> None:
        self.decisions.decision(float(self.env.sim_time), state, probabilities(state), chosen)

    def _at_now(self) -> None:
        self.stream.set_time(TIMELINE, duration=float(self.env.sim_time))

    # -- the end ----------------------------------------------------------------------
    @_timed
    def close(self, complete: bool = True) -> Path:
        """Log the final frame, send everything, and move the finished file to :attr:`path`; the
        path of the file. ``complete=False`` (the episode was interrupted or raised): the file
        keeps its ``.partial`` name, so that a truncated recording never looks like a whole one.

        The writer process (:mod:`.writer`) makes the calls still queued and closes the file.
        A file that could not be written whole (a full disk, EIO, a writer that died) never
        raises and never waits unbounded (:func:`teabot.recording.closing.finish_stream`): it
        keeps its ``.partial`` name and :attr:`error` says why; :meth:`status` is what a report
        says of it. A call the writer could not make is a bug: :class:`.remote.WriterFault`."""
        if self.closed:
            return self.written
        self.env.remove_observer(self.observe)
        self.closed = True
        try:
            t = float(self.env.sim_time)
            self._sample_kinematics(t, final=True)
            self._log_state(t)
            if self.camera_on:
                self.stream.camera_frame(t, self.env.data)
            self._flush()
        finally:  # the file is closed, bounded, whatever happened above
            reply = self.stream.close()
            self.error = reply.error
            if reply.bug is not None and self.error is None:
                self.error = "the recording's writer failed on a call"
        if complete and self.error is None:
            try:
                os.replace(self.partial_path, self.path)
                self.written = self.path
            except OSError as exc:
                self.error = f"cannot rename {self.partial_path.name} to {self.path.name}: {exc.strerror}"
        self.complete = complete and self.error is None
        if reply.bug is not None and complete:  # a fault in this package, loud (not over an exception already raised)
            last_line = reply.bug.strip().splitlines()[-1]
            raise WriterFault(f"the recording's writer failed on a call: {last_line} (the file holds what came "
                              f"before; {self.written})\n{reply.bug}")
        return self.written

    def status(self, interrupted: str | None = None) -> RecordingStatus:
        """How the recording ended (after :meth:`close`), for a report; ``interrupted`` names the signal."""
        return RecordingStatus(self.written, self.complete, self.error, interrupted)

    def __enter__(self) -> Recorder:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, traceback: TracebackType | None
    ) -> None:
        # Close even when the episode raised or was interrupted: what happened is still wanted,
        # as episode.rrd.partial.
        self.close(complete=exc_type is None)
