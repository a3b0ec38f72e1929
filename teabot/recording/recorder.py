"""The Rerun recorder: one episode of the simulated YuMi written to a ``.rrd`` file.

A :class:`Recorder` attaches to a :class:`teabot.TeaEnv` through ``env.add_observer``
(called every control tick) and writes, without a viewer or a network:

- ``world/...``: the scene's geometry once (static), each geom in the frame of its body,
  and per sample only the world pose of each body (``Transform3D``) — a body's geometry
  never has to be re-sent, and a body that has not moved (resting props, sleeping
  particles) is not logged again;
- ``robot/joints/{left,right}`` (rad) and ``robot/gripper_opening`` (m, the sum of the
  two finger joints) as time series;
- ``state/bits/<bit>`` (a lane per bit of the task state, read off the physics) and
  ``state/temperature/{kettle,cup}`` (°C of the kettle's water and of the water in the cup);
- ``action/current`` (the action being executed) and ``action/log`` (a text log of
  every start and outcome), fed by the executor through :meth:`Recorder.action_started`
  and :meth:`Recorder.action_finished`;
- ``learner/weights`` (a bar chart of the weight of each demonstration, static) and
  ``learner/summary`` (which demonstrations were flagged);
- ``camera``: an offscreen render (``mujoco.Renderer``, EGL) at a modest rate, JPEG; a
  frame is kept as the joint positions of its tick and drawn when the recorder closes;
- a default blueprint laying these out.

Everything is on the timeline ``sim_time`` (simulated seconds). High-rate data (poses,
joints) is buffered and sent in column batches (``send_columns``), a simulated minute at
a time, and camera frames are drawn back to back at the end: that is what keeps the cost
of recording small next to the physics (on the 2-core machine ≈0.17 s per episode, most
of it the software renderer's start, plus ≈0.13 s per simulated minute).
"""

from __future__ import annotations

import copy
import functools
import io
import os
import time
from pathlib import Path
from types import TracebackType
from typing import Any, Callable, Concatenate, Iterator, ParamSpec, Protocol, Sequence, TypeVar

import mujoco
import numpy as np
import rerun as rr
import rerun.blueprint as rrb
from PIL import Image

from tasks.task import ACTIONS, BITS

TIMELINE = "sim_time"
ARM_JOINT_ORDER: tuple[int, ...] = (1, 2, 7, 3, 4, 5, 6)  # the YuMi's chain order
SIDES: dict[str, str] = {"l": "left", "r": "right"}
VISIBLE_GEOM_GROUPS = (0, 1, 2)  # MuJoCo's viewer shows groups 0-2 by default; collision-only geoms sit above
MOVED_METRES = 1e-5  # a body whose position and orientation changed less than this is not logged again
MOVED_QUAT = 1e-5
PREFERRED_CAMERA = "overview"  # the scene's camera that shows the whole robot and table
# The camera's copy of the model is drawn coarser than MuJoCo's defaults (see make_renderer):
RENDER_SLICES, RENDER_STACKS = 8, 6  # tessellation of spheres, capsules and cylinders (default 28, 16)
RENDER_BOX_QUADS = 1  # quads per box face side (default 4: per-vertex lighting on a finer grid)
RENDER_PLANE_GRID = 0.5  # m; spacing of the grid a plane is drawn as (the floor's 5 cm made 14 400 quads)
INFINITE_PLANE_HALF_SIZE = 1.5  # m; a plane of size 0 is infinite in MuJoCo, drawn this large
IDLE = "idle"  # the action lane between two actions
BIT_OFF_RGBA, BIT_ON_RGBA = 0x9E9E9EFF, 0x43A047FF  # grey, green
ACTION_RGBA = (0xE53935FF, 0x1E88E5FF, 0xFDD835FF, 0xFFFFFFFF, 0x8D6E63FF, 0x8E24AAFF, 0x616161FF)  # by ACTIONS


class RecordableEnv(Protocol):
    """What the recorder reads from an environment (``teabot.TeaEnv`` provides it)."""

    model: mujoco.MjModel
    data: mujoco.MjData
    kettle: Any  # the heating model; ``kettle.temperature_`` is its water's temperature (°C)

    @property
    def sim_time(self) -> float: ...

    def add_observer(self, callback: Any) -> None: ...

    def remove_observer(self, callback: Any) -> None: ...

    def state(self) -> tuple[int, ...]: ...

    def water_temperature(self) -> float | None: ...


