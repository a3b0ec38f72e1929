"""Demonstrations as Minari datasets (the Farama format of offline data for Gymnasium envs).

* **symbolic** studies at the task level (``teabot/Tea-v0``): per demonstration the states
  as ``{"state": (T + 1, 6)}`` and the primitives' indices ``(T,)``;
* **robot-performed** demonstrations (``--source sim``) at the control level
  (``teabot/TeaControl-v0``): every control tick's observation ``(ticks + 1)`` and commanded
  ``data.ctrl`` ``(ticks, 16)``, recorded by :class:`teabot.envs.scripted.TickRecorder` while
  the primitives performed the trial.

Rewards are the environments' (:class:`~teabot.envs.judge.TeaJudge`: 1 at the step the tea
is made, never after cold water went in). A demonstration is kept whole, as it was performed:
its last step is ``terminated`` when the environment would have ended the episode by then (tea
made, cup spoiled), else ``truncated``; ``terminal_step`` in its metadata says at which step
the environment would have ended it. Each episode's metadata (``dataset.storage.get_episode_metadata``)
holds ``demo_id``, ``participant``, ``label``, ``adversary``, ``actions``, the labels of
:func:`tasks.mistakes.episode_labels` (``trial``, ``adversarial``, ``planned_adversarial``,
``mistake_kind``, ``left_out``, ``mistake_step``: the index of the step at which the mistake was
made) and, for robot demonstrations, ``planned_label``, ``outcomes`` (each primitive's result),
``action_end_steps`` (the tick at which each primitive ended) and ``mistake_frame`` (the tick
at which the mistaken step began).
"""

from __future__ import annotations

import shutil
import warnings
from typing import Any, Sequence

import numpy as np

from tasks.demonstration import Demonstration
from tasks.mistakes import episode_labels
from tasks.task import ACTION_INDEX
from teabot.envs.judge import TeaJudge

TASK_ENV_ID = "teabot/Tea-v0"
CONTROL_ENV_ID = "teabot/TeaControl-v0"
# Minari's own default is HDF5, which needs h5py (an extra); Arrow needs pyarrow, which minari installs.
DATA_FORMAT = "arrow"


class DatasetError(ValueError):
    """A Minari dataset name that is malformed, or that exists already (without ``force``)."""


def check_dataset_name(name: str, force: bool = False) -> None:
    """Refuse a malformed name, or an existing dataset unless ``force`` (nothing is deleted here)."""
    from minari.dataset.minari_dataset import parse_dataset_id
    from minari.storage.datasets_root_dir import get_dataset_path

    try:
        parse_dataset_id(name)
    except (ValueError, TypeError):  # minari 0.5 raises TypeError for a name without -vN
        raise DatasetError(f"Minari dataset name {name!r} is malformed: it must read [namespace/]name-vN, "
                           f"e.g. teabot/study-v0") from None
    if get_dataset_path(name).exists() and not force:
        raise DatasetError(f"Minari dataset {name!r} exists already ({get_dataset_path(name)}); "
                           f"pass --force to replace it")


def _judged(states: Sequence[Sequence[int]], water_hot_before: Sequence[int] | None) -> tuple[np.ndarray, int | None, bool]:
    """Rewards of the steps into ``states[1:]``, the first step at which the env would end, and
    whether it ended (terminated) by the last."""
    judge = TeaJudge()
    judge.reset(states[0])
    rewards = np.zeros(len(states) - 1)
    terminal: int | None = None
    for t, state in enumerate(states[1:]):
        judge.update(state, water_hot_before=None if water_hot_before is None else water_hot_before[t])
        rewards[t] = judge.reward
        if terminal is None and judge.terminated:
            terminal = t
    return rewards, terminal, judge.terminated


def _flags(steps: int, terminated: bool) -> tuple[np.ndarray, np.ndarray]:
    terminations, truncations = np.zeros(steps, dtype=bool), np.zeros(steps, dtype=bool)
    (terminations if terminated else truncations)[-1] = True
    return terminations, truncations


