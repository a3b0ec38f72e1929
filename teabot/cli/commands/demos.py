"""``teabot demos``: generate a study of scripted human demonstrations, or check a file.

Generate: ``--participants P --trials T`` people with habits (``tasks.participants``),
``--adversarial K`` of the ``P × T`` demonstrations wrong (a count, or a fraction such
as ``0.25``), written to ``--out FILE.jsonl`` in the ``teabot-demo/1`` format. With
``--source sim`` every demonstration is performed by the simulated YuMi and its states
are read off the physics (minutes, not milliseconds).

Check: ``--check FILE.jsonl`` validates a file strictly and prints a summary per
participant (counts, labels, orders, hesitations); a bad file is exit code 2 with the
reader's one-line message.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any, Sequence

from tasks.adversaries import KINDS, SPREADS
from tasks.demonstration import Demonstration
from tasks.task import ACTION_BIT, BIT_INDEX, INGREDIENT_ACTIONS, water_was_hot
from teabot.cli import EXIT_IO, EXIT_OK, UsageError, bad_input, output_path, shown

# One letter per action for printing orders: K(ettle) W(ater) M(ilk) S(ugar) T(eabag) s(tir).
ACTION_LETTER: dict[str, str] = {
    "switch_kettle": "K", "add_water": "W", "add_milk": "M", "add_sugar": "S", "add_teabag": "T", "stir": "s",
}


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "demos",
        help="generate scripted human demonstrations (some adversarial) or check a demonstration file",
        description="Generate a study of scripted human demonstrations (some adversarial), or check a file.",
    )
    mode = parser.add_mutually_exclusive_group(required=True)
    mode.add_argument("--out", type=output_path, metavar="FILE.jsonl", help="write the generated study to this .jsonl file")
    mode.add_argument("--check", type=Path, metavar="FILE", help="validate FILE and print a per-participant summary")
    parser.add_argument("--participants", type=int, default=3, metavar="P", help="number of participants (default 3, the paper's)")
    parser.add_argument("--trials", type=int, default=12, metavar="T", help="trials per participant (default 12, the paper's)")
    parser.add_argument(
        "--adversarial", default="0", metavar="K",
        help="adversarial demonstrations: a count 0..P*T, or a fraction with a decimal point, e.g. 0.25 (default 0)",
    )
    parser.add_argument("--kind", choices=KINDS, default="missing",
                        help="missing: ingredients left out (the paper's); cold: water poured before the kettle boiled")
    parser.add_argument("--spread", choices=SPREADS, default="random",
                        help="random: any demonstrations; systematic: whole participants repeat the same mistake")
    parser.add_argument("--missing", type=int, default=1, metavar="N", help="ingredients a 'missing' adversary leaves out (default 1)")
    parser.add_argument("--hesitation", type=float, default=None, metavar="P",
                        help="per-action hesitation probability for every participant (default: each one's own)")
    parser.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the study (default 0)")
    parser.add_argument("--source", choices=("symbolic", "sim"), default="symbolic",
                        help="symbolic: states from the task model (instant); sim: executed by the simulated YuMi")
    parser.add_argument("--noise", type=float, default=1.0, metavar="X",
                        help="multiplies every participant's motion noise in simulation (0: clean motions; default 1)")
    parser.add_argument("--record", type=Path, default=None, metavar="DIR",
                        help="with --source sim: write one Rerun recording <id>.rrd per demonstration into DIR")
    parser.add_argument("--minari", default=None, metavar="NAME",
                        help="also export a Minari dataset NAME ([namespace/]name-vN): symbolic at the task level, "
                             "sim at the control level (teabot.envs.minari_export)")
    parser.add_argument("--lerobot", type=Path, default=None, metavar="DIR",
                        help="with --source sim: also write a LeRobot dataset into DIR (control ticks at 50 Hz, the "
                             "mistakes labelled per episode; needs the lerobot extra, teabot.envs.lerobot_export)")
    parser.add_argument("--lerobot-camera", default=None, metavar="CAMERA",
                        help="with --lerobot: also record that scene camera at every tick as a video stream "
                             "(front, overview, top or left)")
    parser.add_argument("--force", action="store_true",
                        help="with --minari or --lerobot: replace an existing dataset of that name or folder")
    parser.set_defaults(func=run)


def parse_adversarial(text: str) -> int | float:
    """``"6"`` is a count, ``"0.25"`` (anything with a decimal point or exponent) a fraction."""
    try:
        return int(text)
    except ValueError:
        pass
    try:
        value = float(text)
    except ValueError:
        raise UsageError(f"--adversarial must be a count or a fraction, got {text!r}") from None
    if not math.isfinite(value):
        raise UsageError(f"--adversarial must be finite, got {text!r}")
    return value


def validate_out(out: Path) -> Path:
    from teabot.run.output import check_names, check_writable_file

    with bad_input():
        check_names(out)  # first: a stat of a name too long fails
        if out.is_dir():
            raise UsageError(f"--out {out} is a folder; give a file name such as {out / 'demos.jsonl'}")
        return check_writable_file(out)


def run(args: argparse.Namespace) -> int:
    if args.check is not None:
        if args.minari is not None or args.lerobot is not None or args.force:
            raise UsageError("--minari, --lerobot and --force go with --out (a generated study), not --check")
        return check(args.check)
    return generate(args)


def generate(args: argparse.Namespace) -> int:
    from tasks.demo_file import write_demos
    from tasks.study import plan_study, symbolic_demonstration

    out = validate_out(args.out)
    _check_minari(args)  # before any work: an existing dataset is refused, not found out after minutes
    _check_lerobot(args)
    if args.record is not None:
        if args.source != "sim":
            raise UsageError("--record needs --source sim (symbolic demonstrations have no motion to record)")
        from teabot.run.output import check_writable_folder

        with bad_input():
            check_writable_folder(args.record, option="--record")
    started = time.perf_counter()
    with bad_input():  # plan_study raises ValueError on any bad value, before anything is executed or written
        plan = plan_study(
            participants=args.participants, trials=args.trials, adversarial=parse_adversarial(args.adversarial),
            kind=args.kind, spread=args.spread, seed=args.seed, hesitation=args.hesitation,
            missing=args.missing, noise=args.noise,
        )
    episodes = None  # the control ticks of robot demonstrations, for a control-level dataset
    recordings: list[Any] = []  # how each --record file ended (teabot.recording.closing.RecordingStatus)
    lerobot = _lerobot_writer(args)  # written episode by episode, in a hidden folder until complete
    try:
        if args.source == "symbolic":
            demos = [symbolic_demonstration(trial) for trial in plan]
        else:
            demos, episodes, recordings = _simulate(
                plan, args.record, control_level=args.minari is not None or lerobot is not None,
                camera=args.lerobot_camera, on_episode=None if lerobot is None else lerobot.add_episode)
        write_demos(out, demos)
        if args.minari is not None:
            _write_minari(args, demos, episodes)
        if lerobot is not None:
            lerobot.close()
            print(f"wrote LeRobot dataset {lerobot.root} ({lerobot.repo_id}): {lerobot.episodes} episodes, "
                  f"{lerobot.frames} frames at 50 Hz")
    except BaseException:
        if lerobot is not None:
            lerobot.abort()  # nothing half-written is left behind
        raise
    seconds = time.perf_counter() - started
    print(f"wrote {out}: {len(demos)} {args.source} demonstrations in {seconds:.3f} s")
    print("\n".join(summary(demos)))
    # a recording the disk did not take whole keeps its .partial name (teabot.recording.closing)
    incomplete = [status for status in recordings if not status.complete]
    if incomplete:
        why = "; ".join(f"{status.path} ({status.error or 'incomplete'})" for status in incomplete)
        sys.stderr.write(f"teabot demos: I/O error: {len(incomplete)} recordings could not be written whole, "
                         f"kept as {why}\n")
        return EXIT_IO
    return EXIT_OK


def _check_minari(args: argparse.Namespace) -> None:
    if args.force and args.minari is None and args.lerobot is None:
        raise UsageError("--force needs --minari NAME or --lerobot DIR (it replaces an existing dataset)")
    if args.minari is not None:
        from teabot.envs.minari_export import DatasetError, check_dataset_name

        with bad_input(DatasetError):
            check_dataset_name(args.minari, args.force)


def _check_lerobot(args: argparse.Namespace) -> None:
    """Before any work: --lerobot's folder (exists without --force, unwritable), the name the
    library would refuse, the extra not installed, the camera's name."""
    if args.lerobot is None:
        if args.lerobot_camera is not None:
            raise UsageError("--lerobot-camera needs --lerobot DIR")
        return
    if args.source != "sim":
        raise UsageError("--lerobot needs --source sim (a LeRobot dataset holds the robot's control ticks)")
    if args.lerobot_camera is not None:
        from teabot.envs.observe import CAMERAS

        if args.lerobot_camera not in CAMERAS:
            raise UsageError(f"--lerobot-camera: unknown camera {args.lerobot_camera!r}; known: {', '.join(CAMERAS)}")
    from teabot.envs.lerobot_export import LeRobotExportError, check_target

    with bad_input(LeRobotExportError):
        check_target(args.lerobot, args.force)