class RateLimiter:
    """Says yes at most ``hz`` times per simulated second (``hz`` = 0: never)."""

    def __init__(self, hz: float) -> None:
        if hz < 0:
            raise ValueError(f"a recording rate must be >= 0 Hz, got {hz}")
        self.period = 1.0 / hz if hz > 0 else float("inf")
        self.next_time = 0.0 if hz > 0 else float("inf")

    def due(self, t: float) -> bool:
        if t + 1e-9 < self.next_time:
            return False
        # Keep to the grid, so 25 Hz on 50 Hz ticks stays 25 Hz; after a gap, restart from t.
        self.next_time += self.period
        if self.next_time <= t:
            self.next_time = t + self.period
        return True


def _entity_name(model: mujoco.MjModel, kind: mujoco.mjtObj, index: int, fallback: str) -> str:
    name = mujoco.mj_id2name(model, kind, index)
    return rr.escape_entity_path_part(name) if name else f"{fallback}_{index}"


def _xyzw(wxyz: np.ndarray) -> np.ndarray:
    """MuJoCo stores quaternions as (w, x, y, z); Rerun wants (x, y, z, w)."""
    return np.asarray(wxyz)[..., [1, 2, 3, 0]]


def _geom_rgba(model: mujoco.MjModel, geom: int) -> np.ndarray:
    material = model.geom_matid[geom]
    rgba = model.mat_rgba[material] if material >= 0 else model.geom_rgba[geom]
    return (np.clip(rgba, 0.0, 1.0) * 255).astype(np.uint8)


def visible_geoms(model: mujoco.MjModel) -> list[int]:
    """The geoms a viewer would draw: default-visible groups, not fully transparent."""
    return [
        g
        for g in range(model.ngeom)
        if model.geom_group[g] in VISIBLE_GEOM_GROUPS and _geom_rgba(model, g)[3] > 0
    ]


def geometry_archetypes(model: mujoco.MjModel, geoms: Sequence[int]) -> dict[str, Any]:
    """Rerun archetypes for ``geoms`` of one body, batched by shape, in the body's frame.

    MuJoCo's ``size`` conventions: sphere (r), capsule and cylinder (r, half-length) along
    the geom's z axis, box and ellipsoid (half-extents), plane (half-extents in x, y).
    Rerun's capsule runs from its origin along +z, so it is shifted by half a length.
    """
    by_type: dict[int, list[int]] = {}
    for g in geoms:
        by_type.setdefault(int(model.geom_type[g]), []).append(g)
    parts: dict[str, Any] = {}
    for geom_type, ids in by_type.items():
        pos = model.geom_pos[ids]
        quat = model.geom_quat[ids]
        size = model.geom_size[ids]
        colors = np.stack([_geom_rgba(model, g) for g in ids])
        if geom_type == mujoco.mjtGeom.mjGEOM_BOX:
            parts["boxes"] = rr.Boxes3D(half_sizes=size, centers=pos, quaternions=_xyzw(quat), colors=colors, fill_mode="solid")
        elif geom_type == mujoco.mjtGeom.mjGEOM_PLANE:
            half = np.where(size[:, :2] > 0, size[:, :2], INFINITE_PLANE_HALF_SIZE)
            half_sizes = np.column_stack([half, np.full(len(ids), 1e-3)])
            parts["planes"] = rr.Boxes3D(half_sizes=half_sizes, centers=pos, quaternions=_xyzw(quat), colors=colors, fill_mode="solid")
        elif geom_type in (mujoco.mjtGeom.mjGEOM_SPHERE, mujoco.mjtGeom.mjGEOM_ELLIPSOID):
            half_sizes = size if geom_type == mujoco.mjtGeom.mjGEOM_ELLIPSOID else np.repeat(size[:, :1], 3, axis=1)
            key = "ellipsoids" if geom_type == mujoco.mjtGeom.mjGEOM_ELLIPSOID else "spheres"
            parts[key] = rr.Ellipsoids3D(half_sizes=half_sizes, centers=pos, quaternions=_xyzw(quat), colors=colors, fill_mode="solid")
        elif geom_type == mujoco.mjtGeom.mjGEOM_CAPSULE:
            rotations = np.stack([_rotation_matrix(q) for q in quat])
            start = pos - rotations[:, :, 2] * size[:, 1:2]
            parts["capsules"] = rr.Capsules3D(
                lengths=2 * size[:, 1], radii=size[:, 0], translations=start, quaternions=_xyzw(quat), colors=colors
            )
        elif geom_type == mujoco.mjtGeom.mjGEOM_CYLINDER:
            parts["cylinders"] = rr.Cylinders3D(
                lengths=2 * size[:, 1], radii=size[:, 0], centers=pos, quaternions=_xyzw(quat), colors=colors, fill_mode="solid"
            )
        elif geom_type == mujoco.mjtGeom.mjGEOM_MESH:
            for g in ids:
                parts[f"mesh_{g}"] = _mesh_archetype(model, g)
        # Height fields and SDFs are not in this project's scenes; they are left out of the drawing.
    return parts


