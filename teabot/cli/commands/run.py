"""``teabot run``: learn to make tea from untrustworthy demonstrations, then make it.

The main job, end to end: generate a study of demonstrations (some adversarial), fit a
learner, show the weight it gives each demonstration and which ones it distrusts (and,
from the labels, whether it was right), plan from the empty cup, and make the tea on the
simulated YuMi **closed-loop** — after every primitive the state is read off the physics
and the policy picks the next action, so a failed or partial action is retried or
replanned (bounded). Writes ``DIR/report.json`` and the Rerun recording
``DIR/episode.rrd``; exits 0 only when the tea was made with hot water.
"""

from __future__ import annotations

import argparse
import os
import time
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterator

from tasks import KINDS, SOURCES, SPREADS
from teabot.cli import EXIT_FAILED, EXIT_OK, UsageError
from teabot.cli.output import check_writable_folder, write_json_atomically

LEARNERS = ("rmaxent", "maxent", "bc")  # teabot.run.learning.LEARNERS; not imported, so --help stays instant
FLAG_BELOW = 0.5  # a demonstration whose weight is below this is reported as distrusted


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
    parser.add_argument("--learner", choices=LEARNERS, default="rmaxent", help="the learner (default rmaxent)")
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
    parser.add_argument("--out", type=Path, default=Path("runs/latest"), help="folder for report.json and episode.rrd")
    parser.add_argument("--no-record", action="store_true", help="do not write the Rerun recording")
    parser.set_defaults(func=run)


@dataclass(frozen=True)
class RunConfig:
    """The validated arguments of one run."""

    seed: int
    participants: int
    trials: int
    adversarial: int
    kind: str
    spread: str
    learner: str
    trusted: int | str
    source: str
    max_attempts: int
    out: Path
    record: bool


def validate(args: argparse.Namespace) -> RunConfig:
    """Check every argument before any work is done; raise ``UsageError`` naming the bad one."""
    if args.seed < 0:
        raise UsageError(f"--seed must be >= 0, got {args.seed}")
    for name in ("participants", "trials", "max_attempts"):
        if getattr(args, name) < 1:
            raise UsageError(f"--{name.replace('_', '-')} must be >= 1, got {getattr(args, name)}")
    n_demos = args.participants * args.trials
    adversarial = round(n_demos / 3) if args.adversarial is None else args.adversarial
    if not 0 <= adversarial <= n_demos:
        raise UsageError(f"--adversarial {adversarial}: the study has {n_demos} demonstrations, K must be in 0..{n_demos}")
    return RunConfig(
        seed=args.seed,
        participants=args.participants,
        trials=args.trials,
        adversarial=adversarial,
        kind=args.kind,
        spread=args.spread,
        learner=args.learner,
        trusted=parse_trusted(args.trusted, n_demos, adversarial, args.learner),
        source=args.source,
        max_attempts=args.max_attempts,
        out=check_writable_folder(args.out),
        record=not args.no_record,
    )


def parse_trusted(text: str | None, n_demos: int, adversarial: int, learner: str) -> int | str:
    """``--trusted``: an integer 1..D, ``auto``, or by default the number of correct demonstrations."""
    if text is None:
        return max(n_demos - adversarial, 1)
    if learner != "rmaxent":
        raise UsageError(f"--trusted is R-MaxEnt's; the {learner} learner trusts every demonstration")
    if text == "auto":
        return "auto"
    try:
        trusted = int(text)
    except ValueError:
        raise UsageError(f"--trusted must be an integer or 'auto', got {text!r}") from None
    if not 1 <= trusted <= n_demos:
        raise UsageError(f"--trusted {trusted}: must be in 1..{n_demos} (the number of demonstrations)")
    return trusted


