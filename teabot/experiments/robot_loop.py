"""The robot in a study's loop (``--source sim``): demonstrations performed by the simulated YuMi,
each learner's plan executed closed-loop on it, both cached on disk by content.

**Demonstrations.** Every trial the sweep plans (:func:`tasks.plan_study`) is performed once by
the robot (:func:`teabot.run.sim_demonstrations.record_demonstration` on a fresh
``TeaEnv(seed=trial.seed)``: layout and motion noise) and kept in
``CACHE/demos/<hash>.jsonl``, where the hash is that of the trial itself (its actions, id,
simulator seed, noise and meta) and of :func:`code_version`. Across k a trial is either its
correct script or an adversarial twin, so a sweep over k performs each of those once per
seed; a rerun, a resumed or a larger sweep performs only what is new. The label is what the
physics did (a primitive that fails turns a correct trial into a wrong one).

**Episodes.** A learner's policy is a table over the 64 states; the closed loop
(:class:`teabot.run.closed_loop.ClosedLoopExecutor`, noise-free as in ``teabot run``) on
``TeaEnv(seed=scene)`` is deterministic, so its episode depends only on the actions the
policy chose in the states the loop asked about. An episode is stored with those queries
(``CACHE/episodes/<version>/<scene>/<hash>.json``), and any policy that agrees with them is
given that episode, which is exactly the one it would have produced. The episodes still
needed run in waves: per scene and symbolic plan one representative policy, then the rest
are matched again; the result does not depend on the order (tested against running each).

The cells return what they did and this process writes the cache as each one finishes
(atomically): a killed sweep keeps every finished performance, and a Ray cluster's workers
need no shared folder.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from functools import lru_cache
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

from teabot.experiments.cells import Cell, Engine, run_cells

N_STATES = 64  # 2^6 task states
CACHE_FOLDER = "sim-cache"  # under --out unless --cache names another folder
# The sources whose behaviour a cached performance depends on (relative to the repository / package root).
_PHYSICS_SOURCES = ("teabot/world", "teabot/props.py", "teabot/state", "teabot/robot", "teabot/primitives",
                    "teabot/run/execution.py",
                    "teabot/run/sim_demonstrations.py", "teabot/run/closed_loop.py", "tasks/task.py")


@lru_cache(maxsize=1)
def code_version() -> str:
    """A hash of everything a robot performance depends on: the physics, robot and primitive
    sources, the MJCF assets, and the MuJoCo and mink versions (a change there is a cache miss)."""
    import mink
    import mujoco

    from teabot.assets import ASSETS

    root = Path(__file__).resolve().parents[2]
    digest = hashlib.sha256(f"mujoco {mujoco.__version__} mink {getattr(mink, '__version__', '?')}".encode())
    files = [(root, root / name) for name in _PHYSICS_SOURCES if name.endswith(".py")]
    files += [(root, path) for name in _PHYSICS_SOURCES if not name.endswith(".py")
              for path in (root / name).rglob("*.py")]
    files += [(Path(ASSETS), path) for path in Path(ASSETS).rglob("*.xml")]
    for base, path in sorted(files, key=lambda pair: str(pair[1].relative_to(pair[0]))):
        digest.update(str(path.relative_to(base)).encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()[:16]


def trial_hash(trial: Any, version: str) -> str:
    """The content address of one robot performance of ``trial`` (a :class:`tasks.Trial`)."""
    content = {**dataclasses.asdict(trial), "meta": dict(trial.meta), "code": version}
    return hashlib.sha256(json.dumps(content, sort_keys=True, default=list).encode()).hexdigest()[:24]


def demo_path(cache: Path, digest: str) -> Path:
    return cache / "demos" / f"{digest}.jsonl"


def perform_trial(args: tuple[Any, str]) -> dict[str, Any]:
    """A cell: the robot performs the trial; returns the demonstration as its file line (the driver caches it)."""
    from tasks.demo_file import to_line
    from teabot.run.sim_demonstrations import record_demonstration
    from teabot.world.env import TeaEnv

    trial, version = args
    demo = record_demonstration(TeaEnv(seed=trial.seed), trial)
    return {"digest": trial_hash(trial, version), "line": to_line(demo), "label": demo.label, "planned": trial.label}


def _write_text(path: Path, text: str) -> None:
    from teabot.run.output import write_atomically

    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomically(path, lambda temporary: temporary.write_text(text))


def perform_demonstrations(plans: Iterable[Sequence[Any]], cache: Path, engine: Engine, desc: str) -> int:
    """Perform every trial of ``plans`` that the cache lacks, each cached as soon as it is done (so a
    killed sweep keeps them); returns how many were performed."""
    from teabot.experiments.progress import ProgressBar

    version = code_version()
    todo: dict[str, Any] = {}
    for plan in plans:
        for trial in plan:
            digest = trial_hash(trial, version)
            if digest not in todo and not demo_path(cache, digest).exists():
                todo[digest] = trial
    cells = [Cell(("demo", digest), (trial, version)) for digest, trial in sorted(todo.items())]

    def cache_it(key: tuple, result: dict[str, Any]) -> None:
        _write_text(demo_path(cache, result["digest"]), result["line"] + "\n")

    with ProgressBar(len(cells), f"{desc}: robot demonstrations", unit="demos") as progress:
        run_cells(perform_trial, cells, engine, progress=progress, on_result=cache_it)
    return len(cells)


def load_demonstrations(plan: Sequence[Any], cache: Path) -> list[Any]:
    """The robot's demonstrations of ``plan``, from the cache (each performed by :func:`perform_trial`)."""
    from tasks import read_demos

    version = code_version()
    return [read_demos(demo_path(cache, trial_hash(trial, version)))[0] for trial in plan]


