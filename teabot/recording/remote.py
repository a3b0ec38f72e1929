"""Rerun at a distance: what to log is built here, the archetypes are made in the writer process.

Making Rerun's archetypes (Arrow arrays, from Python) and importing rerun-sdk are most of
what a recording costs, and all of it is Python, so on the physics' thread it is time the
physics waits (a fresh ``teabot run`` paid +27 to +43 % for it). The recorder's lanes therefore
write against :data:`rerun_call` (not ``rr``: it is not rerun), a stand-in for the ``rerun``
module whose attributes and calls only
*describe* a Rerun expression: ``rerun_call.Points3D.columns(positions=p).partition(n)`` is a
:class:`Call` tree holding ``p`` and ``n``. :class:`RemoteStream` has the methods of a
``rerun.RecordingStream`` the lanes use; it queues each call with its description, pickles
the queue in batches, and a thread of its own writes them to the writer process
(:mod:`.writer`), which runs on another core, evaluates each description with the real
rerun-sdk (:func:`resolve`) and calls the real stream. The process that steps the physics
never imports rerun-sdk.
"""

from __future__ import annotations

import functools
import json
import os
import pickle
import queue
import select
import subprocess
import sys
import threading
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Any

TIMELINE = "sim_time"  # the recording's one timeline (simulated seconds)
# How many queued calls make a batch. A batch is pickled on the physics' thread; larger ones
# cost the same per call and reach the writer later.
BATCH_CALLS = 256
# Seconds the writer may take, after the last batch, to log its backlog and close the file.
# Its own flush and close are bounded (:mod:`.closing`, 6 s); the rest is a margin for a
# loaded machine, where the writer may still be starting.
WRITER_GRACE_S = 60.0
# The writer's interpreter: the reply keeps stdout to itself from the first line (whatever an
# import prints goes to stderr), and it imports with this process's own sys.path (argv[1]),
# so it finds the same teabot, whether installed or found through a script's own path entry.
WRITER_BOOTSTRAP = (
    "import json, os, sys; reply = os.dup(1); os.dup2(2, 1); sys.path[:] = json.loads(sys.argv[1]); "
    "from teabot.recording.writer import main; main(reply)"
)
WRITER_COMMAND = (sys.executable, "-P", "-c", WRITER_BOOTSTRAP)  # -P: not the folder it starts in first


@dataclass(frozen=True, slots=True)
class Ref:
    """``rerun_call.<path>``: a name in the ``rerun`` module (a class, a function, a constant)."""

    path: tuple[str, ...]

    def __getattr__(self, name: str) -> Ref:
        if name.startswith("__"):  # pickle and copy ask for dunders; a Rerun name never is one
            raise AttributeError(name)
        return Ref((*self.path, name))

    def __call__(self, *args: Any, **kwargs: Any) -> Call:
        return Call(self, args, kwargs)


@dataclass(frozen=True, slots=True)
class Call:
    """``function(*args, **kwargs)``, where ``function`` is a :class:`Ref` or a method of a call's result."""

    function: Ref | Method
    args: tuple[Any, ...]
    kwargs: dict[str, Any]

    def __getattr__(self, name: str) -> Method:
        if name.startswith("__"):
            raise AttributeError(name)
        return Method(self, name)


@dataclass(frozen=True, slots=True)
class Method:
    """``call.name``: a method of what ``call`` returns (``rerun_call.Points3D.columns(...).partition``)."""

    of: Call
    name: str

    def __call__(self, *args: Any, **kwargs: Any) -> Call:
        return Call(self, args, kwargs)


rerun_call = Ref(())  # the stand-in for the ``rerun`` module: what it builds describes a call, makes nothing
rr = rerun_call  # its old name, kept for code outside teabot (it is not rerun: ``import rerun as rr`` is)


