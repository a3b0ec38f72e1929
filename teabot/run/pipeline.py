"""``teabot run`` as a function: learn to make tea from untrustworthy demonstrations, then make it.

The main job, end to end (:func:`run_tea`): generate a study of demonstrations (some
adversarial), fit a learner, show the weight it gives each demonstration and which ones it
distrusts (and, from the labels, whether it was right), plan from the empty cup, and make
the tea on the simulated YuMi **closed-loop** — after every primitive the state is read off
the physics and the policy picks the next action, so a failed or partial action is retried
or replanned (bounded). With an ``out`` folder it writes ``out/report.json`` and, unless
``record`` is off, the Rerun recording ``out/episode.rrd``.

    from teabot.run.pipeline import RunConfig, run_tea
    result = run_tea(RunConfig(seed=1, adversarial=6, record=False))
    result.success, result.report["executed"]
"""

from __future__ import annotations

import functools
import time
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Iterator

from teabot.run.config import ConfigError, RunConfig  # noqa: F401 - re-exported: run_tea's API names them here
from teabot.run.interrupts import interrupt_within, interruption

if TYPE_CHECKING:
    from teabot.recording.recordable import RecordableEnv
    from teabot.recording.recorder import Recorder

Echo = Callable[[str], None]  # where the progress lines go (``print`` by default, ``None``: nowhere)
_print = functools.partial(print, flush=True)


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

        from teabot.run.learning import greedy

        return ACTIONS[int(greedy(self.learner).predict(np.asarray([state], dtype=float))[0])]

    def probabilities(self, state: tuple[int, ...]) -> Any:
        """π(a | ``state``) over the seven actions (``tasks.ACTIONS`` order): the learner's ``predict_proba``."""
        import numpy as np

        return np.asarray(self.learner.predict_proba(np.asarray([state], dtype=float))[0], dtype=float)


@dataclass
class RunResult:
    """What :func:`run_tea` did: the demonstrations, what was learned, the episode, the report."""

    config: RunConfig
    demos: list[Any]
    learned: Learned
    episode: Any  # teabot.run.closed_loop.ClosedLoopEpisode
    report: dict[str, Any]
    seconds: dict[str, float] = field(default_factory=dict)
    recording_status: Any = None  # teabot.recording.closing.RecordingStatus: whole, or .partial and why

    @property
    def recording(self) -> Path | None:
        """The file that holds the recording: ``episode.rrd``, or ``episode.rrd.partial`` when it is not whole."""
        return None if self.recording_status is None else Path(self.recording_status.path)

    @property
    def success(self) -> bool:
        """The tea was made, with hot water."""
        return bool(self.episode.success)


def run_tea(config: RunConfig, echo: Echo | None = _print) -> RunResult:
    """Generate, fit, plan, execute closed-loop and report (see the module docstring).

    ``echo`` gets the progress lines (``None``: silent). Returns a :class:`RunResult`; its
    ``report`` is what ``report.json`` holds.
    """
    say: Echo = echo if echo is not None else (lambda line: None)
    clock = Stopwatch()
    learner_text = config.learner + (f" (M = {config.trusted})" if config.learner == "rmaxent" else "")
    say(
        f"teabot run: seed {config.seed}, {config.participants} participants x {config.trials} trials, "
        f"{config.adversarial} adversarial ({config.kind}, {config.spread}), learner {learner_text}"
    )
    progress = PartialRun()
    try:
        with clock.stage("generate"):
            demos = progress.demos = generate_demonstrations(config, say)
        say(f"[1/4] {len(demos)} {config.source} demonstrations in {clock.seconds['generate']:.2f} s")
        learned = progress.learned = learn(config, demos, clock, say)
        episode, recorder = execute_closed_loop(config, learned, demos, clock, say, progress)
    except BaseException as exc:
        interrupt = interrupt_within(exc)  # Ctrl-C or SIGTERM, also inside an import (``import mujoco``)
        if interrupt is not None:  # what was done is reported, marked so
            write_interrupted_report(config, progress, clock, interruption(interrupt), say)
        else:  # a bug: no room kept for a report that will not be written
            progress.release()
        raise
    from teabot.run.output import with_versions, write_report

    report = with_versions(build_report(config, demos, learned, episode, recorder, clock))  # as report.json holds it
    progress.release()
    if config.out is not None:
        write_report(config.out, report)
    summarise(episode, clock.seconds, config, recorder, say)
    return RunResult(config, demos, learned, episode, report, clock.seconds,
                     recorder.status() if recorder is not None else None)


