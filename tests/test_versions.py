"""The versions a result names, and the one line for a MuJoCo outside the tested range (#23)."""

from __future__ import annotations

import tomllib
from importlib import metadata
from pathlib import Path

import mujoco
import pytest
from packaging.requirements import Requirement

from teabot import versions
from teabot.cli import main

ROOT = Path(__file__).resolve().parents[1]


def test_the_tested_range_is_pyprojects_and_holds_the_tested_releases() -> None:
    dependencies = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    (mujoco_requirement,) = [Requirement(d) for d in dependencies if Requirement(d).name == "mujoco"]
    assert mujoco_requirement.specifier == versions.TESTED_MUJOCO
    assert all(release in versions.TESTED_MUJOCO for release in versions.TESTED_MUJOCO_RELEASES)


def test_the_lock_pins_a_tested_mujoco() -> None:
    pins = dict(line.split(" ")[0].split("==") for line in (ROOT / "requirements.lock").read_text().splitlines()
                if "==" in line and not line.startswith("#"))
    assert pins["mujoco"] in versions.TESTED_MUJOCO_RELEASES


@pytest.mark.parametrize("release", ["4.1.0", "4.2.0", "4.2.3"])
def test_a_release_in_the_range_is_not_warned_of(release: str) -> None:
    assert versions.untested_mujoco(release) is None


@pytest.mark.parametrize("release", ["4.0.1", "4.3.0", "5.0.0", "4.3.0rc1", "not-a-version"])
def test_a_release_outside_the_range_is_named_with_the_range(release: str) -> None:
    line = versions.untested_mujoco(release)
    assert line is not None and release in line and versions.TESTED_MUJOCO_RANGE in line and "\n" not in line


def test_the_versions_are_those_installed() -> None:
    found = versions.versions()
    assert found["mujoco"] == mujoco.__version__ and found["rerun-sdk"] == metadata.version("rerun-sdk")
    assert found["mink"] == metadata.version("mink")
    assert versions.installed_version("no-such-distribution-here") is None


def test_the_command_line_says_so_in_one_line_and_goes_on(monkeypatch, capsys) -> None:
    installed = {**versions._installed(), "mujoco": "4.0.1"}
    monkeypatch.setattr(versions, "_installed", lambda: installed)  # the distributions found, not the check
    code = main(["run", "--seed", "-1"])  # bad input: the command itself goes on to refuse it
    err = capsys.readouterr().err.splitlines()
    assert err[0] == f"teabot run: warning: {versions.untested_mujoco('4.0.1')}"
    assert code == 2 and len(err) == 2


def test_ci_runs_the_readmes_test_command_with_the_lock() -> None:
    readme_commands = [line.split("#")[0].strip() for line in (ROOT / "README.md").read_text().splitlines()[2:5]
                       if line.startswith("python3 -m venv")]
    assert len(readme_commands) == 2 and all("-c requirements.lock" in command for command in readme_commands)
    assert readme_commands[1] in (ROOT / ".ci" / "run").read_text()
