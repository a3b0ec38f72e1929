"""Which run a recording is: its name and its properties (Rerun's recording properties).

The viewer lists a recording by its application id (``teabot``) and its recording name
(e.g. ``run seed 0 rmaxent``, ``demonstration p1-t03``); the properties hold the run's
metadata (seed, study, learner, M, teabot's version, the git revision when the code runs
from a checkout) and show in the viewer's recording panel.
"""

from __future__ import annotations

import subprocess
from functools import lru_cache
from pathlib import Path
from typing import Any, Mapping

import rerun as rr

PROPERTIES = "run"  # the name of the property group


@lru_cache(maxsize=1)
def git_revision() -> str | None:
    """The commit the teabot package is checked out at (``-dirty`` when it has changes), or ``None``
    when it is not in a git checkout or git is missing (an installed wheel)."""
    root = Path(__file__).resolve().parents[2]
    try:
        described = subprocess.run(["git", "-C", str(root), "describe", "--always", "--dirty", "--abbrev=12"],
                                   capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return None
    return described.stdout.strip() or None if described.returncode == 0 else None


def teabot_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("teabot")
    except PackageNotFoundError:
        return "unknown"


def send_identity(stream: rr.RecordingStream, name: str | None, properties: Mapping[str, Any] | None) -> None:
    """Name the recording and send ``properties`` (plus teabot's version and git revision) as its
    ``run`` property group. Values that are not numbers or strings are sent as their ``str``."""
    if name is not None:
        stream.send_recording_name(name)
    values: dict[str, Any] = {"teabot_version": teabot_version()}
    revision = git_revision()
    if revision is not None:
        values["git_revision"] = revision
    for key, value in (properties or {}).items():
        values[key] = value if isinstance(value, (int, float, str, bool)) else str(value)
    stream.send_property(PROPERTIES, rr.AnyValues(**values))