def generate_demonstrations(config: RunConfig, say: Echo) -> list[Any]:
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
        say(f"    {demo.id}: {' '.join(demo.actions)} -> {list(demo.final_state)} ({demo.label})")

    return simulate_study(plan_study(**study), on_done=progress)


def detection_summary(flagged: set[str], adversarial: set[str]) -> str:
    """How the distrusted set compares with the labels (which the learner never saw)."""
    from teabot.run.learning import TRUST_THRESHOLD

    caught, wrongly, missed = flagged & adversarial, flagged - adversarial, adversarial - flagged
    verdict = "exactly the adversarial ones" if flagged == adversarial else "not exactly the adversarial ones"
    return (
        f"distrusts {len(flagged)} (weight < {TRUST_THRESHOLD}): {verdict} — caught {len(caught)}/{len(adversarial)} "
        f"adversarial, {len(wrongly)} correct ones distrusted"
        + (f"; missed: {', '.join(sorted(missed))}" if missed else "")
        + (f"; wrongly distrusted: {', '.join(sorted(wrongly))}" if wrongly else "")
    )


def weight_lines(demos: list[Any], weights: list[float]) -> list[str]:
    """One line per participant; ``*`` marks a demonstration labelled adversarial."""
    by_participant: dict[str, list[str]] = {}
    for demo, weight in zip(demos, weights):
        mark = "*" if demo.label == "adversarial" else " "
        by_participant.setdefault(demo.participant, []).append(f"{weight:4.2f}{mark}")
    lines = [f"    {participant:<4} {' '.join(cells)}".rstrip() for participant, cells in by_participant.items()]
    return [*lines, "    (* labelled adversarial; the learner never sees labels)"]


def learn(config: RunConfig, demos: list[Any], clock: Stopwatch, say: Echo) -> Learned:
    """Fit the learner (stage ``fit``), show the weights, and plan from the empty cup (``plan``)."""
    from tasks import EMPTY_CUP
    from teabot.run.learning import distrusted, fit_learner, make_learner, plan_makes_tea, plan_tea

    with clock.stage("fit"):
        learner = fit_learner(make_learner(config.learner, n_trusted=config.trusted, seed=config.seed), demos)
    weights = {demo.id: float(w) for demo, w in zip(demos, learner.weights_)}
    flagged = distrusted(weights)
    say(f"[2/4] fitted {config.learner} in {clock.seconds['fit']:.2f} s; weight of each demonstration:")
    for line in weight_lines(demos, list(weights.values())):
        say(line)
    say(f"    {detection_summary(set(flagged), {d.id for d in demos if d.label == 'adversarial'})}")
    with clock.stage("plan"):
        plan = plan_tea(learner)
    makes_tea = plan_makes_tea(plan)
    verdict = "makes tea in the symbolic model" if makes_tea else "does NOT make tea in the symbolic model"
    say(f"[3/4] plan from {list(EMPTY_CUP)}: {' -> '.join(plan) or '(nothing)'} ({verdict})")
    return Learned(learner, weights, flagged, plan, makes_tea)


def step_line(step: Any) -> str:
    """A line of progress per executed primitive."""
    outcome = step.outcome
    verdict = "ok" if outcome.ok else f"FAILED ({outcome.reason})"
    name = step.action + (f" (attempt {step.attempt})" if step.attempt > 1 else "")
    return f"    {name:<24} {verdict:<24} {list(outcome.state_after)}  {outcome.sim_time:6.2f} s simulated"


