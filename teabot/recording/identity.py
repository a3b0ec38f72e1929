"""Which run a recording is: its name and its properties (Rerun's recording properties).

The viewer lists a recording by its application id (``teabot``) and its recording name
(e.g. ``run seed 0 rmaxent``, ``demonstration p1-t03``); the properties hold the run's
metadata (seed, study, learner, M, teabot's version, the git revision when the code runs
from a checkout), a second group the versions of mujoco, mink, rerun-sdk and the rest; both
show in the viewer's recording panel.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Any, Mapping

from teabot.recording.remote import RemoteStream, rerun_call
from teabot.versions import installed_version, versions

PROPERTIES = "run"  # the name of the property group
VERSIONS = "versions"  # the property group of the versions (teabot.versions.versions)


@lru_cache(maxsize=1)
def git_revision() -> str | None:
    """The commit (12 hex digits) the teabot package's checkout is at, or ``None`` when it is not
    in a git checkout (an installed wheel). Read from the repository's files (``.git`` a folder,
    or a worktree's ``gitdir:`` file; ``HEAD``, a branch's ref or ``packed-refs``) rather than
    by running git: a subprocess costs a fresh ``teabot run`` more than the whole lookup."""
    root = Path(__file__).resolve().parents[2]
    try:
        git = root / ".git"
        gitdir = git if git.is_dir() else Path(git.read_text().removeprefix("gitdir:").strip())
        common = gitdir / (gitdir / "commondir").read_text().strip() if (gitdir / "commondir").is_file() else gitdir
        head = (gitdir / "HEAD").read_text().strip()
        if not head.startswith("ref:"):
            return head[:12] or None
        ref = head.removeprefix("ref:").strip()
        for folder in (gitdir, common):
            if (folder / ref).is_file():
                return (folder / ref).read_text().strip()[:12] or None
        for line in (common / "packed-refs").read_text().splitlines():
            if line.endswith(" " + ref):
                return line.split()[0][:12]
    except OSError:
        return None
    return None


def send_identity(stream: RemoteStream, name: str | None, properties: Mapping[str, Any] | None) -> None:
    """Name the recording and send ``properties`` (plus teabot's version and git revision) as its
    ``run`` property group, and the versions the recording was made with (mujoco, mink,
    rerun-sdk, ...) as the ``versions`` group. Values that are not numbers or strings are sent as their ``str``."""
    if name is not None:
        stream.send_recording_name(name)
    values: dict[str, Any] = {"teabot_version": installed_version("teabot") or "unknown"}
    revision = git_revision()
    if revision is not None:
        values["git_revision"] = revision
    for key, value in (properties or {}).items():
        values[key] = value if isinstance(value, (int, float, str, bool)) else str(value)
    stream.send_property(PROPERTIES, rerun_call.AnyValues(**values))
    stream.send_property(VERSIONS, rerun_call.AnyValues(**{name.replace("-", "_"): value for name, value in versions().items()}))