def _rotation_matrix(wxyz: np.ndarray) -> np.ndarray:
    matrix = np.empty(9)
    mujoco.mju_quat2Mat(matrix, np.asarray(wxyz, dtype=float))
    return matrix.reshape(3, 3)


def _mesh_archetype(model: mujoco.MjModel, geom: int) -> rr.Mesh3D:
    """A mesh geom's triangles, placed by the geom's pose in its body (MuJoCo recentres meshes)."""
    mesh = model.geom_dataid[geom]
    first, count = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
    face_first, face_count = model.mesh_faceadr[mesh], model.mesh_facenum[mesh]
    vertices = model.mesh_vert[first : first + count] @ _rotation_matrix(model.geom_quat[geom]).T + model.geom_pos[geom]
    faces = model.mesh_face[face_first : face_first + face_count]
    return rr.Mesh3D(vertex_positions=vertices, triangle_indices=faces, albedo_factor=_geom_rgba(model, geom))


def jpeg_image(pixels: np.ndarray, quality: int) -> rr.EncodedImage:
    """An RGB image (H, W, 3) uint8 as a JPEG for Rerun.

    What ``rr.Image(pixels).compress(quality)`` gives, encoded by Pillow straight from the
    array: half the CPU time per frame (≈0.5 ms at 320×240), as no raw image is built first.
    """
    encoded = io.BytesIO()
    Image.fromarray(pixels).save(encoded, format="JPEG", quality=quality)
    return rr.EncodedImage(contents=encoded.getvalue(), media_type="image/jpeg")


def _pick_camera(model: mujoco.MjModel, name: str | None) -> int | mujoco.MjvCamera:
    """The camera ``name``; by default the ``overview`` camera, the first one, or a free camera."""
    if name is not None:
        camera = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, name)
        if camera < 0:
            raise ValueError(f"the model has no camera named {name!r}")
        return camera
    preferred = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, PREFERRED_CAMERA)
    if preferred >= 0 or model.ncam > 0:
        return max(preferred, 0)
    free = mujoco.MjvCamera()
    mujoco.mjv_defaultFreeCamera(model, free)
    return free


def make_renderer(
    model: mujoco.MjModel, name: str | None, size: tuple[int, int]
) -> tuple[mujoco.Renderer, mujoco.MjvCamera | int]:
    """An offscreen renderer of ``model`` and the camera it looks through (see :func:`_pick_camera`).

    The renderer draws from a copy of the model with coarser tessellation of round
    shapes, one quad per box face, planes drawn as a coarse grid, no multisampling, an
    offscreen buffer of just the image's size, and no shadows (hence no shadow map to
    allocate) or reflections. On a CPU (Mesa llvmpipe), where every vertex is lit and
    every pixel shaded in software, a frame of this scene costs ≈4 ms of CPU at 320×240
    instead of ≈160 ms with MuJoCo's defaults (≈8 ms with only the tessellation,
    sampling and shadows cut), for a picture that shows the same.
    """
    height, width = size
    model = copy.copy(model)
    quality = model.vis.quality
    quality.numslices, quality.numstacks, quality.numquads = RENDER_SLICES, RENDER_STACKS, RENDER_BOX_QUADS
    quality.offsamples = 0
    quality.shadowsize = 0
    planes = model.geom_type == mujoco.mjtGeom.mjGEOM_PLANE
    model.geom_size[planes, 2] = np.maximum(model.geom_size[planes, 2], RENDER_PLANE_GRID)  # size[2]: drawing only
    model.vis.global_.offwidth, model.vis.global_.offheight = width, height
    camera = _pick_camera(model, name)
    renderer = mujoco.Renderer(model, height, width)
    renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
    renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
    return renderer, camera