def _demo_metadata(demo: Demonstration, terminal: int | None, step_start_frames: Sequence[int] | None = None) -> dict[str, Any]:
    meta = {"demo_id": demo.id, "participant": demo.participant, "label": demo.label, "source": demo.source,
            "adversary": demo.meta.get("adversary"), "actions": list(demo.actions), "terminal_step": terminal}
    # trial, adversarial, planned_adversarial, mistake_kind, left_out, mistake_step (+ mistake_frame)
    meta.update(episode_labels(demo, step_start_frames))
    for key in ("planned_label", "outcomes", "water_temperature", "seed", "noise"):
        if key in demo.meta:
            meta[key] = demo.meta[key]
    return meta


def symbolic_episode(index: int, demo: Demonstration) -> tuple[Any, dict[str, Any]]:
    """A demonstration as a task-level episode: ``(EpisodeBuffer, metadata)``."""
    from minari.data_collector.episode_buffer import EpisodeBuffer

    states = [*demo.states, demo.final_state]
    rewards, terminal, ended = _judged(states, [s[0] for s in demo.states])
    terminations, truncations = _flags(len(demo.actions), ended)
    buffer = EpisodeBuffer(
        id=index, observations={"state": np.array(states, dtype=np.int8)},
        actions=np.array([ACTION_INDEX[a] for a in demo.actions], dtype=np.int64),
        rewards=rewards, terminations=terminations, truncations=truncations,
    )
    return buffer, _demo_metadata(demo, terminal)


def control_episode(index: int, demo: Demonstration, recording: Any, action_end_ticks: Sequence[int] = ()) -> tuple[Any, dict[str, Any]]:
    """A robot-performed demonstration as a control-level episode, from its tick recording
    (a :class:`~teabot.envs.scripted.TickRecorder` or a :class:`~teabot.envs.scripted.ScriptedEpisode`)."""
    from minari.data_collector.episode_buffer import EpisodeBuffer

    observations = {key: np.stack([o[key] for o in recording.observations]) for key in recording.observations[0]}
    actions = np.asarray(np.stack(recording.commands), dtype=np.float64)
    rewards, terminal, ended = _judged([tuple(s) for s in observations["state"]], None)
    terminations, truncations = _flags(len(actions), ended)
    buffer = EpisodeBuffer(id=index, observations=observations, actions=actions, rewards=rewards,
                           terminations=terminations, truncations=truncations)
    ends = [int(t) for t in action_end_ticks]
    meta = _demo_metadata(demo, terminal, step_start_frames(ends) if len(ends) == len(demo.actions) else None)
    meta["action_end_steps"] = ends
    return buffer, meta


def step_start_frames(action_end_steps: Sequence[int]) -> list[int]:
    """The control tick at which each primitive began, from the ticks at which each ended."""
    return [0, *(int(t) for t in action_end_steps[:-1])]


def write_dataset(name: str, episodes: Sequence[tuple[Any, dict[str, Any]]], env_id: str, *, force: bool = False,
                  description: str = "") -> Any:
    """Create the Minari dataset ``name`` from ``(EpisodeBuffer, metadata)`` pairs (replacing an
    existing one only with ``force``, and only once the episodes are ready); returns it."""
    import minari
    from minari.storage.datasets_root_dir import get_dataset_path

    check_dataset_name(name, force)
    if not episodes:
        raise DatasetError("no demonstrations to export")
    path = get_dataset_path(name)
    aside = path.with_name(path.name + ".replaced")  # the old dataset, until the new one is complete
    if path.exists():
        if aside.exists():
            shutil.rmtree(aside)
        path.rename(aside)
    try:
        with warnings.catch_warnings():  # minari's advice on metadata we do not have (an e-mail, a code URL, a second env)
            warnings.filterwarnings("ignore", message="`(author_email|eval_env|code_permalink)` is set to None", category=UserWarning)
            dataset = minari.create_dataset_from_buffers(
                dataset_id=name, buffer=[buffer for buffer, _ in episodes], env=env_id, algorithm_name="teabot demos",
                author="teabot", description=description,
                requirements=["teabot"], data_format=DATA_FORMAT,
            )
        dataset.storage.update_episode_metadata([meta for _, meta in episodes], [b.id for b, _ in episodes])
    except BaseException:
        if path.exists():
            shutil.rmtree(path)  # a half-written dataset is no dataset
        if aside.exists():
            aside.rename(path)  # nothing lost
        raise
    if aside.exists():
        shutil.rmtree(aside)
    return dataset


