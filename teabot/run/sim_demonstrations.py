"""The ``sim`` source of demonstrations: each scripted trial performed by the simulated YuMi.

A trial of :func:`tasks.plan_study` is executed action by action with
``env.execute(action, noise=trial.noise)`` on a fresh :class:`teabot.TeaEnv` seeded with
``trial.seed`` (its layout and its motion noise). The state recorded before each action,
and the final one, are read from the physics with ``env.state()``, never from what the
script meant: when a primitive fails, its bit stays 0 in the demonstration, and the
demonstration's label is what the correctness predicate says of what really happened
(the script's intention is kept as ``meta["planned_label"]``, each primitive's outcome
as ``meta["outcomes"]``).
"""

from __future__ import annotations

from contextlib import nullcontext
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Iterable, Sequence

from tasks.demonstration import Demonstration, Step
from tasks.study import Trial
from tasks.task import is_correct
from teabot.run.execution import ActionListener, ExecutingEnv, execute_action

if TYPE_CHECKING:
    from teabot.recording.closing import RecordingStatus


def record_demonstration(env: ExecutingEnv, trial: Trial, recorder: ActionListener | None = None) -> Demonstration:
    """Perform ``trial`` in ``env`` and return what the physics recorded.

    ``recorder`` (a :class:`teabot.recording.Recorder` on ``env``, optional) is told
    when each action starts and how it ended, for its action log.
    """
    steps: list[Step] = []
    outcomes: list[dict[str, Any]] = []
    for action in trial.actions:
        steps.append(Step(env.state(), action))
        outcome = execute_action(env, action, trial.noise, recorder)
        outcomes.append({"action": action, "ok": bool(outcome.ok), "reason": outcome.reason,
                         "sim_time": round(float(outcome.sim_time), 4)})
    final_state = env.state()
    states = [s.state for s in steps]
    correct = is_correct(states, trial.actions, final_state)
    temperature = env.water_temperature()
    meta = {
        **trial.meta,
        "planned_label": trial.label,
        "outcomes": outcomes,
        "water_temperature": None if temperature is None else round(float(temperature), 2),
    }
    return Demonstration(
        id=trial.id,
        participant=trial.participant,
        label="correct" if correct else "adversarial",
        source="sim",
        steps=tuple(steps),
        final_state=final_state,
        meta=meta,
    )


def simulate_study(
    plan: Sequence[Trial],
    record_dir: Path | None = None,
    make_env: Callable[[int], ExecutingEnv] | None = None,
    on_done: Callable[[Demonstration], None] | None = None,
    on_recorded: Callable[[RecordingStatus], None] | None = None,
) -> list[Demonstration]:
    """Execute every trial of ``plan`` on its own fresh environment.

    ``record_dir``: write ``<id>.rrd`` there for each demonstration (Rerun).
    ``make_env(seed)``: the environment factory (default ``teabot.TeaEnv(seed=seed)``).
    ``on_done``: called with each finished demonstration (progress reporting).
    ``on_recorded``: called with how each recording ended (whole, or ``.partial`` and why).
    """
    if make_env is None:
        from teabot.world.env import TeaEnv

        make_env = lambda seed: TeaEnv(seed=seed)  # noqa: E731 - a factory by its seed
    demos = []
    for trial in plan:
        env = make_env(trial.seed)
        with _recorder(record_dir, trial.id, env) as recorder:
            demo = record_demonstration(env, trial, recorder)
        if recorder is not None and on_recorded is not None:
            on_recorded(recorder.status())
        demos.append(demo)
        if on_done is not None:
            on_done(demo)
    return demos


def _recorder(record_dir: Path | None, demo_id: str, env: ExecutingEnv) -> Any:
    if record_dir is None:
        return nullcontext(None)
    from teabot.recording import Recorder

    return Recorder(record_dir / f"{demo_id}.rrd", env, name=f"demonstration {demo_id}", learner=False,
                    properties={"command": "sim demonstration", "demonstration": demo_id})


def failed_actions(demos: Iterable[Demonstration]) -> list[tuple[str, str, str]]:
    """``(demonstration id, action, reason)`` of every primitive that failed in sim demonstrations."""
    return [
        (demo.id, o["action"], o["reason"])
        for demo in demos
        for o in demo.meta.get("outcomes", [])
        if not o["ok"]
    ]
