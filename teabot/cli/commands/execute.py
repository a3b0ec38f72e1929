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
from pathlib import Path

from tasks.task import ACTIONS, validate_action
from teabot.cli import EXIT_FAILED, EXIT_OK, UsageError, bad_input, output_path, seed_value
from teabot.run.output import check_writable_folder, clear_previous_run, write_json_atomically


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
    from teabot.world.env import TeaEnv
    from teabot.recording import Recorder
    from teabot.run.execution import execute_action

    env = TeaEnv(seed=args.seed)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        clear_previous_run(out)
    executed = []
    print(f"seed {args.seed}, noise {noise:g}, initial state {list(env.state())}")
    recording = dict(name=f"execute seed {args.seed}", learner=False,  # no learner: no weights or policy tabs
                     properties={"command": "teabot execute", "seed": args.seed, "noise": noise,
                                 "actions": " ".join(actions)})
    with Recorder(out / "episode.rrd", env, **recording) if out is not None else nullcontext() as recorder:
        for action in actions:
            outcome = execute_action(env, action, noise, recorder)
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
