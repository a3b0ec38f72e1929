"""``teabot run``: learn to make tea from untrustworthy demonstrations, then make it.

The main job, end to end (the pipeline is :func:`teabot.run.pipeline.run_tea`): generate a
study of demonstrations (some adversarial), fit a learner, show the weight it gives each
demonstration and which ones it distrusts, plan from the empty cup, and make the tea on
the simulated YuMi closed-loop. Writes ``DIR/report.json`` and the Rerun recording
``DIR/episode.rrd``; exits 0 only when the tea was made with hot water.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import TYPE_CHECKING

from tasks import KINDS, SOURCES, SPREADS
from teabot.cli import EXIT_FAILED, EXIT_OK, UsageError, bad_input, output_path, recording_failed
from teabot.learner_names import LEARNERS
from teabot.run.interrupts import interrupt_within, interruption

if TYPE_CHECKING:
    from teabot.run.pipeline import RunConfig


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "run",
        help="learn from (partly adversarial) demonstrations, plan, make the tea closed-loop, record it",
        description=__doc__.splitlines()[0],
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the study, the learner and the scene (default 0)")
    parser.add_argument("--participants", type=int, default=3, help="demonstrators in the study (default 3, the paper's)")
    parser.add_argument("--trials", type=int, default=12, help="trials per participant (default 12, the paper's)")
    parser.add_argument(
        "--adversarial",
        type=int,
        default=None,
        metavar="K",
        help="how many demonstrations are adversarial (default: a third of them, 12 of 36)",
    )
    parser.add_argument("--kind", choices=KINDS, default="missing", help="how adversaries go wrong (default missing)")
    parser.add_argument(
        "--spread", choices=SPREADS, default="random",
        help="adversaries at random, or whole participants making the same mistake (default random)",
    )
    parser.add_argument("--learner", default="rmaxent", metavar="NAME|module:callable",
                        help=f"the learner: {', '.join(LEARNERS)} (default rmaxent), or a plug-in module:callable "
                             "(docs/learners.md)")
    parser.add_argument(
        "--trusted",
        default=None,
        metavar="M|auto",
        help="R-MaxEnt's number of trusted demonstrations, or 'auto' to estimate it (default: D - K)",
    )
    parser.add_argument(
        "--source", choices=SOURCES, default="symbolic",
        help="demonstrations from the symbolic model (instant) or performed by the simulated YuMi (default symbolic)",
    )
    parser.add_argument("--max-attempts", type=int, default=3, help="tries of one action in one state (default 3)")
    parser.add_argument("--out", type=output_path, default=Path("runs/latest"), help="folder for report.json and episode.rrd")
    parser.add_argument("--no-record", action="store_true", help="do not write the Rerun recording")
    parser.set_defaults(func=run)


def parse_trusted(text: str | None) -> int | str | None:
    """``--trusted``: an integer, ``auto``, or (not given) the default, D - K."""
    if text is None or text == "auto":
        return text
    try:
        return int(text)
    except ValueError:
        raise UsageError(f"--trusted must be an integer or 'auto', got {text!r}") from None


def validate(args: argparse.Namespace) -> RunConfig:
    """Check every argument before any work is done; raise ``UsageError`` naming the bad one."""
    from teabot.run.pipeline import ConfigError, RunConfig  # noqa: F811 - at run time, not only for types

    try:
        config = RunConfig(
            seed=args.seed, participants=args.participants, trials=args.trials, adversarial=args.adversarial,
            kind=args.kind, spread=args.spread, learner=args.learner, trusted=parse_trusted(args.trusted),
            source=args.source, max_attempts=args.max_attempts, out=args.out, record=not args.no_record,
        )
    except ConfigError as exc:
        raise UsageError(f"--{exc.field.replace('_', '-')} {exc.problem}") from None
    return config


def check_out(out: Path) -> None:
    """``--out``: a folder that can be written (checked first: a signal while the learners load
    below then has a folder to report in)."""
    from teabot.run.output import check_writable_folder

    with bad_input():
        check_writable_folder(out, files=("report.json", "episode.rrd"))


def run(args: argparse.Namespace) -> int:
    check_out(args.out)
    try:
        config = validate(args)
        os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering for the recorder's camera
        from teabot.run.pipeline import run_tea
    except BaseException as exc:  # a signal while the learners or the pipeline load: the report says so
        interrupt = interrupt_within(exc)
        if interrupt is not None:
            from teabot.run.pipeline import write_report_of_a_start

            write_report_of_a_start(args.out, args.seed, args.learner, interruption(interrupt))
        raise

    result = run_tea(config)
    status = result.recording_status
    if status is not None and not status.complete:
        return recording_failed("run", status, config.out / "report.json")
    return EXIT_OK if result.success else EXIT_FAILED
