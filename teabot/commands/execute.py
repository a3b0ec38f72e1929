"""``teabot execute``: run a sequence of actions on the simulated YuMi, headless.

Each action is a motion primitive (:mod:`teabot.primitives`); the physics decides
whether it worked. Prints every outcome and the state after it, writes
``DIR/report.json`` (and ``DIR/episode.rrd`` when the Rerun recorder is installed),
and exits 0 only if every action succeeded.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import tempfile
from contextlib import AbstractContextManager, nullcontext
from pathlib import Path

from tasks.task import ACTIONS, validate_action
from teabot.cli import EXIT_FAILED, EXIT_OK, UsageError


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
    parser.add_argument("--seed", type=int, default=0, help="seed of the scene layout and of the motion noise (default 0)")
    parser.add_argument(
        "--noise",
        type=float,
        default=0.0,
        help="scale of the human-like motion noise: 0 is the clean script, 1 the documented default human (default 0)",
    )
    parser.add_argument("--out", type=Path, default=None, help="folder for report.json (and episode.rrd); none: print only")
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
    if not math.isfinite(scale) or scale < 0:
        raise UsageError(f"--noise must be a finite number >= 0, got {scale}")
    return scale


def validate_out(out: Path | None) -> Path | None:
    if out is not None and out.exists() and not out.is_dir():
        raise UsageError(f"--out {out} exists and is not a folder")
    return out


def write_json_atomically(path: Path, payload: dict) -> None:
    """Write ``payload`` to ``path`` through a temporary file, so no half-written report is left."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    with os.fdopen(fd, "w") as handle:
        json.dump(payload, handle, indent=2)
        handle.write("\n")
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes it private; a report is an ordinary file
    os.replace(tmp, path)


def open_recorder(out: Path | None, env: object) -> AbstractContextManager:
    """A Rerun recorder writing ``out/episode.rrd`` if one is wanted and installed (a context
    manager: the file appears complete on exit), else a context that does nothing."""
    if out is None:
        return nullcontext()
    try:
        from teabot.recording import Recorder
    except ModuleNotFoundError as exc:
        if exc.name == "teabot.recording":
            return nullcontext()
        raise
    return Recorder(out / "episode.rrd", env)


def run(args: argparse.Namespace) -> int:
    actions = parse_actions(args.actions)
    noise = validate_noise(args.noise)
    out = validate_out(args.out)

    os.environ.setdefault("MUJOCO_GL", "egl")  # headless: the recorder's camera renders offscreen
    from teabot.env import TeaEnv

    env = TeaEnv(seed=args.seed)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    executed = []
    print(f"seed {args.seed}, noise {noise:g}, initial state {list(env.state())}")
    with open_recorder(out, env):
        for action in actions:
            outcome = env.execute(action, noise=noise)
            executed.append({"action": action, **outcome.to_dict()})
            verdict = "ok" if outcome.ok else f"FAILED ({outcome.reason})"
            print(f"{action:<14} {verdict:<24} state {list(outcome.state_after)}  {outcome.sim_time:6.2f} s simulated")
    all_ok = all(step["ok"] for step in executed)
    if out is not None:
        report = {
            "seed": args.seed,
            "noise": noise,
            "ok": all_ok,
            "final_state": list(env.state()),
            "water_temperature": env.water_temperature(),
            "executed": executed,
        }
        write_json_atomically(out / "report.json", report)
        print(f"wrote {out / 'report.json'}")
    return EXIT_OK if all_ok else EXIT_FAILED
