"""``teabot execute``: run a sequence of actions on the simulated YuMi, headless.

Each action is a motion primitive (:mod:`teabot.primitives`); the physics decides
whether it worked. Prints every outcome and the state after it, writes
``DIR/report.json`` and the Rerun recording ``DIR/episode.rrd``,
and exits 0 only if every action succeeded.
"""

from __future__ import annotations

import argparse
import os
from contextlib import nullcontext
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from tasks.task import ACTIONS, validate_action
from teabot.cli import EXIT_FAILED, EXIT_OK, UsageError, bad_input, output_path, recording_failed, seed_value
from teabot.run.interrupts import interrupt_within, interruption
from teabot.run.output import SpaceReserve, check_writable_folder, clear_previous_run, write_report

if TYPE_CHECKING:
    from teabot.world.env import TeaEnv


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "execute",
        help="run a sequence of actions on the simulated YuMi and report what the physics did",
        description=__doc__.splitlines()[0],
    )
    parser.add_argument(
        "--actions",
        required=True,
        help=f"comma-separated action names, run in order; known: {','.join(ACTIONS)}",
    )
    parser.add_argument("--seed", type=seed_value, default=0, help="seed of the scene layout and of the motion noise (default 0)")
    parser.add_argument(
        "--noise",
        type=float,
        default=0.0,
        help="scale of the human-like motion noise: 0 is the clean script, 1 the documented default human (default 0)",
    )
    parser.add_argument("--out", type=output_path, default=None, help="folder for report.json (and episode.rrd); none: print only")
    parser.set_defaults(func=run)


def parse_actions(text: str) -> list[str]:
    """The action names of a comma-separated list, validated; raises ``UsageError``."""
    names = [name.strip() for name in text.split(",")]
    if not any(names):
        raise UsageError("--actions is empty: give at least one action")
    if "" in names:
        raise UsageError(f"--actions has an empty entry: {text!r}")
    for name in names:
        try:
            validate_action(name)
        except ValueError as exc:
            raise UsageError(str(exc)) from None
    return names


def validate_noise(scale: float) -> float:
    from tasks.study import MAX_NOISE_SCALE

    if not 0.0 <= scale <= MAX_NOISE_SCALE:  # (a NaN fails too)
        raise UsageError(f"--noise must be within 0 ... {MAX_NOISE_SCALE:g}, got {scale}")
    return scale


def validate_out(out: Path | None) -> Path | None:
    if out is None:
        return None
    with bad_input():
        return check_writable_folder(out, files=("report.json", "episode.rrd"))


def run(args: argparse.Namespace) -> int:
    actions = parse_actions(args.actions)
    noise = validate_noise(args.noise)
    out = validate_out(args.out)

    os.environ.setdefault("MUJOCO_GL", "egl")  # headless: the recorder's camera renders offscreen
    episode = Episode(seed=args.seed, noise=noise)
    if out is None:
        return episode.run(episode.open_scene(), actions, None)
    reserve: SpaceReserve | None = None
    try:
        try:
            out.mkdir(parents=True, exist_ok=True)
            clear_previous_run(out)
            reserve = SpaceReserve(out)  # room for the report, should the recording fill the disk
            code = episode.run(episode.open_scene(), actions, out)
        except BaseException as exc:  # a signal at any moment, also inside an import (``import mujoco``)
            interrupt = interrupt_within(exc)
            if interrupt is not None and episode.interrupted is None:
                episode.interrupted = interruption(interrupt)
            raise
        finally:  # the report, also when interrupted (Ctrl-C, SIGTERM), which then goes on up
            if episode.finished or episode.interrupted is not None:
                if reserve is not None:
                    reserve.release()
                write_report(out, episode.report(out))
                print(f"wrote {out / 'report.json'}")
    finally:  # whatever happened, the room goes back
        if reserve is not None:
            reserve.release()
    if episode.recorder is not None and not episode.recorder.complete:
        return recording_failed("execute", episode.recorder.status(), out / "report.json")
    return code


@dataclass
class Episode:
    """The actions as they are executed: what the report says, also of an interrupted episode."""

    seed: int
    noise: float
    executed: list[dict[str, Any]] = field(default_factory=list)
    recorder: Any = None  # teabot.recording.Recorder, once open
    interrupted: str | None = None  # the signal that stopped it
    finished: bool = False
    env: Any = None  # teabot.world.env.TeaEnv, once built

    def open_scene(self) -> Any:
        """The scene (``TeaEnv``): MuJoCo imported and the model compiled."""
        from teabot.world.env import TeaEnv

        self.env = TeaEnv(seed=self.seed)
        return self.env

    def run(self, env: TeaEnv, actions: list[str], out: Path | None) -> int:
        """Execute ``actions`` in ``env`` (recorded into ``out``); 0 when every action was ok, else 1."""
        from teabot.recording import Recorder
        from teabot.run.execution import execute_action

        try:
            print(f"seed {self.seed}, noise {self.noise:g}, initial state {list(env.state())}")
            recording = dict(name=f"execute seed {self.seed}", learner=False,  # no learner: no weights or policy tabs
                             properties={"command": "teabot execute", "seed": self.seed, "noise": self.noise,
                                         "actions": " ".join(actions)})
            with Recorder(out / "episode.rrd", env, **recording) if out is not None else nullcontext() as self.recorder:
                for action in actions:
                    outcome = execute_action(env, action, self.noise, self.recorder)
                    self.executed.append({"action": action, **outcome.to_dict()})
                    verdict = "ok" if outcome.ok else f"FAILED ({outcome.reason})"
                    print(f"{action:<14} {verdict:<24} state {list(outcome.state_after)}  "
                          f"{outcome.sim_time:6.2f} s simulated")
        except BaseException as exc:  # a signal, also one inside an import (the recorder's ``import rerun``)
            interrupt = interrupt_within(exc)
            if interrupt is not None:
                self.interrupted = interruption(interrupt)
            raise
        self.finished = True
        return EXIT_OK if self.ok else EXIT_FAILED

    @property
    def ok(self) -> bool:
        return self.finished and all(step["ok"] for step in self.executed)

    def report(self, out: Path) -> dict[str, Any]:
        """``report.json``: every outcome, the final state, the recording (whole or ``.partial``);
        stopped before the scene was built, no state (``final_state`` empty)."""
        env = self.env
        if self.recorder is not None:
            recording: dict[str, Any] | None = self.recorder.status(self.interrupted).to_dict()
        elif (out / "episode.rrd.partial").exists():  # stopped while the recorder was opening its file
            from teabot.recording.closing import RecordingStatus

            recording = RecordingStatus(out / "episode.rrd.partial", complete=False,
                                        interrupted=self.interrupted).to_dict()
        else:
            recording = None
        report = {
            "seed": self.seed,
            "noise": self.noise,
            "ok": self.ok,
            "final_state": list(env.state()) if env is not None else [],
            "water_temperature": env.water_temperature() if env is not None else None,
            "executed": self.executed,
            "recording": recording,
        }
        if self.interrupted is not None:
            report["interrupted"] = self.interrupted
        return report
