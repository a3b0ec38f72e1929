"""The house: import-linter's contracts (pyproject.toml, ``[tool.importlinter]``) hold — the
layers point one way and no package's modules import one another in a circle; reads have no
side effects; the robot owns its motion layer and the scene knows it only as its actor; the package's public
names resolve; no module is over 400 lines; the docs cite only the project's own documents
and say what the code does."""

from __future__ import annotations

import copy
import gc
import subprocess
import sys
import weakref
from pathlib import Path

import pytest

import teabot
from teabot import TeaEnv


ROOT = Path(__file__).resolve().parents[1]


def test_the_import_contracts_hold() -> None:
    """``lint-imports`` (as CI runs it): an import that points up a layer, into teabot's root, from
    tasks or learners into teabot or MuJoCo, or round a circle fails here with the chain that breaks it."""
    linter = [sys.executable, "-c", "import sys; from importlinter.cli import lint_imports; "
              "sys.exit(lint_imports(no_cache=True, no_logo=True))"]
    checked = subprocess.run(linter, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert checked.returncode == 0, checked.stdout + checked.stderr
    assert "0 broken" in checked.stdout


def test_the_public_names_of_teabot_resolve() -> None:
    for name in teabot.__all__:
        assert getattr(teabot, name) is not None
    assert (teabot.ASSETS / "yumi.xml").is_file()


def test_the_robot_owns_its_motion_and_goes_with_its_scene() -> None:
    """One motion layer per robot, built at its first action and resumed after; the scene knows the
    robot only as its actor; a reset forgets the failed attempts, not the motion; both go together."""
    from teabot.primitives import Robot

    env = TeaEnv(seed=0)
    with pytest.raises(RuntimeError, match="no robot acts in this TeaEnv"):
        env.execute("do_nothing")
    robot = Robot(env)
    assert env.actor is robot and robot.motion is None
    assert env.execute("do_nothing").ok
    motion = robot.motion
    assert motion is not None and robot.motion_for_action() is motion
    assert not any(value is motion for value in vars(env).values())
    robot.failures()[((0,) * 6, "stir")] = 1
    env.reset(0)
    assert robot.failures() == {} and robot.motion is motion
    alive = weakref.ref(env)
    del env, robot, motion
    gc.collect()
    assert alive() is None


def test_reading_the_state_changes_nothing() -> None:
    """state() between two surveys (every second tick) leaves the stirring tracker as it was,
    and reads a new ingredient as "not stirred" at once."""
    env = TeaEnv(seed=0)
    env.step(env.steps_per_tick)  # one tick: the next one surveys
    env.stir.stirred_, env.stir.angle_ = True, 7.0  # as if stirred
    before = copy.deepcopy(vars(env.stir))
    assert env.state()[5] == 1
    assert vars(env.stir) == before
    env.stir._most_contents = [0, 0, 0, -1]  # the teabag now outnumbers its maximum
    before = copy.deepcopy(vars(env.stir))
    assert env.state()[5] == 0  # new in the cup: no longer stirred...
    assert vars(env.stir) == before  # ...and still nothing changed until the survey in step()
    env.step(env.steps_per_tick)
    assert env.stir.stirred_ is False and env.stir.angle_ == 0.0


def test_no_module_of_the_embodiment_or_the_task_is_over_400_lines() -> None:
    long = {str(p.relative_to(ROOT)): n for folder in ("teabot", "tasks") for p in (ROOT / folder).rglob("*.py")
            if (n := len(p.read_text().splitlines())) > 400}
    assert not long


def test_the_repository_cites_only_its_own_documents() -> None:
    """The task contract and the robot's facts are docs/task.md and docs/yumi.md, not a folder users lack."""
    cited = [str(p.relative_to(ROOT)) for folder in ("teabot", "tasks", "tests", "assets", "docs", "scripts")
             for p in (ROOT / folder).rglob("*") if p.suffix in (".py", ".md", ".xml")
             and "shared/" + "reference" in p.read_text()]
    assert not cited and "shared/" + "reference" not in (ROOT / "README.md").read_text()


def test_the_readmes_first_snippet_says_what_happens() -> None:
    """README, "The scene": env.step(500) is 2 s of 4 ms physics steps; the empty cup reads all zeros."""
    readme = (ROOT / "README.md").read_text()
    assert "env.step(500)                 # 2 s: physics steps of 4 ms" in readme
    env = TeaEnv(seed=0)
    env.step(500)
    assert env.model.opt.timestep == 0.004 and env.sim_time == pytest.approx(2.0)
    assert env.state() == (0, 0, 0, 0, 0, 0) and env.water_temperature() is None