def export_symbolic(name: str, demos: Sequence[Demonstration], *, force: bool = False) -> Any:
    """A symbolic study as a task-level dataset."""
    episodes = [symbolic_episode(i, demo) for i, demo in enumerate(demos)]
    return write_dataset(name, episodes, TASK_ENV_ID, force=force,
                         description="teabot symbolic demonstrations (task level: one primitive per step)")


def simulate_recorded(plan: Sequence[Any], record_dir: Any = None, on_done: Any = None,
                      on_recorded: Any = None, *, camera: str | None = None, image_size: tuple[int, int] = (96, 128),
                      on_episode: Any = None) -> tuple[list[Demonstration], list[tuple[Any, dict]]]:
    """Perform a study with the robot (:func:`teabot.run.sim_demonstrations.simulate_study`, whose
    ``record_dir``, ``on_done`` and ``on_recorded`` these are), recording every control tick;
    returns the demonstrations and their control-level episodes.

    ``camera``: also render that scene camera at every tick (``image_size`` (H, W)), handed
    to ``on_episode(demo, (buffer, metadata))`` with each episode as soon as it is performed
    (the LeRobot export writes it then) and dropped afterwards, so that a study's frames are
    never all held; the returned episodes (the Minari dataset's) have no camera."""
    from teabot.envs.observe import ObservationOptions, Observer
    from teabot.envs.scripted import CONTROL_OBSERVATION, TickCamera, TickRecorder
    from teabot.run.sim_demonstrations import simulate_study
    from teabot.world.env import TeaEnv

    options = CONTROL_OBSERVATION if camera is None else ObservationOptions(
        proprioception=True, poses=True, camera=camera, image_size=tuple(image_size))
    recorders: list[TickRecorder] = []
    renderers: list[Any] = []
    ends: list[list[int]] = []
    episodes: list[tuple[Any, dict]] = []

    def make_env(seed: int) -> TeaEnv:
        env = TeaEnv(seed=seed)
        render = None
        if camera is not None:
            render = TickCamera(env, options.image_size)
            renderers.append(render)
        recorder = TickRecorder(env, Observer(env.model, options), render)
        recorders.append(recorder)
        ends.append([])
        original = env.execute

        def execute(action: str, noise: Any = None) -> Any:  # note where each primitive ends
            outcome = original(action, noise)
            ends[-1].append(recorder.ticks)
            return outcome

        env.execute = execute  # type: ignore[method-assign]
        return env

    def done(demo: Demonstration) -> None:  # each demonstration's episode as soon as it is performed
        i = len(episodes)
        recorder = recorders[i]
        recorder.close()
        episode = control_episode(i, demo, recorder, ends[i])
        recorder.observations = []  # the buffer holds them now
        if on_episode is not None:
            on_episode(demo, episode)
        if camera is not None:
            episode[0].observations.pop("camera")
            renderers[i].close()
        episodes.append(episode)
        if on_done is not None:
            on_done(demo)

    try:
        demos = simulate_study(plan, record_dir=record_dir, make_env=make_env, on_done=done, on_recorded=on_recorded)
    finally:
        for renderer in renderers[len(episodes):]:
            renderer.close()
    return demos, episodes


def export_control(name: str, episodes: Sequence[tuple[Any, dict]], *, force: bool = False) -> Any:
    """Robot-performed demonstrations as a control-level dataset."""
    return write_dataset(name, episodes, CONTROL_ENV_ID, force=force,
                         description="teabot robot-performed demonstrations (control level: data.ctrl per 20 ms tick)")
