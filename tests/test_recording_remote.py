"""The recorder's descriptions of Rerun calls, and the writer process that makes them."""

from __future__ import annotations

import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import rerun

from teabot.recording.reader import entity_values, recording_summary
from teabot.recording.remote import RemoteStream, WriterReply, escape_entity_path_part, resolve, rerun_call


def arrow(archetype: object, component: str) -> list:
    return getattr(archetype, component).as_arrow_array().to_pylist()


def test_a_description_makes_what_rerun_makes() -> None:
    points = np.arange(12.0).reshape(4, 3)
    described = rerun_call.Points3D.columns(positions=points).partition([1, 3])
    described = pickle.loads(pickle.dumps(described))  # as it travels to the writer
    made = resolve(described, rerun)
    direct = rerun.Points3D.columns(positions=points).partition([1, 3])
    assert [c.as_arrow_array().to_pylist() for c in made] == [c.as_arrow_array().to_pylist() for c in direct]
    text = resolve(rerun_call.TextLog("hi", level=rerun_call.TextLogLevel.WARN), rerun)
    assert arrow(text, "text") == ["hi"] and arrow(text, "level") == ["WARN"]
    assert resolve([rerun_call.ViewCoordinates.RUB, {"k": 1}], rerun) == [rerun.ViewCoordinates.RUB, {"k": 1}]


def test_a_description_is_not_mistaken_for_a_protocol() -> None:
    """Pickle and copy ask objects for dunders; a description must answer like any object."""
    with pytest.raises(AttributeError):
        rerun_call.Points3D.__getnewargs_ex__
    with pytest.raises(AttributeError):
        rerun_call.Points3D(positions=[[0, 0, 0]]).__reduce_ex_custom__


@pytest.mark.parametrize("name", ["cup", "yumi_link_1_r", "milk.jug-2", "a b/c", "tab\there", "x:y[0]", "café",
                                  "a\u0301", "\x01", "\u00a0", "日本", "line\nbreak\r", "²"])
def test_entity_names_are_escaped_as_rerun_escapes_them(name: str) -> None:
    assert escape_entity_path_part(name) == rerun.escape_entity_path_part(name)