class DeferredCamera:
    """Camera frames taken during the episode and drawn when the recording closes.

    :meth:`take` keeps only what the picture depends on, the joint positions (and mocap
    poses); :meth:`pictures` restores each into a scratch ``MjData``, recomputes what the
    renderer reads (body, geom, camera and light frames, tendon paths) and renders it —
    the same picture as rendering the live data at that tick. Drawn back to back, a frame
    costs the CPU renderer (Mesa llvmpipe) ≈3.5 ms instead of ≈5.5 ms between physics
    steps, where its caches and threads have gone cold, and the physics runs with no
    renderer beside it. The renderer itself is made at once, so a bad camera or a broken
    EGL fails before the episode, not after it.
    """

    def __init__(self, model: mujoco.MjModel, name: str | None, size: tuple[int, int], jpeg_quality: int) -> None:
        self.model = model
        self.renderer, self.camera = make_renderer(model, name, size)
        self.jpeg_quality = jpeg_quality
        self.frames: list[tuple[float, np.ndarray, np.ndarray, np.ndarray]] = []

    def take(self, t: float, data: mujoco.MjData) -> None:
        """Keep the configuration of ``data`` for a frame at simulated time ``t``."""
        self.frames.append((t, data.qpos.copy(), data.mocap_pos.copy(), data.mocap_quat.copy()))

    def render(self, data: mujoco.MjData) -> np.ndarray:
        """The camera's picture of ``data`` now, (H, W, 3) uint8."""
        self.renderer.update_scene(data, camera=self.camera)
        return self.renderer.render()

    def pictures(self) -> Iterator[tuple[float, np.ndarray]]:
        """``(t, picture)`` for every frame taken, in order; forgets them."""
        frames, self.frames = self.frames, []
        scratch = mujoco.MjData(self.model)
        for t, qpos, mocap_pos, mocap_quat in frames:
            scratch.qpos[:], scratch.mocap_pos[:], scratch.mocap_quat[:] = qpos, mocap_pos, mocap_quat
            mujoco.mj_kinematics(self.model, scratch)
            mujoco.mj_comPos(self.model, scratch)  # subtree centres, which tracking cameras follow
            mujoco.mj_camlight(self.model, scratch)
            mujoco.mj_tendon(self.model, scratch)
            yield t, self.render(scratch)

    def draw(self, stream: rr.RecordingStream) -> None:
        """Render every frame taken and log it, JPEG-compressed, at its time to ``camera``."""
        for t, picture in self.pictures():
            stream.set_time(TIMELINE, duration=t)
            stream.log("camera", jpeg_image(picture, self.jpeg_quality))

    def close(self) -> None:
        """Free the renderer's GL context (frames not yet drawn are lost)."""
        self.renderer.close()


