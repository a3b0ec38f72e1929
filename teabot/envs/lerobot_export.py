"""Robot-performed demonstrations as a LeRobot dataset, written by the ``lerobot`` library itself.

LeRobot's dataset format (``codebase_version`` v3.0, the library's current major one: Parquet
frames, MP4 video per camera, JSON and Parquet metadata) is what robot-learning and
data-curation code reads (``lerobot.datasets.lerobot_dataset.LeRobotDataset``). The library is
an optional extra, ``pip install -e '.[lerobot]'``: it pulls PyTorch, and its current releases
(0.5 and later) need Python >= 3.12; on 3.11 the extra installs nothing and ``--lerobot`` says so.

At the control level, one frame per control tick (50 Hz; ``timestamp`` = tick / 50 s, the
simulated time since the demonstration began), from the same recording as the Minari export
(:func:`teabot.envs.minari_export.simulate_recorded`):

* ``observation.state`` (16) — joint positions, the ``data.ctrl`` layout (7 left arm joints,
  the left finger gap, the same right); ``observation.velocity`` (16) their rates;
* ``observation.tcp_pose`` (14) — left and right TCP (position, quaternion w x y z);
* ``observation.environment_state`` (63) — the props' poses (:data:`~teabot.envs.observe.PROP_BODIES`, 9 × 7);
* ``observation.bits`` (6) — the six task bits (``tasks.task.BITS``), 0/1;
* ``observation.images.<camera>`` — with ``camera``, the scene from that camera (MP4 video);
* ``action`` (16) — the servo targets and finger gaps commanded for the tick (``data.ctrl``);
* ``next.reward``, ``next.done`` — the env's reward for the tick and the episode's last frame;
* ``teabot.step`` — the index of the primitive (step of the demonstration) the tick belongs to.

Floats are float32 (LeRobot's convention; the Minari export keeps float64). A frame is an
observation and the action taken in it, so the observation after the last tick is not a frame.

Per episode, columns of the library's episode table (``dataset.meta.episodes``), prefixed
``teabot/``: ``demo_id``, ``participant``, ``trial``, ``label``, ``planned_label``,
``adversarial``, ``planned_adversarial``, ``mistake_kind``, ``left_out``, ``mistake_step``,
``mistake_frame`` (:func:`tasks.mistakes.episode_labels`; where there is no mistake the kind
is ``""`` and the step and frame are -1: a Parquet column keeps one type), ``actions``,
``step_start_frames``, ``outcomes`` (each primitive's result, JSON) and ``final_state``. The
library has no public argument for such columns (``save_episode``'s argument is the frames);
they go through the path its writer adds its own per-episode columns by
(``LeRobotDatasetMetadata.save_episode``'s ``episode_metadata``), for each episode.

The dataset is written into a hidden folder beside ``root`` and moved into place once
complete (an existing one only with ``force``, moved aside until then): a failure leaves
nothing half-written and loses nothing.
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from tasks.demonstration import Demonstration
from tasks.mistakes import episode_labels
from tasks.task import BITS

FPS = 50  # the control rate (teabot.world.env.CONTROL_DT = 20 ms)
ROBOT_TYPE = "abb_yumi"
TASK = "make a cup of tea: teabag, hot water, milk and sugar in the cup, stirred last"
REPO_NAMESPACE = "teabot"
EXTRA_HINT = "pip install -e '.[lerobot]'"
LEROBOT_PYTHON = (3, 12)
JOINT_NAMES = [*(f"left_joint_{i}" for i in range(1, 8)), "left_gap", *(f"right_joint_{i}" for i in range(1, 8)), "right_gap"]
DEFAULT_IMAGE_SIZE = (96, 128)
# PyAV (a wheel with its own FFmpeg) encodes and decodes the videos; lerobot's default decoder,
# torchcodec, needs the system's FFmpeg shared libraries, and otherwise logs a long traceback
# before falling back to PyAV. Read the dataset with LeRobotDataset(..., video_backend="pyav") alike.
VIDEO_BACKEND = "pyav"


class LeRobotExportError(ValueError):
    """A ``--lerobot`` folder that exists (without ``force``), a name the library refuses, or
    the extra not installed: one line for the user."""


def require_lerobot() -> Any:
    """The ``lerobot`` library's dataset class, or a :class:`LeRobotExportError` that says how to get it."""
    try:
        from lerobot.datasets.lerobot_dataset import LeRobotDataset
    except ImportError as error:
        here = ".".join(map(str, sys.version_info[:3]))
        needs = "" if sys.version_info[:2] >= LEROBOT_PYTHON else f"; lerobot 0.6 needs Python >= 3.12, this is {here}"
        raise LeRobotExportError(f"--lerobot needs the lerobot library, which is not installed ({error.name or error}): "
                                 f"{EXTRA_HINT}{needs}") from None
    return LeRobotDataset