class Stopwatch:
    """Wall-clock seconds per named stage."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}

    @contextmanager
    def stage(self, name: str) -> Iterator[None]:
        started = time.perf_counter()
        try:
            yield
        finally:
            self.seconds[name] = self.seconds.get(name, 0.0) + time.perf_counter() - started


def generate_demonstrations(config: RunConfig) -> list[Any]:
    """The study: symbolic (the transition model) or performed by the simulated YuMi."""
    from tasks import generate_study, plan_study

    study = dict(
        participants=config.participants, trials=config.trials, adversarial=config.adversarial,
        kind=config.kind, spread=config.spread, seed=config.seed,
    )
    if config.source == "symbolic":
        return generate_study(**study)
    from teabot.run.sim_demonstrations import simulate_study

    def progress(demo: Any) -> None:
        print(f"    {demo.id}: {' '.join(demo.actions)} -> {list(demo.final_state)} ({demo.label})", flush=True)

    return simulate_study(plan_study(**study), on_done=progress)


def detection_summary(flagged: set[str], adversarial: set[str]) -> str:
    """How the distrusted set compares with the labels (which the learner never saw)."""
    caught, wrongly, missed = flagged & adversarial, flagged - adversarial, adversarial - flagged
    verdict = "exactly the adversarial ones" if flagged == adversarial else "not exactly the adversarial ones"
    return (
        f"distrusts {len(flagged)} (weight < {FLAG_BELOW}): {verdict} — caught {len(caught)}/{len(adversarial)} "
        f"adversarial, {len(wrongly)} correct ones distrusted"
        + (f"; missed: {', '.join(sorted(missed))}" if missed else "")
        + (f"; wrongly distrusted: {', '.join(sorted(wrongly))}" if wrongly else "")
    )


def print_weights(demos: list[Any], weights: list[float]) -> None:
    """One line per participant; ``*`` marks a demonstration labelled adversarial."""
    by_participant: dict[str, list[str]] = {}
    for demo, weight in zip(demos, weights):
        mark = "*" if demo.label == "adversarial" else " "
        by_participant.setdefault(demo.participant, []).append(f"{weight:4.2f}{mark}")
    for participant, cells in by_participant.items():
        print(f"    {participant:<4} {' '.join(cells)}".rstrip())
    print("    (* labelled adversarial; the learner never sees labels)")


@dataclass(frozen=True)
class Learned:
    """What the fitted learner says: its weights, whom it distrusts, its plan and policy."""

    learner: Any
    weights: dict[str, float]
    flagged: list[str]
    plan: list[str]
    plan_makes_tea: bool

    def policy(self, state: tuple[int, ...]) -> str:
        """The most likely action in ``state`` (ties: the lowest index, as the planner breaks them)."""
        import numpy as np

        from tasks import ACTIONS

        return ACTIONS[int(self.learner.predict(np.asarray([state], dtype=float))[0])]


def learn(config: RunConfig, demos: list[Any], clock: Stopwatch) -> Learned:
    """Fit the learner (stage ``fit``), show the weights, and plan from the empty cup (``plan``)."""
    from tasks import EMPTY_CUP
    from teabot.run.learning import fit_learner, make_learner, plan_makes_tea, plan_tea

    with clock.stage("fit"):
        learner = fit_learner(make_learner(config.learner, n_trusted=config.trusted, seed=config.seed), demos)
    weights = {demo.id: float(w) for demo, w in zip(demos, learner.weights_)}
    flagged = [demo_id for demo_id, w in weights.items() if w < FLAG_BELOW]
    print(f"[2/4] fitted {config.learner} in {clock.seconds['fit']:.2f} s; weight of each demonstration:")
    print_weights(demos, list(weights.values()))
    print(f"    {detection_summary(set(flagged), {d.id for d in demos if d.label == 'adversarial'})}")
    with clock.stage("plan"):
        plan = plan_tea(learner)
    makes_tea = plan_makes_tea(plan)
    verdict = "makes tea in the symbolic model" if makes_tea else "does NOT make tea in the symbolic model"
    print(f"[3/4] plan from {list(EMPTY_CUP)}: {' -> '.join(plan) or '(nothing)'} ({verdict})")
    return Learned(learner, weights, flagged, plan, makes_tea)


def show_step(step: Any) -> None:
    """A line of progress per executed primitive."""
    outcome = step.outcome
    verdict = "ok" if outcome.ok else f"FAILED ({outcome.reason})"
    name = step.action + (f" (attempt {step.attempt})" if step.attempt > 1 else "")
    print(f"    {name:<24} {verdict:<24} {list(outcome.state_after)}  {outcome.sim_time:6.2f} s simulated", flush=True)


def execute(config: RunConfig, learned: Learned, demos: list[Any], clock: Stopwatch) -> tuple[Any, Any]:
    """Make the tea closed-loop on a fresh scene, recorded unless ``--no-record``.

    Stage ``execute`` is the closed loop less the recorder's own time, which is stage ``record``.
    Returns the :class:`teabot.run.closed_loop.ClosedLoopEpisode` and the recorder (or ``None``).
    """
    from teabot.run.closed_loop import ClosedLoopExecutor
    from teabot.world.env import TeaEnv

    config.out.mkdir(parents=True, exist_ok=True)
    print(f"[4/4] making tea on the simulated YuMi, closed loop (scene seed {config.seed}):", flush=True)
    with clock.stage("execute"):
        env = TeaEnv(seed=config.seed)
        recorder = open_recorder(config, env)
        with recorder if recorder is not None else nullcontext():
            if recorder is not None:
                labels = [d.label for d in demos]
                recorder.log_weights(list(learned.weights), list(learned.weights.values()), learned.flagged, labels)
            executor = ClosedLoopExecutor(learned.policy, max_attempts=config.max_attempts)
            episode = executor.run(env, listener=recorder, on_step=show_step)
            if recorder is not None:
                recorder.note(
                    f"{'TEA MADE' if episode.success else 'NO TEA'}: {episode.stop_reason}",
                    level="INFO" if episode.success else "WARN",
                )
    clock.seconds["record"] = recorder.wall_seconds if recorder is not None else 0.0
    clock.seconds["execute"] -= clock.seconds["record"]
    return episode, recorder


def build_report(
    config: RunConfig, demos: list[Any], learned: Learned, episode: Any, recorder: Any, clock: Stopwatch
) -> dict[str, Any]:
    """``report.json``: the outcome, what was executed, what the learner concluded, the timings."""
    return {
        "success": episode.success,
        "stop_reason": episode.stop_reason,
        "final_state": list(episode.final_state),
        "water_temperature": episode.water_temperature,
        "plan": learned.plan,
        "plan_makes_tea": learned.plan_makes_tea,
        "executed": [step.to_dict() for step in episode.steps],
        "weights": learned.weights,
        "flagged": learned.flagged,
        "adversarial_ids": [d.id for d in demos if d.label == "adversarial"],
        "learner": config.learner,
        "trusted": config.trusted,
        "seed": config.seed,
        "study": {
            "participants": config.participants, "trials": config.trials, "adversarial": config.adversarial,
            "kind": config.kind, "spread": config.spread, "source": config.source,
        },
        "recording": str(recorder.path) if recorder is not None else None,
        "timings": {name: round(seconds, 4) for name, seconds in clock.seconds.items()},
    }


def make_tea(config: RunConfig) -> int:
    """Generate, fit, plan, execute closed-loop, report; the exit code says whether tea was made."""
    clock = Stopwatch()
    learner_text = config.learner + (f" (M = {config.trusted})" if config.learner == "rmaxent" else "")
    print(
        f"teabot run: seed {config.seed}, {config.participants} participants x {config.trials} trials, "
        f"{config.adversarial} adversarial ({config.kind}, {config.spread}), learner {learner_text}"
    )
    with clock.stage("generate"):
        demos = generate_demonstrations(config)
    print(f"[1/4] {len(demos)} {config.source} demonstrations in {clock.seconds['generate']:.2f} s")
    learned = learn(config, demos, clock)
    episode, recorder = execute(config, learned, demos, clock)
    write_json_atomically(config.out / "report.json", build_report(config, demos, learned, episode, recorder, clock))
    print_summary(episode, clock.seconds, config, recorder)
    return EXIT_OK if episode.success else EXIT_FAILED


def open_recorder(config: RunConfig, env: Any) -> Any:
    """The Rerun recorder of the episode, unless ``--no-record``."""
    if not config.record:
        return None
    started = time.perf_counter()
    from teabot.recording import Recorder  # imports rerun-sdk: ≈0.25 s in a fresh process

    imported = time.perf_counter() - started
    recorder = Recorder(config.out / "episode.rrd", env)
    recorder.wall_seconds += imported  # stage "record" holds the import too, not "execute"
    return recorder


def print_summary(episode: Any, seconds: dict[str, float], config: RunConfig, recorder: Any) -> None:
    simulated = sum(step.outcome.sim_time for step in episode.steps)
    temperature = "no water" if episode.water_temperature is None else f"water {episode.water_temperature:.1f} °C"
    headline = "TEA MADE" if episode.success else f"NO TEA ({episode.stop_reason})"
    print(
        f"{headline}: final state {list(episode.final_state)}, {temperature}; "
        f"{len(episode.steps)} actions ({episode.retries} retries), {simulated:.1f} s simulated"
    )
    print("    wall time: " + ", ".join(f"{name} {value:.2f} s" for name, value in seconds.items()))
    print(f"    report: {config.out / 'report.json'}")
    if recorder is not None:
        print(f"    recording: {recorder.path} — open it with: rerun {recorder.path}")


def run(args: argparse.Namespace) -> int:
    config = validate(args)
    os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering for the recorder's camera
    return make_tea(config)