def resolve(value: Any, rerun: Any) -> Any:
    """The value that ``value`` describes, made with the module ``rerun``; containers are
    resolved item by item, anything else is itself."""
    if isinstance(value, Ref):
        return functools.reduce(getattr, value.path, rerun)
    if isinstance(value, Method):
        return getattr(resolve(value.of, rerun), value.name)
    if isinstance(value, Call):
        function = resolve(value.function, rerun)
        return function(*resolve(value.args, rerun), **resolve(value.kwargs, rerun))
    if type(value) in (list, tuple):  # exactly these: a named tuple is passed as it is
        return type(value)(resolve(item, rerun) for item in value)
    if type(value) is dict:
        return {key: resolve(item, rerun) for key, item in value.items()}
    return value


def escape_entity_path_part(name: str) -> str:
    """``rerun.escape_entity_path_part`` without importing rerun: letters, digits and ``_-.``
    stay; tab, newline and carriage return become ``\\t \\n \\r``; other printable ASCII gets a
    backslash, anything else ``\\u{XXXX}`` (a test holds it to Rerun's own)."""
    out = []
    for char in name:
        if char.isalnum() or char in "_-.":
            out.append(char)
        elif char in "\t\n\r":
            out.append({"\t": "\\t", "\n": "\\n", "\r": "\\r"}[char])
        elif char.isascii() and char.isprintable():
            out.append("\\" + char)
        else:
            out.append(f"\\u{{{ord(char):04X}}}")
    return "".join(out)


class WriterFault(RuntimeError):
    """The writer process could not make a call: a fault in the recorder's code, not in the disk."""


@dataclass(frozen=True)
class WriterReply:
    """How the writer ended: ``error`` says why the file is not whole (a full disk, a dead writer);
    ``bug`` is the traceback of a call the writer could not make (a fault in the lanes' code)."""

    error: str | None
    bug: str | None = None