def repo_id_of(root: Path) -> str:
    return f"{REPO_NAMESPACE}/{root.name}"


def check_target(root: Path, force: bool = False) -> str:
    """Refuse, before any work, a folder that exists (unless ``force``), a name the library
    refuses, or a missing extra; returns the dataset's ``repo_id`` (``teabot/<folder name>``)."""
    from teabot.run.output import UnwritableFolder, check_writable_folder

    try:
        check_writable_folder(root, option="--lerobot")
    except UnwritableFolder as error:
        raise LeRobotExportError(str(error)) from None
    if root.exists() and not force:
        raise LeRobotExportError(f"--lerobot {root} exists already; pass --force to replace it")
    require_lerobot()
    from huggingface_hub.errors import HFValidationError
    from huggingface_hub.utils import validate_repo_id

    repo_id = repo_id_of(root)
    try:
        validate_repo_id(repo_id)  # the Hub's rule, which the library's datasets go by
    except HFValidationError as error:
        raise LeRobotExportError(f"--lerobot {root}: the library refuses the dataset name {repo_id!r} "
                                 f"({str(error).splitlines()[0]})") from None
    return repo_id


def features(camera: str | None = None, image_size: tuple[int, int] = DEFAULT_IMAGE_SIZE) -> dict[str, dict]:
    """The dataset's features (LeRobot's feature dicts: dtype, shape, names)."""
    from teabot.envs.observe import PROP_BODIES

    out: dict[str, dict] = {
        "observation.state": {"dtype": "float32", "shape": (16,), "names": JOINT_NAMES},
        "observation.velocity": {"dtype": "float32", "shape": (16,), "names": JOINT_NAMES},
        "observation.tcp_pose": {"dtype": "float32", "shape": (14,),
                                 "names": [f"{arm}_{c}" for arm in ("left", "right") for c in ("x", "y", "z", "qw", "qx", "qy", "qz")]},
        "observation.environment_state": {"dtype": "float32", "shape": (7 * len(PROP_BODIES),),
                                          "names": [f"{b}_{c}" for b in PROP_BODIES for c in ("x", "y", "z", "qw", "qx", "qy", "qz")]},
        "observation.bits": {"dtype": "int64", "shape": (6,), "names": list(BITS)},
        "action": {"dtype": "float32", "shape": (16,), "names": JOINT_NAMES},
        "next.reward": {"dtype": "float32", "shape": (1,), "names": None},
        "next.done": {"dtype": "bool", "shape": (1,), "names": None},
        "teabot.step": {"dtype": "int64", "shape": (1,), "names": None},
    }
    if camera is not None:
        out[f"observation.images.{camera}"] = {"dtype": "video", "shape": (*image_size, 3),
                                               "names": ["height", "width", "channels"]}
    return out


def episode_columns(demo: Demonstration, meta: dict[str, Any]) -> dict[str, Any]:
    """The ``teabot/...`` columns of one episode (see the module docstring)."""
    ends = [int(t) for t in meta["action_end_steps"]]
    starts = [0, *ends[:-1]]
    labels = episode_labels(demo, starts)
    columns = {
        "demo_id": demo.id, "participant": demo.participant,
        "trial": -1 if labels["trial"] is None else int(labels["trial"]),
        "label": demo.label or "", "planned_label": demo.meta.get("planned_label", demo.label) or "",
        "adversarial": bool(labels["adversarial"]), "planned_adversarial": bool(labels["planned_adversarial"]),
        "mistake_kind": labels["mistake_kind"] or "",
        "left_out": json.dumps(labels["left_out"]),
        "mistake_step": -1 if labels["mistake_step"] is None else int(labels["mistake_step"]),
        "mistake_frame": -1 if labels["mistake_frame"] is None else int(labels["mistake_frame"]),
        "actions": list(demo.actions), "step_start_frames": starts,
        "outcomes": json.dumps(demo.meta.get("outcomes", [])),
        "final_state": [int(b) for b in demo.final_state],
    }
    return {f"teabot/{key}": value for key, value in columns.items()}