def _lerobot_writer(args: argparse.Namespace) -> Any:
    """The LeRobot dataset being written (in a hidden folder until it is complete), or None."""
    if args.lerobot is None:
        return None
    from teabot.envs.lerobot_export import LeRobotExportError, LeRobotWriter

    with bad_input(LeRobotExportError):
        return LeRobotWriter(args.lerobot, force=args.force, camera=args.lerobot_camera)


def _write_minari(args: argparse.Namespace, demos: Sequence[Demonstration], episodes: list | None) -> None:
    from teabot.envs.minari_export import export_control, export_symbolic

    if episodes is None:
        dataset = export_symbolic(args.minari, demos, force=args.force)
    else:
        dataset = export_control(args.minari, episodes, force=args.force)
    print(f"wrote Minari dataset {args.minari}: {dataset.total_episodes} episodes, {dataset.total_steps} steps")


def _simulate(plan: Sequence, record_dir: Path | None, control_level: bool = False, camera: str | None = None,
              on_episode: Any = None) -> tuple[list[Demonstration], list | None, list[Any]]:
    """The demonstrations, their control-level episodes (``control_level``; ``on_episode`` told
    of each as it is performed, with ``camera``'s frames) and how each recording ended."""
    from teabot.run.sim_demonstrations import failed_actions, simulate_study

    if record_dir is not None:
        record_dir.mkdir(parents=True, exist_ok=True)

    def progress(demo: Demonstration) -> None:
        print(f"  {demo.id}: {_order(demo)} -> {list(demo.final_state)} ({demo.label})", flush=True)

    episodes = None
    recordings: list[Any] = []
    if control_level:  # every control tick recorded for the Minari dataset
        from teabot.envs.minari_export import simulate_recorded

        demos, episodes = simulate_recorded(plan, record_dir=record_dir, on_done=progress, on_recorded=recordings.append,
                                            camera=camera, on_episode=on_episode)
    else:
        demos = simulate_study(plan, record_dir=record_dir, on_done=progress, on_recorded=recordings.append)
    for demo_id, action, reason in failed_actions(demos):
        print(f"  {demo_id}: {action} failed ({reason}); recorded as the physics left it")
    return demos, episodes, recordings


