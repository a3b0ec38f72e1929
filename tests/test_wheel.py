"""The wheel: built from the checkout, installed into a fresh virtual environment, ``teabot run`` there.

Slow (about a minute: a venv and the dependencies from pip's cache or the registry)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_the_wheel_carries_the_mjcf_files_and_makes_tea_outside_the_checkout(tmp_path: Path) -> None:
    source = tmp_path / "source"  # a copy: building leaves build/ and *.egg-info beside the sources
    shutil.copytree(ROOT, source, ignore=shutil.ignore_patterns(".git", ".venv", "build", "runs", "*.egg-info",
                                                                 "__pycache__", ".pytest_cache", ".hypothesis"))
    wheels = tmp_path / "wheels"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", str(source), "-w", str(wheels)],
                   check=True)
    (wheel,) = wheels.glob("teabot-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assets = sorted(p.relative_to(ROOT / "assets").as_posix() for p in (ROOT / "assets").rglob("*.xml"))
    assert all(any(name.endswith(f"share/teabot/assets/{a}") for name in names) for a in assets)
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    subprocess.run([str(venv / "bin" / "pip"), "install", "-q", str(wheel)], check=True)
    out = tmp_path / "run"
    # with the recording: its writer process must find the installed teabot, not the checkout
    result = subprocess.run([str(venv / "bin" / "teabot"), "run", "--out", str(out)], cwd=tmp_path,
                            env={**os.environ, "MUJOCO_GL": "egl", "PYTHONPATH": ""}, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    report = json.loads((out / "report.json").read_text())
    assert report["success"] is True and report["final_state"] == [1, 1, 1, 1, 1, 1]
    assert report["recording"] == {"path": str(out / "episode.rrd"), "complete": True, "error": None}
    assert (out / "episode.rrd").stat().st_size > 1_000_000