class PoseBuffer:
    """Body world poses sampled over time, each body kept only when it moved.

    Rows are appended as they are sampled; :meth:`drain` returns, per body, the times and
    poses at which it moved by more than ``MOVED_METRES`` (any coordinate) or ``MOVED_QUAT``
    (any quaternion component) since the last pose kept for it — so a resting body costs
    one row, not one per frame, and a slow drift is kept once it adds up.

    A pose is stored as one row ``(x, y, z, qw, qx, qy, qz)`` per body, so a sample is a
    handful of numpy operations on one ``(bodies, 7)`` array whatever the number of bodies.
    """

    def __init__(self, bodies: Sequence[int]) -> None:
        self.bodies = np.asarray(bodies, dtype=int)
        self.tolerance = np.array([MOVED_METRES] * 3 + [MOVED_QUAT] * 4)
        self.times: list[float] = []
        self.poses: list[np.ndarray] = []
        self.moved: list[np.ndarray] = []
        self.last_kept = np.full((len(self.bodies), 7), np.inf)  # inf: the first sample is always kept

    def sample(self, t: float, xpos: np.ndarray, xquat: np.ndarray) -> None:
        pose = np.concatenate((xpos.take(self.bodies, axis=0), xquat.take(self.bodies, axis=0)), axis=1)
        moved = (np.abs(pose - self.last_kept) > self.tolerance).any(axis=1)
        self.last_kept[moved] = pose[moved]
        self.times.append(t)
        self.poses.append(pose)
        self.moved.append(moved)

    def __len__(self) -> int:
        return len(self.times)

    def drain(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(times (F,), positions (F, B, 3), quaternions (F, B, 4) wxyz, moved (F, B))``; empties the buffer."""
        poses = np.asarray(self.poses).reshape(len(self.times), len(self.bodies), 7)
        arrays = (np.asarray(self.times), poses[..., :3], poses[..., 3:], np.asarray(self.moved))
        self.times, self.poses, self.moved = [], [], []
        return arrays


def send_scalars(stream: rr.RecordingStream, entity: str, times: Sequence[float], values: np.ndarray) -> None:
    """One column batch of ``values`` (F, width) at ``times`` (F,): a row of ``width`` scalars per time.

    Times and row lengths go to the SDK as numpy arrays: from Python lists it converts them
    element by element, ten times slower (≈4 ms for a minute of joint samples).
    """
    times = np.asarray(times, dtype=float)
    values = np.asarray(values, dtype=float).reshape(len(times), -1)
    scalars = rr.Scalars.columns(scalars=values.ravel()).partition(np.full(len(times), values.shape[1]))
    stream.send_columns(entity, indexes=[rr.TimeColumn(TIMELINE, duration=times)], columns=scalars)


class ScalarBuffer:
    """Samples of one plotted entity (``width`` series side by side), sent as one column batch."""

    def __init__(self, entity: str, width: int) -> None:
        self.entity = entity
        self.width = width
        self.times: list[float] = []
        self.values: list[np.ndarray | float] = []

    def append(self, t: float, values: np.ndarray | float) -> None:
        self.times.append(t)
        self.values.append(values)

    def send(self, stream: rr.RecordingStream) -> None:
        """Send what is buffered (one row per sample, ``width`` scalars per row) and empty the buffer."""
        if self.times:
            send_scalars(stream, self.entity, self.times, np.asarray(self.values).reshape(len(self.times), self.width))
        self.times, self.values = [], []


class JointBuffer:
    """Joint positions of several plotted groups, sampled with one gather from ``qpos``.

    ``groups`` maps an entity to qpos addresses of shape (series, k): the entity plots
    ``series`` lines, each the sum of its ``k`` joint positions (k = 1 for an arm's joint,
    2 for a gripper's opening, the sum of its two fingers). The sums are taken when sent.
    """

    def __init__(self, groups: dict[str, np.ndarray]) -> None:
        self.groups = groups
        self.addresses = np.concatenate([a.ravel() for a in groups.values()]) if groups else np.zeros(0, dtype=int)
        self.times: list[float] = []
        self.rows: list[np.ndarray] = []

    def sample(self, t: float, qpos: np.ndarray) -> None:
        self.times.append(t)
        self.rows.append(qpos.take(self.addresses))

    def send(self, stream: rr.RecordingStream) -> None:
        """Send each group's buffered series as one column batch and empty the buffer."""
        if self.times and self.groups:
            rows = np.asarray(self.rows)
            start = 0
            for entity, addresses in self.groups.items():
                series, k = addresses.shape
                block = rows[:, start : start + series * k].reshape(len(self.times), series, k)
                send_scalars(stream, entity, self.times, block.sum(axis=2))
                start += series * k
        self.times, self.rows = [], []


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
        :meth:`close`, so a file under ``path`` is always a complete recording.
    env: the environment; the recorder registers itself with ``env.add_observer``.
    pose_hz: simulated rate of body poses and joint positions (the physics ticks at ~50 Hz).
    state_hz: rate at which the six bits and the temperatures are read.
    camera_hz: rate of the offscreen camera (0: no camera). Rendering dominates the cost
        of recording on a CPU renderer, hence the low default (a frame every 4 simulated s).
    camera_size: (height, width) of the camera image in pixels.
    camera: name of a camera of the model; ``None`` takes the scene's ``overview`` camera
        (the whole robot and table), else the model's first camera, else a free camera.
    jpeg_quality: quality of the JPEG-compressed camera frames.
    flush_every: number of buffered pose samples after which they are sent (the default is
        a simulated minute at 25 Hz). Sending costs ≈0.3 ms per moving body and batch
        whatever its length, so few long batches are cheap; what waits is ≈5 kB a sample.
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
        flush_every: int = 1500,
        application_id: str = "teabot",
    ) -> None:
        self.path = Path(path)
        if not self.path.parent.is_dir():
            raise ValueError(f"cannot record to {self.path}: folder {self.path.parent} does not exist")
        self.partial_path = self.path.with_name(self.path.name + ".partial")
        self.env = env
        self.model = env.model
        self.pose_rate = RateLimiter(pose_hz)
        self.state_rate = RateLimiter(state_hz)
        self.camera_rate = RateLimiter(camera_hz)
        self.flush_every = flush_every
        self.closed = False
        started = time.perf_counter()

        # The camera first: an unknown camera name fails before any file is opened.
        self.camera = DeferredCamera(self.model, camera, camera_size, jpeg_quality) if camera_hz > 0 else None
        self.stream = rr.RecordingStream(application_id)
        # sim_time is the one timeline; wall-clock log_time and a log tick would only add bytes.
        self.stream.set_log_time_enabled(False)
        self.stream.set_log_tick_enabled(False)
        self.stream.save(self.partial_path, default_blueprint=default_blueprint())
        self.moving_bodies, self.body_paths = self._log_geometry()
        self._log_lane_styles()
        self.poses = PoseBuffer(self.moving_bodies)
        self.joints = JointBuffer(self._joint_groups())
        self.kettle_temperatures = ScalarBuffer("state/temperature/kettle", 1)
        self.cup_temperatures = ScalarBuffer("state/temperature/cup", 1)
        self.last_bits: tuple[int, ...] | None = None
        self.wall_seconds = time.perf_counter() - started  # time spent recording, for the run's timings
        env.add_observer(self.observe)
        self.observe(env)  # the initial frame

    # -- static content -------------------------------------------------------------
    def _log_geometry(self) -> tuple[list[int], dict[int, str]]:
        """Log every visible geom once, in its body's frame; return the bodies that move.

        A body welded to the world (``body_weldid == 0``) never moves: it gets one static
        pose, from the model's rest configuration. A moving body's pose is logged per sample.
        """
        model = self.model
        geoms_of_body: dict[int, list[int]] = {}
        for g in visible_geoms(model):
            geoms_of_body.setdefault(int(model.geom_bodyid[g]), []).append(g)
        rest = mujoco.MjData(model)
        mujoco.mj_kinematics(model, rest)
        moving, paths = [], {}
        for body, geoms in sorted(geoms_of_body.items()):
            name = "fixed" if body == 0 else _entity_name(model, mujoco.mjtObj.mjOBJ_BODY, body, "body")
            path = f"world/{name}"  # the world body's own geoms (floor, table) are world/fixed
            for key, archetype in geometry_archetypes(model, geoms).items():
                self.stream.log(f"{path}/{key}", archetype, static=True)
            if model.body_weldid[body] == 0:
                pose = rr.Transform3D(translation=rest.xpos[body], quaternion=_xyzw(rest.xquat[body]))
                self.stream.log(path, pose, static=True)
            else:
                moving.append(body)
                paths[body] = path
        self.stream.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        return moving, paths

    def _log_lane_styles(self) -> None:
        """How the state-timeline lanes draw their values: a bit as off/on, an action by name."""
        bit_style = rr.StateConfiguration(values=["0", "1"], labels=["0", "1"], colors=[BIT_OFF_RGBA, BIT_ON_RGBA])
        for name in BITS:
            self.stream.log(f"state/bits/{name}", bit_style, static=True)
        self.stream.log(
            "action/current",
            rr.StateConfiguration(values=[*ACTIONS, IDLE], colors=[*ACTION_RGBA, BIT_OFF_RGBA]),
            static=True,
        )

    def _joint_groups(self) -> dict[str, np.ndarray]:
        """Plotted entity -> qpos addresses (series, k) for :class:`JointBuffer`; a series is the sum over k.

        The arms plot each joint (k = 1); a gripper's opening is the sum of its two fingers.
        Groups whose joints the model lacks are left out, so any model can be recorded.
        """
        model = self.model

        def address(name: str) -> int | None:
            joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
            return int(model.jnt_qposadr[joint]) if joint >= 0 else None

        groups: dict[str, np.ndarray] = {}
        for suffix, side in SIDES.items():
            arm = [address(f"yumi_joint_{k}_{suffix}") for k in ARM_JOINT_ORDER]
            if None not in arm:
                groups[f"robot/joints/{side}"] = np.array(arm)[:, None]
                names = [f"joint_{k}" for k in ARM_JOINT_ORDER]
                self.stream.log(f"robot/joints/{side}", rr.SeriesLines(names=names), static=True)
        fingers = [[address(f"gripper_{suffix}_joint"), address(f"gripper_{suffix}_joint_m")] for suffix in SIDES]
        if all(None not in pair for pair in fingers):
            groups["robot/gripper_opening"] = np.array(fingers)
            self.stream.log("robot/gripper_opening", rr.SeriesLines(names=list(SIDES.values())), static=True)
        return groups

    # -- per tick ---------------------------------------------------------------------
    @_timed
    def observe(self, env: RecordableEnv) -> None:
        """The observer callback: sample what is due at the current simulated time."""
        t = float(env.sim_time)
        if self.pose_rate.due(t):
            self._sample_kinematics(t)
        if self.state_rate.due(t):
            self._log_state(t)
        if self.camera is not None and self.camera_rate.due(t):
            self.camera.take(t, env.data)

    def _sample_kinematics(self, t: float) -> None:
        data = self.env.data
        self.poses.sample(t, data.xpos, data.xquat)
        self.joints.sample(t, data.qpos)
        if len(self.poses) >= self.flush_every:
            self._flush()

    def _log_state(self, t: float) -> None:
        bits = tuple(self.env.state())
        if bits != self.last_bits:  # a lane is logged on change only
            self.stream.set_time(TIMELINE, duration=t)
            for i, (name, bit) in enumerate(zip(BITS, bits)):
                if self.last_bits is None or self.last_bits[i] != bit:
                    self.stream.log(f"state/bits/{name}", rr.StateChange(state=str(bit)))
            self.last_bits = bits
        self.kettle_temperatures.append(t, self.env.kettle.temperature_)
        temperature = self.env.water_temperature()
        if temperature is not None:
            self.cup_temperatures.append(t, temperature)

    def _flush(self) -> None:
        """Send the buffered poses, joint positions and temperatures as column batches."""
        if len(self.poses):
            self._send_poses()
        self.joints.send(self.stream)
        self.kettle_temperatures.send(self.stream)
        self.cup_temperatures.send(self.stream)

    def _send_poses(self) -> None:
        """One ``Transform3D`` column batch per body, holding only the samples at which it moved."""
        times, positions, quaternions, moved = self.poses.drain()
        for column, body in enumerate(self.moving_bodies):
            rows = moved[:, column]
            if rows.any():
                self.stream.send_columns(
                    self.body_paths[body],
                    indexes=[rr.TimeColumn(TIMELINE, duration=times[rows])],
                    columns=rr.Transform3D.columns(
                        translation=positions[rows, column], quaternion=_xyzw(quaternions[rows, column])
                    ),
                )

    # -- what the executor and the learner tell it -------------------------------------
    @_timed
    def action_started(self, action: str, attempt: int = 1) -> None:
        """Mark the start of ``action`` (its ``attempt``-th try) at the current simulated time."""
        self._at_now()
        self.stream.log("action/current", rr.StateChange(state=action))
        retry = f" (attempt {attempt})" if attempt > 1 else ""
        self.stream.log("action/log", rr.TextLog(f"{action}{retry} started", level=rr.TextLogLevel.INFO))

    @_timed
    def action_finished(self, action: str, outcome: Any) -> None:
        """Log the outcome of ``action`` (a :class:`teabot.primitives.outcome.Outcome`)."""
        self._at_now()
        self.stream.log("action/current", rr.StateChange(state=IDLE))
        if outcome.ok:
            text, level = f"{action} ok -> {list(outcome.state_after)}", rr.TextLogLevel.INFO
        else:
            text, level = f"{action} FAILED ({outcome.reason}) -> {list(outcome.state_after)}", rr.TextLogLevel.WARN
        self.stream.log("action/log", rr.TextLog(f"{text}, {outcome.sim_time:.2f} s", level=level))

    @_timed
    def note(self, text: str, level: str = rr.TextLogLevel.INFO) -> None:
        """A line in the action log (e.g. the verdict of a run) at the current simulated time."""
        self._at_now()
        self.stream.log("action/log", rr.TextLog(text, level=level))

    @_timed
    def log_weights(
        self,
        ids: Sequence[str],
        weights: Sequence[float],
        flagged: Sequence[str] = (),
        labels: Sequence[str | None] | None = None,
    ) -> None:
        """The learner's weight of each demonstration (static bar chart) and a table of them."""
        if len(ids) != len(weights):
            raise ValueError(f"{len(ids)} demonstration ids but {len(weights)} weights")
        self.stream.log("learner/weights", rr.BarChart(np.asarray(weights, dtype=float)), static=True)
        labels = labels if labels is not None else [None] * len(ids)
        rows = [
            f"| {i} | {demo} | {w:.3f} | {'yes' if demo in flagged else ''} | {label or ''} |"
            for i, (demo, w, label) in enumerate(zip(ids, weights, labels))
        ]
        table = "\n".join(["| bar | demonstration | weight | flagged | label |", "|---|---|---|---|---|", *rows])
        self.stream.log("learner/summary", rr.TextDocument(table, media_type=rr.MediaType.MARKDOWN), static=True)

    def _at_now(self) -> None:
        self.stream.set_time(TIMELINE, duration=float(self.env.sim_time))

    # -- the end ----------------------------------------------------------------------
    @_timed
    def close(self) -> Path:
        """Log the final frame, send everything, and move the finished file to :attr:`path`."""
        if self.closed:
            return self.path
        self.env.remove_observer(self.observe)
        t = float(self.env.sim_time)
        self._sample_kinematics(t)
        self._log_state(t)
        if self.camera is not None:
            self.camera.take(t, self.env.data)
            self.camera.draw(self.stream)
            self.camera.close()
        self._flush()
        self.closed = True
        self.stream.flush()
        self.stream.disconnect()
        os.replace(self.partial_path, self.path)
        return self.path

    def __enter__(self) -> Recorder:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, traceback: TracebackType | None
    ) -> None:
        # Close even when the episode raised: the recording of what happened is still wanted.
        self.close()