def study_demonstrations(design: Mapping[str, Any], cache: str | Path | None) -> list[Any]:
    """A cell's study: generated symbolically, or (``cache`` given) the robot's performances of its plan."""
    from tasks import generate_study, plan_study

    if cache is None:
        return generate_study(**design)
    return load_demonstrations(plan_study(**design), Path(cache))


def policy_cell(row: dict[str, Any], learner: Any, cache: str | Path | None) -> list[dict[str, Any]]:
    """A cell's row; with the robot in the loop (``cache`` given) also the learner's policy table."""
    if cache is not None:
        row["policy"] = policy_table(learner)
    return [row]


def _state_index(state: Sequence[int]) -> int:
    return int("".join(str(int(bit)) for bit in state), 2)


def policy_table(learner: Any) -> str:
    """The learner's greedy action (an index digit) in each of the 64 states, state bits read as a binary number."""
    import numpy as np

    from teabot.run.learning import greedy

    states = np.array([[(i >> (5 - b)) & 1 for b in range(6)] for i in range(N_STATES)], dtype=float)
    return "".join(str(int(a)) for a in greedy(learner).predict(states))


def symbolic_plan(table: str) -> tuple[int, ...]:
    """The table's plan from the empty cup through the symbolic model (as :func:`learners.plan`: stops at tea,
    a repeated state-action pair, or after :data:`teabot.run.learning.MAX_PLAN_STEPS`)."""
    from tasks import ACTIONS, EMPTY_CUP
    from tasks.task import is_terminal, transition
    from teabot.run.learning import MAX_PLAN_STEPS

    state, plan, seen = EMPTY_CUP, [], set()
    while not is_terminal(state) and len(plan) < MAX_PLAN_STEPS:
        action = int(table[_state_index(state)])
        if (state, action) in seen:
            break
        seen.add((state, action))
        plan.append(action)
        state = transition(state, ACTIONS[action])
    return tuple(plan)


def _episode_folder(cache: Path, version: str, scene: int) -> Path:
    return cache / "episodes" / version / str(scene)


def run_episode(args: tuple[int, str, int]) -> dict[str, Any]:
    """A cell: the policy ``table`` makes tea closed-loop on ``TeaEnv(seed=scene)``; the episode with the
    (state, action) queries it made (the driver caches it)."""
    from tasks import ACTIONS
    from teabot.run.closed_loop import ClosedLoopExecutor
    from teabot.world.env import TeaEnv

    scene, table, max_attempts = args
    queries: list[list[Any]] = []

    def policy(state: tuple[int, ...]) -> str:
        action = int(table[_state_index(state)])
        queries.append(["".join(map(str, state)), action])
        return ACTIONS[action]

    episode = ClosedLoopExecutor(policy, max_attempts=max_attempts).run(TeaEnv(seed=scene))
    return {"scene": scene, "max_attempts": max_attempts, "queries": queries, "tea_made": int(episode.success),
            "stop_reason": episode.stop_reason, "actions": len(episode.steps),
            "failed": sum(not step.outcome.ok for step in episode.steps)}


def _agrees(episode: Mapping[str, Any], table: str, max_attempts: int) -> bool:
    return episode["max_attempts"] == max_attempts and all(
        int(table[int(state, 2)]) == action for state, action in episode["queries"])


def _cached_episodes(cache: Path, version: str, scene: int) -> list[dict[str, Any]]:
    folder = _episode_folder(cache, version, scene)
    return [json.loads(path.read_text()) for path in sorted(folder.glob("*.json"))] if folder.is_dir() else []


def closed_loop_outcomes(requests: Iterable[tuple[int, str]], cache: Path, engine: Engine, desc: str,
                         max_attempts: int = 3) -> dict[tuple[int, str], dict[str, Any]]:
    """The closed-loop episode of every ``(scene, policy table)``: from the cache where an episode
    agrees with the table, else run (in waves, see the module docstring)."""
    from teabot.experiments.progress import ProgressBar

    version = code_version()
    wanted = sorted(set(requests))
    outcomes: dict[tuple[int, str], dict[str, Any]] = {}
    wave = 0
    # Read once: the episodes of later waves are added as they finish (cache_it), not read back.
    known = {scene: _cached_episodes(cache, version, scene) for scene in {scene for scene, _ in wanted}}
    while True:
        missing = []
        for scene, table in wanted:
            if (scene, table) in outcomes:
                continue
            match = next((e for e in known[scene] if _agrees(e, table, max_attempts)), None)
            if match is not None:
                outcomes[(scene, table)] = match
            else:
                missing.append((scene, table))
        if not missing:
            return outcomes
        wave += 1
        representatives: dict[tuple[int, tuple[int, ...]], str] = {}
        for scene, table in missing:
            representatives.setdefault((scene, symbolic_plan(table)), table)
        cells = [Cell(("episode", scene, table), (scene, table, max_attempts))
                 for (scene, _), table in representatives.items()]

        def cache_it(key: tuple, result: dict[str, Any]) -> None:
            name = hashlib.sha256(f"{key[2]} {max_attempts}".encode()).hexdigest()[:24]
            _write_text(_episode_folder(cache, version, key[1]) / f"{name}.json", json.dumps(result))
            known[key[1]].append(result)

        with ProgressBar(len(cells), f"{desc}: robot episodes, wave {wave}", unit="episodes") as progress:
            run_cells(run_episode, cells, engine, progress=progress, on_result=cache_it)
