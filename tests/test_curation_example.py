"""docs/curation.md: its example runs as printed, on a study the robot performs here, and the
method it shows separates the adversarial episodes (slow; needs the lerobot extra)."""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def page_code() -> str:
    """The page's Python block (there is one)."""
    (code,) = re.findall(r"```python\n(.*?)```", (ROOT / "docs" / "curation.md").read_text(), flags=re.S)
    return code


def test_the_page_holds_one_example_that_parses() -> None:
    compile(page_code(), "docs/curation.md", "exec")  # runs everywhere: a syntax slip is caught without the extra


@pytest.mark.slow
@pytest.mark.skipif(importlib.util.find_spec("lerobot") is None,
                    reason="the lerobot extra is not installed (pip install -e '.[lerobot]'; lerobot 0.6 needs Python >= 3.12)")
def test_the_curation_example_scores_a_performed_study(tmp_path: Path) -> None:
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    study = tmp_path / "tea-study"
    done = subprocess.run([sys.executable, "-m", "teabot", "demos", "--participants", "2", "--trials", "3",
                           "--adversarial", "2", "--seed", "0", "--source", "sim", "--out", str(tmp_path / "s.jsonl"),
                           "--lerobot", str(study)], capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr
    (tmp_path / "score.py").write_text(page_code())
    run = subprocess.run([sys.executable, str(tmp_path / "score.py"), str(study)], capture_output=True, text=True,
                         env=env, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    head = re.fullmatch(r"(\d+) trusted, (\d+) scored \((\d+) adversarial\): "
                        r"AUROC mean surprise ([0-9.]+), closing step ([0-9.]+)", lines[0])
    assert head, run.stdout
    trusted, scored, adversarial, closing = int(head[1]), int(head[2]), int(head[3]), float(head[5])
    assert (trusted, scored, adversarial) == (3, 3, 2), run.stdout  # seed 0: p2-t01, p2-t03 forget something
    assert len(lines) == 1 + scored
    # an episode that stirs last with an ingredient missing decides so where no trusted one did
    assert closing == 1.0, run.stdout