def recording_summary(path: str | os.PathLike[str]) -> dict[str, dict[str, int]]:
    """What a ``.rrd`` file holds, read back with the SDK: entity path -> component -> rows.

    Only the recording is summarised, not the blueprint that comes with it.
    """
    from rerun.chunk import RrdReader

    summary: dict[str, dict[str, int]] = {}
    for chunk in RrdReader(path).store().stream():
        components = summary.setdefault(chunk.entity_path, {})
        for column in chunk.to_record_batch().schema.names:
            if ":" in column:  # archetype components are named "Archetype:field"; time columns are not
                components[column] = components.get(column, 0) + chunk.num_rows
    return summary


def default_blueprint() -> rrb.Blueprint:
    """The layout the viewer opens with: the 3-D scene and the action log on the left; the
    camera, the task state and action lanes, joints and grippers, and the learner on the right."""
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial3DView(name="Scene", origin="world"),
                rrb.TextLogView(name="Action log", origin="action/log"),
                row_shares=[3, 1],
            ),
            rrb.Vertical(
                rrb.Spatial2DView(name="Camera", origin="camera"),
                rrb.StateTimelineView(name="Task state and action", origin="/", contents=["+ /action/current", "+ /state/bits/**"]),
                rrb.TimeSeriesView(name="Joints (rad) and grippers (m)", origin="robot"),
                rrb.Tabs(
                    rrb.BarChartView(name="Demonstration weights", origin="learner/weights"),
                    rrb.TextDocumentView(name="Learner", origin="learner/summary"),
                    rrb.TimeSeriesView(name="Water in the kettle and the cup (°C)", origin="state/temperature"),
                ),
                row_shares=[3, 2, 2, 2],
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )
