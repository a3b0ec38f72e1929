"""The recording's camera: an offscreen renderer drawn cheaply; its frames are drawn by the writer process."""

from __future__ import annotations

import copy
import io
from typing import Iterator

import mujoco
import numpy as np
from PIL import Image

from teabot.recording.remote import Call, RemoteStream, rerun_call

CAMERA_ENTITY = "world/camera"  # the image under the camera's pinhole, so the 3-D view shows where it looks
PINHOLE_IMAGE_PLANE = 0.25  # m: how far in front of the camera the 3-D view draws its image
PREFERRED_CAMERA = "overview"  # the scene's camera that shows the whole robot and table
# The camera's copy of the model is drawn coarser than MuJoCo's defaults (see make_renderer):
RENDER_SLICES, RENDER_STACKS = 8, 6  # tessellation of spheres, capsules and cylinders (default 28, 16)
RENDER_BOX_QUADS = 1  # quads per box face side (default 4: per-vertex lighting on a finer grid)
RENDER_PLANE_GRID = 0.5  # m; spacing of the grid a plane is drawn as (the floor's 5 cm made 14 400 quads)


def jpeg_image(pixels: np.ndarray, quality: int) -> Call:
    """An RGB image (H, W, 3) uint8 as a JPEG for Rerun.

    What ``rerun_call.Image(pixels).compress(quality)`` gives, encoded by Pillow straight from the
    array: half the CPU time per frame (≈0.5 ms at 320×240), as no raw image is built first.
    """
    encoded = io.BytesIO()
    Image.fromarray(pixels).save(encoded, format="JPEG", quality=quality)
    return rerun_call.EncodedImage(contents=encoded.getvalue(), media_type="image/jpeg")


def pick_camera(model: mujoco.MjModel, name: str | None) -> int | mujoco.MjvCamera:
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
    """An offscreen renderer of ``model`` and the camera it looks through (see :func:`pick_camera`).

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
    camera = pick_camera(model, name)
    renderer = mujoco.Renderer(model, height, width)
    renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
    renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
    return renderer, camera


def log_pinhole(stream: RemoteStream, model: mujoco.MjModel, camera: int | mujoco.MjvCamera,
            size: tuple[int, int]) -> None:
    """The camera in 3-D (static): its pose and its pinhole (vertical field of view
    ``cam_fovy``, the image's size), under ``world``. MuJoCo's camera looks down its
    -z axis with +y up (OpenGL's convention: right, up, back). A free camera, or one that
    moves with a body, has no fixed pose to log and is left out of the 3-D view."""
    if not isinstance(camera, int) or model.cam_bodyid[camera] != 0:
        return
    scratch = mujoco.MjData(model)
    mujoco.mj_kinematics(model, scratch)
    mujoco.mj_camlight(model, scratch)
    height, width = size
    rotation = scratch.cam_xmat[camera].reshape(3, 3)
    stream.log(CAMERA_ENTITY, rerun_call.Transform3D(translation=scratch.cam_xpos[camera], mat3x3=rotation), static=True)
    stream.log(CAMERA_ENTITY, rerun_call.Pinhole(fov_y=float(np.radians(model.cam_fovy[camera])),
                                         aspect_ratio=width / height, resolution=[width, height],
                                         camera_xyz=rerun_call.ViewCoordinates.RUB,
                                         image_plane_distance=PINHOLE_IMAGE_PLANE), static=True)


class DeferredCamera:
    """Camera frames kept as configurations and drawn later, from a model of their own.

    :meth:`take` keeps only what the picture depends on, the joint positions (and mocap
    poses); :meth:`pictures` restores each into a scratch ``MjData``, recomputes what the
    renderer reads (body, geom, camera and light frames, tendon paths) and renders it —
    the same picture as rendering the live data at that tick (tested). So the picture can be
    drawn away from the physics: the recording's writer process (:mod:`.writer`) owns one,
    with its own copy of the model, and draws each frame as its configuration arrives. The
    renderer itself is made at once, so a bad camera or a broken EGL fails at the start.
    """

    def __init__(self, model: mujoco.MjModel, name: str | None, size: tuple[int, int], jpeg_quality: int) -> None:
        self.model = model
        self.renderer, self.camera = make_renderer(model, name, size)
        self.jpeg_quality = jpeg_quality
        self.size = size
        self.frames: list[tuple[float, np.ndarray, np.ndarray, np.ndarray]] = []
        self._scratch: mujoco.MjData | None = None

    def take(self, t: float, data: mujoco.MjData) -> None:
        """Keep the configuration of ``data`` for a frame at simulated time ``t``."""
        self.add(t, data.qpos.copy(), data.mocap_pos.copy(), data.mocap_quat.copy())

    def add(self, t: float, qpos: np.ndarray, mocap_pos: np.ndarray, mocap_quat: np.ndarray) -> None:
        """Keep a configuration (joint positions, mocap poses) for a frame at simulated time ``t``."""
        self.frames.append((t, qpos, mocap_pos, mocap_quat))

    def render(self, data: mujoco.MjData) -> np.ndarray:
        """The camera's picture of ``data`` now, (H, W, 3) uint8."""
        self.renderer.update_scene(data, camera=self.camera)
        return self.renderer.render()

    def pictures(self) -> Iterator[tuple[float, np.ndarray]]:
        """``(t, picture)`` for every frame taken, in order; forgets them."""
        frames, self.frames = self.frames, []
        if self._scratch is None:
            self._scratch = mujoco.MjData(self.model)
        scratch = self._scratch
        for t, qpos, mocap_pos, mocap_quat in frames:
            scratch.qpos[:], scratch.mocap_pos[:], scratch.mocap_quat[:] = qpos, mocap_pos, mocap_quat
            mujoco.mj_kinematics(self.model, scratch)
            mujoco.mj_comPos(self.model, scratch)  # subtree centres, which tracking cameras follow
            mujoco.mj_camlight(self.model, scratch)
            mujoco.mj_tendon(self.model, scratch)
            yield t, self.render(scratch)

    def close(self) -> None:
        """Free the renderer's GL context (frames not yet drawn are lost)."""
        self.renderer.close()
