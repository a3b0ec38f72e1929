"""The recorder's camera on a worker thread: the renderer starts and draws while the physics runs.

MuJoCo's ``mj_step`` releases the GIL, and so do the GL calls and Pillow's JPEG encoder,
so on a machine with a second core the camera's work can hide behind the physics: the
software renderer's start (EGL, Mesa llvmpipe: 0.1–0.4 s in a fresh process) and each
frame's drawing (≈4 ms) and encoding (≈0.5 ms). :class:`BackgroundCamera` has the
interface of :class:`~teabot.recording.camera.DeferredCamera` that the recorder uses
(``take``, ``draw``, ``close``, ``log_pinhole``): :meth:`take` only queues the joint
positions of the tick (as before), the worker owns the renderer and its GL context (a GL
context is current in one thread) and draws each frame as it comes, and :meth:`draw`
waits for the last one and logs them all. The pictures are those a
:class:`DeferredCamera` draws.

The camera's name is checked at once (an unknown one fails before any file is opened);
a renderer that cannot start (no EGL) is reported in the action log when the recording
closes, and the rest of the recording is kept.
"""

from __future__ import annotations

import queue
import threading
from typing import Any

import mujoco
import numpy as np
import rerun as rr

from teabot.recording.buffers import TIMELINE
from teabot.recording.camera import CAMERA_ENTITY, DeferredCamera, _pick_camera, jpeg_image, log_pinhole


class BackgroundCamera:
    """Camera frames drawn and JPEG-encoded by a worker thread (see the module docstring)."""

    def __init__(self, model: mujoco.MjModel, name: str | None, size: tuple[int, int], jpeg_quality: int) -> None:
        self.model, self.size = model, size
        self.camera = _pick_camera(model, name)  # raises for an unknown name, here and now
        self.queue: queue.SimpleQueue[Any] = queue.SimpleQueue()
        self.encoded: list[tuple[float, rr.EncodedImage]] = []
        self.error: BaseException | None = None
        self.thread = threading.Thread(target=self._work, args=(name, jpeg_quality), name="teabot-camera", daemon=True)
        self.thread.start()

    def log_pinhole(self, stream: rr.RecordingStream) -> None:
        log_pinhole(stream, self.model, self.camera, self.size)

    def take(self, t: float, data: mujoco.MjData) -> None:
        """Queue the configuration of ``data`` for a frame at simulated time ``t``."""
        self.queue.put((t, data.qpos.copy(), data.mocap_pos.copy(), data.mocap_quat.copy()))

    def _work(self, name: str | None, jpeg_quality: int) -> None:
        try:
            camera = DeferredCamera(self.model, name, self.size, jpeg_quality)
        except Exception as exc:  # no EGL, no GL context: reported by draw, the recording goes on
            self.error = exc
            while self.queue.get() is not None:
                pass
            return
        try:
            while (frame := self.queue.get()) is not None:
                camera.frames.append(frame)
                for t, picture in camera.pictures():
                    self.encoded.append((t, jpeg_image(np.ascontiguousarray(picture), jpeg_quality)))
        finally:
            camera.close()

    def _finish(self) -> None:
        if self.thread.is_alive():
            self.queue.put(None)
            self.thread.join()

    def draw(self, stream: rr.RecordingStream) -> None:
        """Wait for the worker's last frame and log every frame at its time to ``world/camera``."""
        self._finish()
        for t, image in self.encoded:
            stream.set_time(TIMELINE, duration=t)
            stream.log(CAMERA_ENTITY, image)
        self.encoded = []
        if self.error is not None:
            stream.log("action/log", rr.TextLog(f"camera: no frames, the renderer did not start "
                                                f"({type(self.error).__name__}: {self.error})",
                                                level=rr.TextLogLevel.WARN))

    def close(self) -> None:
        """Stop the worker (frames not yet logged are lost) and free its GL context."""
        self._finish()