class RemoteStream:
    """A ``rerun.RecordingStream`` in the writer process (see the module docstring), and the
    recording's camera, which draws there too.

    Starting it starts the writer, which opens ``path`` with the viewer's default layout
    (:func:`teabot.recording.blueprint.default_blueprint` of ``learner``) and logs on the
    ``sim_time`` timeline only. Calls are queued and sent in batches; :meth:`close` sends the
    rest, waits for the writer to close the file and returns its :class:`WriterReply`.
    """

    def __init__(self, application_id: str, path: Path, learner: bool) -> None:
        self.process = subprocess.Popen(
            [*WRITER_COMMAND, json.dumps(sys.path)],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE,
            start_new_session=True,  # a Ctrl-C at the terminal is the run's to handle; the writer finishes the file
        )
        self.pending: list[tuple[str, tuple[Any, ...], dict[str, Any]]] = [("open", (application_id, str(path), learner), {})]
        self.outbox: queue.SimpleQueue[bytes | None] = queue.SimpleQueue()
        self.broken: str | None = None  # why the writer stopped taking batches, if it did
        self.fault: str | None = None  # a call that could not be sent (it would not pickle): a bug
        self.reply: WriterReply | None = None  # once closed
        self.sender = threading.Thread(target=self._send, name="teabot-recording-send", daemon=True)
        self.sender.start()

    # -- the calls of rerun.RecordingStream that the lanes make ------------------------------
    def log(self, entity: str, *archetypes: Any, static: bool = False) -> None:
        self._queue("log", (entity, *archetypes), {"static": static})

    def send_columns(self, entity: str, indexes: Any, columns: Any) -> None:
        self._queue("send_columns", (entity,), {"indexes": indexes, "columns": columns})

    def set_time(self, timeline: str, **when: Any) -> None:
        self._queue("set_time", (timeline,), when)

    def send_property(self, name: str, values: Any) -> None:
        self._queue("send_property", (name, values), {})

    def send_recording_name(self, name: str) -> None:
        self._queue("send_recording_name", (name,), {})

    # -- what the writer adds: the camera, drawn there --------------------------------------
    def open_camera(self, model: Any, name: str | None, size: tuple[int, int], jpeg_quality: int) -> None:
        """Start the writer's offscreen renderer of ``model`` (sent whole, as MJB)."""
        self._queue("open_camera", (model, name, size, jpeg_quality), {})

    def camera_frame(self, t: float, data: Any) -> None:
        """A frame of ``data``'s configuration (joint positions, mocap poses) at simulated time ``t``."""
        self._queue("camera_frame", (t, data.qpos.copy(), data.mocap_pos.copy(), data.mocap_quat.copy()), {})

    def _queue(self, method: str, args: tuple[Any, ...], kwargs: dict[str, Any]) -> None:
        if self.reply is not None:
            raise RuntimeError(f"{method}: the recording is closed")
        self.pending.append((method, args, kwargs))
        if len(self.pending) >= BATCH_CALLS:
            self.send()

    # -- batches -------------------------------------------------------------------------
    def send(self) -> None:
        """Pickle the queued calls and hand them to the sending thread. A call that does not
        pickle is a bug: it is kept as :attr:`fault` and its batch dropped (the writer makes
        what came before, and the reply carries the fault)."""
        batch, self.pending = self.pending, []
        if not batch or self.fault is not None:
            return
        try:
            self.outbox.put(pickle.dumps(batch, protocol=pickle.HIGHEST_PROTOCOL))
        except Exception:
            self.fault = traceback.format_exc()

    def _send(self) -> None:
        pipe = self.process.stdin
        assert pipe is not None
        while (batch := self.outbox.get()) is not None:
            if self.broken is None:
                try:
                    pipe.write(batch)
                    pipe.flush()
                except OSError as exc:  # the writer died: what it had is in the .partial file
                    self.broken = f"the recording's writer stopped ({type(exc).__name__})"
        try:
            pipe.close()
        except OSError:
            pass

    def close(self) -> WriterReply:
        """Send what is queued, let the writer close the file, and say how it went (within
        :data:`WRITER_GRACE_S`; a writer that takes longer is killed, and the reply says so).

        Interrupted while it waits (Ctrl-C), it leaves the writer to finish the file on its own:
        the end of its stdin tells it to."""
        if self.reply is not None:
            return self.reply
        try:
            self.pending.append(("close", (), {}))
            self.send()
        finally:
            self.outbox.put(None)
        deadline = time.monotonic() + WRITER_GRACE_S
        self.sender.join(WRITER_GRACE_S)  # a writer that reads nothing leaves the sender blocked
        replied = self._read_to_end(deadline)
        if replied is None:
            self.process.kill()
            self.process.wait()
            self.sender.join()
            reply = WriterReply(f"the recording's writer did not finish within {WRITER_GRACE_S:g} s")
        else:
            try:
                self.process.wait(max(deadline - time.monotonic(), 1.0))  # it exits as soon as it has replied
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
            try:
                reply = pickle.loads(replied)
            except Exception:  # it died: nothing, or half a reply
                reply = None
            if not isinstance(reply, WriterReply):
                reply = WriterReply(self.broken or f"the recording's writer stopped (exit code {self.process.returncode})")
        if self.fault is not None:
            reply = WriterReply(reply.error, self.fault)
        self.reply = reply
        return reply

    def _read_to_end(self, deadline: float) -> bytes | None:
        """All the writer writes to its stdout until it exits; ``None`` if it has not by ``deadline``."""
        stdout = self.process.stdout
        assert stdout is not None
        poller = select.poll()
        poller.register(stdout.fileno(), select.POLLIN)
        chunks = []
        with stdout:
            while True:
                left = deadline - time.monotonic()
                if left <= 0 or not poller.poll(left * 1000):
                    return None
                chunk = os.read(stdout.fileno(), 65536)
                if not chunk:
                    return b"".join(chunks)
                chunks.append(chunk)