def execute_closed_loop(
    config: RunConfig, learned: Learned, demos: list[Any], clock: Stopwatch, say: Echo, progress: PartialRun | None = None
) -> tuple[Any, Any]:
    """Make the tea closed-loop on a fresh scene, recorded when ``config.record`` and ``config.out``.

    Stage ``execute`` is the closed loop less the recorder's own time, which is stage ``record``.
    Returns the :class:`teabot.run.closed_loop.ClosedLoopEpisode` and the recorder (or ``None``);
    ``progress`` follows the steps and the recorder as they come (for a report if interrupted).
    """
    progress = progress if progress is not None else PartialRun()

    def on_step(step: Any) -> None:
        progress.steps.append(step)
        say(step_line(step))

    from teabot.run.closed_loop import ClosedLoopExecutor
    from teabot.world.env import TeaEnv

    if config.out is not None:
        from teabot.run.output import SpaceReserve, clear_previous_run

        config.out.mkdir(parents=True, exist_ok=True)
        clear_previous_run(config.out)
        progress.cleared = True
        if config.record:
            progress.reserve = SpaceReserve(config.out)  # room for the report, should the recording fill the disk
    say(f"[4/4] making tea on the simulated YuMi, closed loop (scene seed {config.seed}):")
    with clock.stage("execute"):
        env = TeaEnv(seed=config.seed)
        recorder = progress.recorder = open_recorder(config, env)
        with recorder if recorder is not None else nullcontext():
            policy = learned.policy if recorder is None else log_learned(recorder, learned, demos)
            executor = ClosedLoopExecutor(policy, max_attempts=config.max_attempts)
            episode = executor.run(env, listener=recorder, on_step=on_step)
            if recorder is not None:
                recorder.note(
                    f"{'TEA MADE' if episode.success else 'NO TEA'}: {episode.stop_reason}",
                    level="INFO" if episode.success else "WARN",
                )
    clock.seconds["record"] = recorder.wall_seconds if recorder is not None else 0.0
    clock.seconds["execute"] -= clock.seconds["record"]
    return episode, recorder


def open_recorder(config: RunConfig, env: RecordableEnv) -> Recorder | None:
    """The Rerun recorder of the episode, when ``config.record`` and there is an ``out`` folder."""
    if not config.record or config.out is None:
        return None
    started = time.perf_counter()
    from teabot.recording import Recorder  # not rerun-sdk: the writer process imports that

    imported = time.perf_counter() - started
    recorder = Recorder(config.out / "episode.rrd", env, name=f"run seed {config.seed} {config.learner}",
                        properties=recording_properties(config))
    recorder.wall_seconds += imported  # stage "record" holds the import too, not "execute"
    return recorder


def recording_properties(config: RunConfig) -> dict[str, Any]:
    """The run's metadata the recording carries (its ``run`` properties)."""
    return {"command": "teabot run", "seed": config.seed, "learner": config.learner, "M": str(config.trusted),
            "participants": config.participants, "trials": config.trials, "adversarial": config.adversarial,
            "kind": config.kind, "spread": config.spread, "source": config.source}


def log_learned(recorder: Any, learned: Learned, demos: list[Any]) -> Callable[[tuple[int, ...]], str]:
    """Tell the recorder the weights, the demonstrations and the plan; the policy that logs its decisions."""
    from tasks import ACTIONS, EMPTY_CUP
    from teabot.run.learning import TRUST_THRESHOLD, tea_task_graph

    recorder.log_weights(list(learned.weights), list(learned.weights.values()), learned.flagged,
                         [d.label for d in demos], participants=[d.participant for d in demos],
                         actions=[list(d.actions) for d in demos], threshold=TRUST_THRESHOLD)
    recorder.log_plan(learned.plan, learned.plan_makes_tea, EMPTY_CUP)
    graph, broken = tea_task_graph(demos, list(learned.weights.values()))
    recorder.log_task_graph(graph, ACTIONS, broken)
    return recorder.deciding(learned.policy, learned.probabilities)


@dataclass
class PartialRun:
    """What a run has done so far: what a report says when the run is interrupted."""

    demos: list[Any] | None = None
    learned: Learned | None = None
    steps: list[Any] = field(default_factory=list)  # the executed steps (ExecutedStep)
    recorder: Any = None
    cleared: bool = False  # the out folder has been cleared of an earlier run's files
    reserve: Any = None  # teabot.run.output.SpaceReserve: room kept for the report

    def release(self) -> None:
        """Give back the room kept for the report (just before it is written)."""
        if self.reserve is not None:
            self.reserve.release()


