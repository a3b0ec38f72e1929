"""The recording's writer process: rerun-sdk and the camera on a core of their own.

Started by :class:`teabot.recording.remote.RemoteStream` (``WRITER_COMMAND``: an interpreter
with the run's own ``sys.path`` whose stdout is kept for the reply from its first line), it
reads pickled batches of calls from stdin and makes each one with the real rerun-sdk
(:func:`~teabot.recording.remote.resolve` turns a call's description into archetypes). A
thread reads stdin from the start, so the physics' process never waits while this one is
still importing rerun-sdk. Besides the calls of a ``rerun.RecordingStream``, it takes

- ``open``: the file, its default layout and the ``sim_time``-only timeline;
- ``open_camera``: the model (MjModel pickles as its binary MJB) and the camera's settings;
  the offscreen renderer (:class:`~teabot.recording.camera.DeferredCamera`) lives here;
- ``camera_frame``: a frame's joint positions, drawn and JPEG-encoded as it arrives;
- ``close`` (or the end of stdin: the run's process died): the frames are logged, and the file
  flushed and closed within the bounds of :func:`teabot.recording.closing.finish_stream`.

It ends by writing a pickled :class:`~teabot.recording.remote.WriterReply` to stdout. A call
that raises is a fault in the recorder's code: the writer keeps its traceback, makes no more
calls (the file holds what came before), and the reply carries it.
"""

from __future__ import annotations

import os
import pickle
import queue
import signal
import sys
import threading
import traceback
from pathlib import Path
from typing import IO, Any

from teabot.recording.remote import TIMELINE, WriterReply, resolve


class Writer:
    """The stream, the camera and what went wrong, for the calls of one recording."""

    def __init__(self) -> None:
        import rerun

        self.rerun = rerun
        self.stream: Any = None
        self.folder = Path(".")
        self.camera: Any = None  # a DeferredCamera, once open_camera came and the renderer started
        self.camera_error: BaseException | None = None
        self.frames: list[tuple[float, Any]] = []  # (t, encoded image), logged at the close
        self.error: str | None = None  # the file could not be opened or written whole
        self.bug: str | None = None

    def open(self, application_id: str, path: str, learner: bool) -> None:
        from teabot.recording.blueprint import default_blueprint

        self.folder = Path(path).parent
        try:
            stream = self.rerun.RecordingStream(application_id)
            # sim_time is the one timeline; wall-clock log_time and a log tick would only add bytes.
            stream.set_log_time_enabled(False)
            stream.set_log_tick_enabled(False)
            stream.save(path, default_blueprint=default_blueprint(learner))
        except (RuntimeError, OSError) as exc:  # Rerun says RuntimeError for a file it cannot create
            self.error = f"cannot open {path}: {exc}"
            return
        self.stream = stream

    def open_camera(self, model: Any, name: str | None, size: tuple[int, int], jpeg_quality: int) -> None:
        from teabot.recording.camera import DeferredCamera

        try:
            self.camera = DeferredCamera(model, name, size, jpeg_quality)
        except Exception as exc:  # no EGL, no GL context: said in the action log, the recording goes on
            self.camera_error = exc

    def camera_frame(self, t: float, qpos: Any, mocap_pos: Any, mocap_quat: Any) -> None:
        from teabot.recording.camera import jpeg_image

        if self.camera is not None:
            self.camera.add(t, qpos, mocap_pos, mocap_quat)
            for taken, picture in self.camera.pictures():
                self.frames.append((taken, resolve(jpeg_image(picture, self.camera.jpeg_quality), self.rerun)))

    def call(self, method: str, args: tuple[Any, ...], kwargs: dict[str, Any]) -> None:
        """One call, unless an earlier one failed (what follows a failure is not made)."""
        if self.error is not None or self.bug is not None:
            return
        try:
            if method in ("open", "open_camera", "camera_frame"):
                getattr(self, method)(*args, **kwargs)
            else:
                getattr(self.stream, method)(*resolve(args, self.rerun), **resolve(kwargs, self.rerun))
        except Exception:
            self.bug = traceback.format_exc()

    def finish(self) -> WriterReply:
        """Log the camera's frames, then flush and close the file (bounded)."""
        from teabot.recording.closing import finish_stream

        try:
            if self.stream is not None and self.error is None and self.bug is None:
                self._log_camera()
        except Exception:
            self.bug = traceback.format_exc()
        finally:
            if self.camera is not None:
                self.camera.close()
            if self.stream is not None:
                self.error = finish_stream(self.stream, self.folder)
        return WriterReply(self.error, self.bug)

    def _log_camera(self) -> None:
        if self.frames:
            from teabot.recording.camera import CAMERA_ENTITY

            for t, image in self.frames:
                self.stream.set_time(TIMELINE, duration=t)
                self.stream.log(CAMERA_ENTITY, image)
        if self.camera_error is not None:
            self.stream.log("action/log", self.rerun.TextLog(
                f"camera: no frames, the renderer did not start ({type(self.camera_error).__name__}: "
                f"{self.camera_error})", level=self.rerun.TextLogLevel.WARN))