def frames(buffer: Any, meta: dict[str, Any], camera: str | None = None) -> Any:
    """The frames of one recorded episode (a Minari ``EpisodeBuffer`` and its metadata), in order."""
    obs = buffer.observations
    ticks = len(buffer.actions)
    step_of = np.repeat(np.arange(len(meta["action_end_steps"])), np.diff([0, *meta["action_end_steps"]]))
    if len(step_of) != ticks:
        raise ValueError(f"{meta['demo_id']}: the primitives' ticks ({len(step_of)}) do not add up to the recording's ({ticks})")
    for t in range(ticks):
        frame = {
            "observation.state": obs["joint_pos"][t].astype(np.float32),
            "observation.velocity": obs["joint_vel"][t].astype(np.float32),
            "observation.tcp_pose": obs["tcp_pose"][t].reshape(-1).astype(np.float32),
            "observation.environment_state": obs["prop_pose"][t].reshape(-1).astype(np.float32),
            "observation.bits": obs["state"][t].astype(np.int64),
            "action": np.asarray(buffer.actions[t], dtype=np.float32),
            "next.reward": np.array([buffer.rewards[t]], dtype=np.float32),
            "next.done": np.array([t == ticks - 1]),
            "teabot.step": np.array([step_of[t]], dtype=np.int64),
            "task": TASK,
        }
        if camera is not None:
            frame[f"observation.images.{camera}"] = obs["camera"][t]
        yield frame


class LeRobotWriter:
    """Writes episodes one at a time (so that camera frames need not all be held), then
    :meth:`close` moves the dataset into place; :meth:`abort` leaves nothing behind."""

    def __init__(self, root: Path, *, force: bool = False, camera: str | None = None,
                 image_size: tuple[int, int] = DEFAULT_IMAGE_SIZE) -> None:
        self.root, self.force, self.camera = Path(root), force, camera
        self.repo_id = check_target(self.root, force)
        dataset_class = require_lerobot()
        import datasets

        datasets.disable_progress_bars()  # a bar per episode's save would drown the command's own lines
        self.root.parent.mkdir(parents=True, exist_ok=True)
        self._partial = self.root.with_name(f".{self.root.name}.partial")
        if self._partial.exists():
            shutil.rmtree(self._partial)  # a crashed run's
        self.dataset = dataset_class.create(repo_id=self.repo_id, fps=FPS, features=features(camera, image_size),
                                            root=self._partial, robot_type=ROBOT_TYPE, use_videos=True,
                                            video_backend=VIDEO_BACKEND)
        self._columns: dict[str, Any] = {}
        save = self.dataset.meta.save_episode

        def save_episode(episode_index: int, episode_length: int, episode_tasks: list, episode_stats: dict,
                         episode_metadata: dict) -> None:  # the library's own path for per-episode columns
            save(episode_index, episode_length, episode_tasks, episode_stats, {**episode_metadata, **self._columns})

        self.dataset.meta.save_episode = save_episode
        self.episodes = 0
        self.frames = 0
        self._closed = False

    def add(self, demo: Demonstration, buffer: Any, meta: dict[str, Any]) -> None:
        """One robot demonstration: its recording (``EpisodeBuffer``) and Minari metadata."""
        self._columns = episode_columns(demo, meta)
        for frame in frames(buffer, meta, self.camera):
            self.dataset.add_frame(frame)
            self.frames += 1
        self.dataset.save_episode()
        self.episodes += 1

    def add_episode(self, demo: Demonstration, episode: tuple[Any, dict[str, Any]]) -> None:
        """:meth:`add` as ``simulate_recorded``'s ``on_episode``: each demonstration as soon as it is performed."""
        self.add(demo, *episode)

    def close(self) -> Path:
        """Finish the dataset and move it to ``root`` (replacing an old one only now)."""
        self.dataset.finalize()
        aside = self.root.with_name(f".{self.root.name}.replaced")
        if self.root.exists():
            if aside.exists():
                shutil.rmtree(aside)
            self.root.rename(aside)
        try:
            self._partial.rename(self.root)
        except BaseException:
            if aside.exists() and not self.root.exists():
                aside.rename(self.root)  # nothing lost
            raise
        self._closed = True
        if aside.exists():
            shutil.rmtree(aside)
        images = self.root / "images"  # the library's scratch folder for frames before encoding
        if images.is_dir() and not any(images.rglob("*.png")):
            shutil.rmtree(images)
        return self.root

    def abort(self) -> None:
        """Drop the half-written dataset (the old one, if any, was never touched)."""
        if self._closed:
            return
        try:
            self.dataset.finalize()
        except Exception:  # noqa: BLE001 - it goes anyway
            pass
        if self._partial.exists():
            shutil.rmtree(self._partial)


def write_dataset(root: Path, demos: Sequence[Demonstration], episodes: Sequence[tuple[Any, dict]], *,
                  force: bool = False, camera: str | None = None) -> LeRobotWriter:
    """Robot demonstrations and their recordings (:func:`~teabot.envs.minari_export.simulate_recorded`)
    as the LeRobot dataset at ``root``; returns the (closed) writer, whose counts say what was written."""
    writer = LeRobotWriter(root, force=force, camera=camera)
    try:
        for demo, (buffer, meta) in zip(demos, episodes, strict=True):
            writer.add(demo, buffer, meta)
        writer.close()
    except BaseException:
        writer.abort()
        raise
    return writer