def test_the_physics_process_never_imports_rerun() -> None:
    """What keeps recording cheap (from +27–43 % to 12–16 % for a fresh ``teabot run``): rerun-sdk
    is imported only by the writer process."""
    code = ("import sys, teabot.recording.recorder, teabot.recording.camera, teabot.run.pipeline; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'rerun'))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_the_writer_makes_the_calls_in_order(tmp_path: Path) -> None:
    path = tmp_path / "calls.rrd"
    stream = RemoteStream("test", path, learner=False)
    for i in range(600):  # more than a batch
        stream.set_time("sim_time", duration=0.1 * i)
        stream.log("count", rerun_call.Scalars(float(i)))
    stream.send_recording_name("counting")
    reply = stream.close()
    assert reply.error is None and reply.bug is None
    values = entity_values(path, "/count", "Scalars:scalars")
    assert [v for _, v in values] == [[float(i)] for i in range(600)]
    assert values[-1][0] == pytest.approx(59.9)


def test_a_call_the_writer_cannot_make_is_a_bug_not_a_disk_error(tmp_path: Path) -> None:
    path = tmp_path / "bug.rrd"
    stream = RemoteStream("test", path, learner=False)
    stream.log("before", rerun_call.Scalars(1.0))
    stream.log("bad", rerun_call.NoSuchArchetype(1))
    stream.log("after", rerun_call.Scalars(2.0))
    reply = stream.close()
    assert reply.error is None and "AttributeError" in reply.bug and "NoSuchArchetype" in reply.bug
    held = recording_summary(path)
    assert "/before" in held and "/after" not in held  # what came before is kept, nothing after


def test_a_recorder_whose_writer_fails_a_call_raises_and_keeps_the_partial_file(tmp_path: Path) -> None:
    from teabot import TeaEnv
    from teabot.recording import Recorder
    from teabot.recording.remote import WriterFault

    env = TeaEnv(seed=0)
    recorder = Recorder(tmp_path / "x.rrd", env, camera_hz=0)
    recorder.stream.log("bad", rerun_call.NoSuchArchetype())
    with pytest.raises(WriterFault, match="the recording's writer failed on a call"):
        recorder.close()
    assert not recorder.complete and (tmp_path / "x.rrd.partial").is_file()


def test_what_a_library_prints_in_the_writer_does_not_spoil_its_reply(tmp_path: Path, monkeypatch) -> None:
    from teabot.recording import remote

    importing = "from teabot.recording.writer import main"
    assert importing in remote.WRITER_BOOTSTRAP
    chatty = remote.WRITER_BOOTSTRAP.replace(  # an import that prints, from Python and from C
        importing, f"print('a banner'); os.write(1, b'from C'); {importing}")
    monkeypatch.setattr(remote, "WRITER_COMMAND", (sys.executable, "-P", "-c", chatty))
    stream = RemoteStream("test", tmp_path / "chatty.rrd", learner=False)
    stream.log("x", rerun_call.Scalars(1.0))
    assert stream.close() == WriterReply(None, None)


def test_the_writer_imports_the_runs_own_teabot_wherever_it_starts(tmp_path: Path, monkeypatch) -> None:
    """A folder with another ``teabot`` in it (another checkout) is not what the writer imports."""
    impostor = tmp_path / "teabot"
    impostor.mkdir()
    (impostor / "__init__.py").write_text("raise ImportError('the wrong teabot')\n")
    monkeypatch.chdir(tmp_path)
    stream = RemoteStream("test", tmp_path / "here.rrd", learner=False)
    stream.log("x", rerun_call.Scalars(1.0))
    assert stream.close() == WriterReply(None, None)


def test_a_call_that_does_not_pickle_is_a_bug_and_the_stream_still_closes(tmp_path: Path) -> None:
    stream = RemoteStream("test", tmp_path / "lambda.rrd", learner=False)
    stream.log("before", rerun_call.Scalars(1.0))
    stream.send()
    stream.log("bad", rerun_call.Scalars(lambda: 1.0))  # a lambda does not pickle
    stream.send()
    reply = stream.close()
    assert reply.error is None and "pickle" in reply.bug.lower()
    assert stream.close() is reply and stream.process.returncode == 0  # closed once, the writer gone
    assert "/before" in recording_summary(tmp_path / "lambda.rrd")
    with pytest.raises(RuntimeError, match="closed"):
        stream.log("late", rerun_call.Scalars(2.0))


def test_a_batch_the_writer_cannot_unpickle_is_a_bug_not_a_hang(tmp_path: Path, monkeypatch) -> None:
    import types

    ghost = types.ModuleType("ghost_module")  # importable here only: the writer cannot unpickle its class
    exec("class Ghost:\n    pass", ghost.__dict__)
    ghost.Ghost.__module__ = "ghost_module"
    monkeypatch.setitem(sys.modules, "ghost_module", ghost)
    stream = RemoteStream("test", tmp_path / "ghost.rrd", learner=False)
    stream.log("before", rerun_call.Scalars(1.0))
    stream.send()
    stream.log("bad", ghost.Ghost())
    reply = stream.close()
    assert reply.error is None and "ghost_module" in reply.bug and stream.fault is None  # it failed over there
    assert "/before" in recording_summary(tmp_path / "ghost.rrd")


def test_a_recorder_that_fails_while_starting_leaves_no_writer_running(tmp_path: Path, monkeypatch) -> None:
    from teabot import TeaEnv
    from teabot.recording import recorder as recorder_module

    started: list[RemoteStream] = []

    class Watched(RemoteStream):
        def __init__(self, *args, **kwargs) -> None:
            super().__init__(*args, **kwargs)
            started.append(self)

    def broken_geometry(*args, **kwargs):
        raise RuntimeError("a fault while logging the geometry")

    monkeypatch.setattr(recorder_module, "RemoteStream", Watched)
    monkeypatch.setattr(recorder_module, "log_geometry", broken_geometry)
    env = TeaEnv(seed=0)
    with pytest.raises(RuntimeError, match="geometry"):
        recorder_module.Recorder(tmp_path / "x.rrd", env, camera_hz=0)
    assert len(started) == 1 and started[0].process.returncode == 0  # closed and waited for
    assert (tmp_path / "x.rrd.partial").is_file() and not (tmp_path / "x.rrd").exists()


def test_a_writer_fault_does_not_hide_the_exception_that_ends_an_episode(tmp_path: Path) -> None:
    from teabot import TeaEnv
    from teabot.recording import Recorder

    env = TeaEnv(seed=0)
    with pytest.raises(KeyboardInterrupt):
        with Recorder(tmp_path / "x.rrd", env, camera_hz=0) as recorder:
            recorder.stream.log("bad", rerun_call.NoSuchArchetype())
            raise KeyboardInterrupt  # Ctrl-C: the run's own handling must see it, not the writer's fault
    status = recorder.status("SIGINT")
    assert not status.complete and status.error == "the recording's writer failed on a call"