def _read(stdin: IO[bytes], inbox: queue.SimpleQueue[list[Any] | str | None]) -> None:
    """Put each batch on ``inbox``, then ``None`` at the end of stdin; a batch that does not
    unpickle here (a class this process cannot import) is put as its traceback: a bug."""
    try:
        while True:
            inbox.put(pickle.load(stdin))
    except (EOFError, OSError):  # the run closed the pipe, or died mid-batch
        pass
    except Exception:
        inbox.put(traceback.format_exc())
    finally:
        inbox.put(None)


def serve(stdin: IO[bytes], reply_pipe: IO[bytes]) -> WriterReply:
    """Make the calls that arrive on ``stdin`` until ``close`` or its end; the reply (also
    written to ``reply_pipe``, if the run still reads it)."""
    inbox: queue.SimpleQueue[list[Any] | str | None] = queue.SimpleQueue()
    # NumPy before the reader thread: the batches hold arrays, and two threads importing NumPy at
    # once fail ("cannot import name ... from partially initialized module numpy._core.numeric",
    # seen once ``import teabot`` stopped importing it on the way here); rerun goes on loading
    # in this thread while the reader unpickles.
    import numpy  # noqa: F401

    threading.Thread(target=_read, args=(stdin, inbox), name="teabot-recording-read", daemon=True).start()
    writer = Writer()
    closing = False
    while not closing and (batch := inbox.get()) is not None:
        if isinstance(batch, str):
            writer.bug = writer.bug or batch
            continue
        for method, args, kwargs in batch:
            if method == "close":
                closing = True
                break
            writer.call(method, args, kwargs)
    reply = writer.finish()
    try:
        reply_pipe.write(pickle.dumps(reply))
        reply_pipe.flush()
    except OSError:  # the run is gone (interrupted twice, killed): the file is all that is wanted
        pass
    return reply


def main(reply_fd: int) -> None:
    """The writer's life: ``reply_fd`` is where the reply goes (the process's stdout already
    goes to stderr, see ``remote.WRITER_BOOTSTRAP``)."""
    # The run handles Ctrl-C and SIGTERM and then closes the recording; the writer is told by
    # its stdin, not by signals (it is in a session of its own; this covers a direct kill -INT).
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    sys.stdout = sys.stderr
    try:
        with os.fdopen(reply_fd, "wb") as reply_pipe:
            serve(sys.stdin.buffer, reply_pipe)
    finally:
        # The file is closed and the reply sent: nothing is left to tear down with care. A file
        # writer that could not be finished is abandoned (closing.abandon), and Rerun's exit
        # hook would wait on it for ever; the GL context's and the interpreter's teardown would
        # only cost the run's wait (≈0.1 s).
        os._exit(0)
