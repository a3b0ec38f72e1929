"""Which releases a result came from, and the MuJoCo releases the project is tested on.

The robot's behaviour rests on the physics engine: a MuJoCo minor release can change how a
model behaves (4.2.0 integrates cross-branch tendon damping explicitly, which made the old
grippers chatter). Every report, results file and recording therefore names the versions
it was made with (:func:`versions`), and the command line says at start, in one line, when
the MuJoCo it finds lies outside :data:`TESTED_MUJOCO` (:func:`untested_mujoco`); it goes
on, and the versions in its files tell a reader which physics they came from.

Versions are read off the ``<name>-<version>.dist-info`` folders on ``sys.path`` (what
``importlib.metadata`` finds, without its import of about 40 ms in a fresh process, and
without importing the packages themselves).
"""

from __future__ import annotations

import os
import platform
import re
import sys
from functools import lru_cache

from packaging.specifiers import SpecifierSet
from packaging.version import InvalidVersion, Version

__all__ = ["RECORDED", "TESTED_MUJOCO", "TESTED_MUJOCO_RANGE", "TESTED_MUJOCO_RELEASES", "installed_version", "untested_mujoco",
           "version_line", "versions"]

# pyproject.toml's range for mujoco (tests/test_versions.py holds the two equal).
TESTED_MUJOCO_RANGE = ">=4.1.0,<4.3"
TESTED_MUJOCO = SpecifierSet(TESTED_MUJOCO_RANGE)
# The releases the fast suite and scripts/bench_reliability.py passed on (README, "Versions").
TESTED_MUJOCO_RELEASES = ("4.1.0", "4.2.0")
# The distributions whose versions a result names: the physics, the IK, the recording, the
# numbers underneath, the dm_env layer and teabot itself.
RECORDED = ("teabot", "mujoco", "mink", "daqp", "rerun-sdk", "numpy", "scipy", "dm-control", "gymnasium")


def _canonical(name: str) -> str:
    return re.sub(r"[-_.]+", "_", name).lower()


@lru_cache(maxsize=1)
def _installed() -> dict[str, str]:
    """``{canonical name: version}`` of every distribution on ``sys.path`` (the first one found
    wins, as for imports)."""
    found: dict[str, str] = {}
    for entry in sys.path:
        try:
            names = os.listdir(entry or ".")
        except OSError:
            continue
        for folder in names:
            if folder.endswith(".dist-info") and "-" in folder:
                name, version = folder.removesuffix(".dist-info").rsplit("-", 1)
                found.setdefault(_canonical(name), version)
    return found


def installed_version(distribution: str) -> str | None:
    """The installed version of ``distribution`` (a PyPI name: ``rerun-sdk``), ``None`` if absent."""
    return _installed().get(_canonical(distribution))


def versions() -> dict[str, str]:
    """``{distribution: version}`` for :data:`RECORDED` and ``python``; ``"absent"`` for one not installed."""
    return {"python": platform.python_version(),
            **{name: installed_version(name) or "absent" for name in RECORDED}}


def untested_mujoco(found: str | None = None) -> str | None:
    """One line saying that MuJoCo ``found`` (default: the installed one) is outside the tested
    range, or ``None`` when it is inside."""
    found = found or installed_version("mujoco")
    if found is None:
        return "MuJoCo is not installed (pip install -c requirements.lock -e .)"
    try:
        inside = Version(found) in TESTED_MUJOCO
    except InvalidVersion:
        inside = False
    if inside:
        return None
    return (f"MuJoCo {found} is outside the tested range {TESTED_MUJOCO_RANGE} "
            f"(tested: {', '.join(TESTED_MUJOCO_RELEASES)}); going on, results may differ")


def version_line() -> str:
    """``teabot --version``: every recorded version and the MuJoCo range tested, in one line."""
    found = " ".join(f"{name} {version}" for name, version in versions().items())
    return f"{found}; MuJoCo tested: {TESTED_MUJOCO_RANGE} ({', '.join(TESTED_MUJOCO_RELEASES)})"