def check(path: Path) -> int:
    from tasks.demo_file import DemoFileError, read_demos

    if not path.is_file():
        raise UsageError(f"{path}: no such file")
    with bad_input(DemoFileError):  # the file is the user's input: one line, exit 2
        demos = read_demos(path)
    print(f"{path}: valid teabot-demo/1")
    print("\n".join(summary(demos)))
    return EXIT_OK


def summary(demos: Sequence[Demonstration]) -> list[str]:
    """Per participant: counts by label, hesitation rate, orders (most frequent first), what went wrong."""
    sources = ", ".join(f"{n} {s}" for s, n in sorted(Counter(d.source for d in demos).items()))
    labels = Counter(d.label for d in demos)
    lines = [
        f"{len(demos)} demonstrations ({sources}); {labels['correct']} correct, "
        f"{labels['adversarial']} adversarial, {labels[None]} unlabelled"
    ]
    by_participant: dict[str, list[Demonstration]] = {}
    for demo in demos:
        by_participant.setdefault(demo.participant, []).append(demo)
    for participant, own in by_participant.items():
        own_labels = Counter(d.label for d in own)
        pauses = sum(d.actions.count("do_nothing") for d in own)
        actions = sum(len(d.steps) for d in own) - pauses
        lines.append(
            f"{shown(participant)}: {len(own)} demonstrations, {own_labels['correct']} correct, "
            f"{own_labels['adversarial']} adversarial, {own_labels[None]} unlabelled; "
            f"hesitations {pauses} before {actions} actions ({100 * pauses / max(actions, 1):.1f} % per action)"
        )
        orders = Counter(_order(d) for d in own).most_common()
        lines.append("  orders: " + ", ".join(f"{order} x{n}" for order, n in orders))
        wrong = [f"{shown(d.id)} ({_what_is_wrong(d)})" for d in own if d.label == "adversarial"]
        if wrong:
            lines.append("  adversarial: " + ", ".join(wrong))
    return lines


def _order(demo: Demonstration) -> str:
    """The demonstration's actions without hesitations, one letter each (see :data:`ACTION_LETTER`)."""
    return "".join(ACTION_LETTER[a] for a in demo.actions if a != "do_nothing")


def _what_is_wrong(demo: Demonstration) -> str:
    """Why the correctness predicate fails, read from the demonstration itself."""
    problems = [
        f"no {a.removeprefix('add_')}" for a in INGREDIENT_ACTIONS if demo.final_state[ACTION_BIT[a]] == 0
    ]
    if not water_was_hot(demo.states, demo.actions):
        problems.append("cold water")
    if demo.final_state[BIT_INDEX["stirred"]] == 0:
        problems.append("not stirred last")
    return ", ".join(problems) or "correct"