def write_interrupted_report(config: RunConfig, progress: PartialRun, clock: Stopwatch, signal_name: str, say: Echo) -> None:
    """``report.json`` of a run stopped by ``signal_name``: ``success`` false, ``interrupted`` the signal,
    whatever was done (the demonstrations' labels, the weights, the executed steps) and the partial
    recording. The recorder has already closed (its ``with`` block ended) with the file kept as ``.partial``."""
    if config.out is None:
        return
    from teabot.run.closed_loop import ClosedLoopEpisode
    from teabot.run.output import clear_previous_run, write_report

    if progress.recorder is not None and not progress.recorder.closed:  # stopped before its ``with`` began
        progress.recorder.close(complete=False)
    progress.release()
    if not progress.cleared:  # stopped before the episode began: no earlier run's files beside this report
        config.out.mkdir(parents=True, exist_ok=True)
        clear_previous_run(config.out)
    stop_reason = f"interrupted by {signal_name}"
    steps = progress.steps
    final = tuple(steps[-1].outcome.state_after) if steps else ()
    episode = ClosedLoopEpisode(steps=list(steps), final_state=final, success=False, stop_reason=stop_reason)
    if progress.demos is not None and progress.learned is not None:
        report = build_report(config, progress.demos, progress.learned, episode, progress.recorder, clock, signal_name)
    else:
        report = report_of_a_start(config.seed, config.learner, signal_name, clock.seconds)
    partial = config.out / "episode.rrd.partial"
    if report.get("recording") is None and progress.cleared and partial.exists():  # stopped while the recorder opened
        from teabot.recording.closing import RecordingStatus

        report["recording"] = RecordingStatus(partial, complete=False, interrupted=signal_name).to_dict()
    report["interrupted"] = signal_name
    write_report(config.out, report)
    say(f"INTERRUPTED ({signal_name}) after {len(steps)} actions; report: {config.out / 'report.json'}")


def report_of_a_start(seed: int, learner: str, signal_name: str, seconds: dict[str, float] | None = None) -> dict[str, Any]:
    """The report of a run stopped by ``signal_name`` before it had demonstrations and a learner."""
    return {"success": False, "stop_reason": f"interrupted by {signal_name}", "executed": [], "seed": seed,
            "learner": learner, "recording": None,
            "timings": {name: round(value, 4) for name, value in (seconds or {}).items()},
            "interrupted": signal_name}


def write_report_of_a_start(out: Path, seed: int, learner: str, signal_name: str) -> None:
    """``out/report.json`` of a run stopped while it loaded (its arguments checked, nothing done yet):
    an earlier run's files in ``out`` are cleared first, as a run that starts clears them."""
    from teabot.run.output import clear_previous_run, write_report

    out.mkdir(parents=True, exist_ok=True)
    clear_previous_run(out)
    write_report(out, report_of_a_start(seed, learner, signal_name))


def build_report(
    config: RunConfig, demos: list[Any], learned: Learned, episode: Any, recorder: Any, clock: Stopwatch,
    interrupted: str | None = None,
) -> dict[str, Any]:
    """``report.json``: the outcome, what was executed, what the learner concluded, the timings, and
    the recording: its file, whether it is whole and if not why (``interrupted``: by which signal)."""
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
        "recording": recorder.status(interrupted).to_dict() if recorder is not None else None,
        "timings": {name: round(seconds, 4) for name, seconds in clock.seconds.items()},
    }


def summarise(episode: Any, seconds: dict[str, float], config: RunConfig, recorder: Any, say: Echo) -> None:
    simulated = sum(step.outcome.sim_time for step in episode.steps)
    temperature = "no water" if episode.water_temperature is None else f"water {episode.water_temperature:.1f} °C"
    headline = "TEA MADE" if episode.success else f"NO TEA ({episode.stop_reason})"
    say(
        f"{headline}: final state {list(episode.final_state)}, {temperature}; "
        f"{len(episode.steps)} actions ({episode.retries} retries), {simulated:.1f} s simulated"
    )
    say("    wall time: " + ", ".join(f"{name} {value:.2f} s" for name, value in seconds.items()))
    if config.out is not None:
        say(f"    report: {config.out / 'report.json'}")
    if recorder is not None and recorder.complete:
        say(f"    recording: {recorder.path} — open it with: rerun {recorder.path}")
    elif recorder is not None:
        say(f"    recording NOT complete ({recorder.error}): what there is of it is {recorder.written}")
