"""Viewing a recording on a machine without a display (README, "Viewing a recording on a
headless server"): ``rerun --serve-web`` serves the web viewer over HTTP and the recording
over gRPC, on the loopback interface only; a browser elsewhere reaches both through an ssh
port forward. Here: the server starts on free loopback ports, loads the file, serves the
viewer's page and its WebAssembly, accepts connections on the gRPC port, and is stopped
(bounded in time; nothing listens beyond 127.0.0.1)."""

from __future__ import annotations

import contextlib
import os
import shutil
import sys
import signal
import socket
import subprocess
import time
import urllib.request
from pathlib import Path

import pytest

from teabot.recording import Recorder

RERUN = shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))  # the viewer beside this Python
LOOPBACK = "127.0.0.1"
STARTUP_SECONDS = 60.0


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind((LOOPBACK, 0))
        return int(probe.getsockname()[1])


def get(url: str) -> tuple[int, bytes]:
    with urllib.request.urlopen(url, timeout=10) as response:  # noqa: S310 - a loopback URL built here
        return response.status, response.read()


def test_the_web_viewer_serves_a_recording_on_loopback(tmp_path: Path) -> None:
    from teabot.world.env import TeaEnv

    recording = tmp_path / "episode.rrd"
    env = TeaEnv(seed=0)
    with Recorder(recording, env, camera_hz=0):
        env.step(50)
    grpc_port, web_port = free_port(), free_port()
    command = [RERUN, "--serve-web", "--bind", LOOPBACK, "--port", str(grpc_port),
               "--web-viewer-port", str(web_port), str(recording)]
    log = tmp_path / "server.log"
    # A session of its own: `rerun` is a Python launcher that runs the real binary as its child,
    # so the server is stopped by its process group (the group this test made), not its pid.
    with log.open("w") as output:
        # Rerun's log names the file it serves; `teabot` turns that log off (RUST_LOG=off) in this process.
        environment = {**os.environ, "RUST_LOG": "info"}
        server = subprocess.Popen(command, stdout=output, stderr=subprocess.STDOUT, start_new_session=True,
                                  env=environment)
    try:
        deadline, page = time.monotonic() + STARTUP_SECONDS, b""
        while time.monotonic() < deadline and server.poll() is None:
            try:
                status, page = get(f"http://{LOOPBACK}:{web_port}/")
                break
            except OSError:
                time.sleep(0.25)
        assert server.poll() is None, "the server exited"
        assert status == 200 and b"re_viewer" in page, page[:200]
        status, wasm = get(f"http://{LOOPBACK}:{web_port}/re_viewer_bg.wasm")
        assert status == 200 and wasm[:4] == b"\0asm" and len(wasm) > 1_000_000
        with socket.create_connection((LOOPBACK, grpc_port), timeout=10):
            pass  # the gRPC server the viewer's ?url=rerun+http://...:<port>/proxy reads the file from
        with pytest.raises(OSError):  # loopback only: not on the machine's other addresses
            address = socket.gethostbyname(socket.gethostname())
            if address.startswith("127."):
                raise OSError("no other address to try")
            socket.create_connection((address, web_port), timeout=2).close()
    finally:
        os.killpg(server.pid, signal.SIGTERM)
        try:
            server.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(server.pid, signal.SIGKILL)
            server.wait(timeout=10)
    with contextlib.suppress(ProcessLookupError):  # the launcher's child too, if it outlived it
        os.killpg(server.pid, signal.SIGKILL)
    assert str(recording) in log.read_text(), log.read_text()[-2000:]
