"""Episodes before and after a change: the same seeds must give bit-identical runs.

For each seed it runs

- ``run``: the ``teabot run`` pipeline without the recording (the symbolic study of
  3 participants x 12 trials with 12 adversarial, R-MaxEnt trusting 24, the plan, the
  closed-loop episode on ``TeaEnv(seed)``);
- ``execute``: the six actions of a correct order on ``TeaEnv(seed)`` with motion noise 1,
  as ``teabot execute --noise 1`` runs them;

and records every report (timings left out) and a SHA-256 of the final simulation state
(``time``, ``qpos``, ``qvel``, ``act``, ``ctrl``, ``eq_active``, the kettle's and the
particles' temperatures, the stirring angle). The JSON it writes can be compared with a
saved one: any difference is printed and the exit code is 1.

Bit-identity holds for one set of versions: the JSON records them (``versions``: mujoco,
mink, numpy, ...), and a comparison across two MuJoCo releases says so before its
differences (4.1.0 and 4.2.0 give different episodes of the same seed: contact and
integrator details differ in the last digits, and the episodes diverge from there).

    .venv/bin/python scripts/compare_episodes.py --out /tmp/now.json [--seeds 0,1,2] [--against base.json]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

EPISODE = ("switch_kettle", "add_teabag", "add_water", "add_milk", "add_sugar", "stir")


def sim_hash(env: Any) -> str:
    """SHA-256 of everything the physics and the env's own models hold at the end."""
    digest = hashlib.sha256()
    for array in (
        np.asarray([env.data.time]), env.data.qpos, env.data.qvel, env.data.act, env.data.ctrl,
        env.data.eq_active.astype(np.float64), np.asarray([env.kettle.temperature_, float(env.kettle.on_)]),
        env.water_temperatures.temperatures_, np.asarray([env.stir.angle_, float(env.stir.stirred_)]),
    ):
        digest.update(np.ascontiguousarray(array, dtype=np.float64).tobytes())
    return digest.hexdigest()


def run_pipeline(seed: int) -> dict[str, Any]:
    """``teabot run --seed S --adversarial 12 --trusted 24 --no-record`` as a function, with its
    final simulation state. (The baseline of the tree before the restructure, which had no
    ``run_tea``, was taken with the same stages called from its ``teabot.commands.run``.)"""
    from teabot import TeaEnv
    from teabot.run.pipeline import RunConfig, run_tea

    envs: list[Any] = []
    original_init = TeaEnv.__init__

    def capturing_init(self: Any, *args: Any, **kwargs: Any) -> None:
        original_init(self, *args, **kwargs)
        envs.append(self)

    TeaEnv.__init__ = capturing_init  # type: ignore[method-assign]
    try:
        result = run_tea(RunConfig(seed=seed, adversarial=12, trusted=24, record=False, out=None), echo=None)
    finally:
        TeaEnv.__init__ = original_init  # type: ignore[method-assign]
    report = {k: v for k, v in result.report.items() if k not in ("timings", "recording", "versions")}  # versions: top level
    return {"report": report, "sim_hash": sim_hash(envs[-1])}


def run_execute(seed: int) -> dict[str, Any]:
    """``teabot execute --actions <the six> --seed S --noise 1`` without files."""
    from teabot import TeaEnv
    from teabot.primitives import Robot

    env = TeaEnv(seed=seed)
    robot = Robot(env)
    executed = []
    for action in EPISODE:
        outcome = robot.execute(action, noise=1.0)
        executed.append({"action": action, **outcome.to_dict()})
    return {
        "executed": executed,
        "final_state": list(env.state()),
        "water_temperature": env.water_temperature(),
        "sim_hash": sim_hash(env),
    }


def differences(base: Any, now: Any, where: str = "") -> list[str]:
    if isinstance(base, dict) and isinstance(now, dict):
        out = []
        for key in sorted(set(base) | set(now)):
            if key not in base or key not in now:
                out.append(f"{where}/{key}: only in {'now' if key in now else 'base'}")
            else:
                out.extend(differences(base[key], now[key], f"{where}/{key}"))
        return out
    if isinstance(base, list) and isinstance(now, list) and len(base) == len(now):
        return [d for i, (b, n) in enumerate(zip(base, now)) for d in differences(b, n, f"{where}[{i}]")]
    return [] if base == now else [f"{where}: {base!r} != {now!r}"]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0,1,2")
    parser.add_argument("--out", type=Path, required=True, help="where to write this tree's JSON")
    parser.add_argument("--against", type=Path, default=None, help="a saved JSON to compare with")
    args = parser.parse_args()
    os.environ.setdefault("MUJOCO_GL", "egl")
    from teabot.versions import versions

    result: dict[str, Any] = {"versions": versions()}
    for seed in (int(s) for s in args.seeds.split(",")):
        result[f"seed {seed}"] = {"run": run_pipeline(seed), "execute": run_execute(seed)}
        print(f"seed {seed}: run {result[f'seed {seed}']['run']['sim_hash'][:16]}, "
              f"execute {result[f'seed {seed}']['execute']['sim_hash'][:16]}", flush=True)
    args.out.write_text(json.dumps(result, indent=1, sort_keys=True) + "\n")
    if args.against is None:
        return 0
    base = json.loads(args.against.read_text())
    base_mujoco, now_mujoco = base.get("versions", {}).get("mujoco", "unknown"), result["versions"]["mujoco"]
    if base_mujoco != now_mujoco:
        print(f"NOTE: base ran on MuJoCo {base_mujoco}, this tree on {now_mujoco}: bit-identity holds within one release")
    found = differences(base, json.loads(args.out.read_text()))
    for line in found:
        print("DIFFERENT", line)
    print("identical" if not found else f"{len(found)} differences")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
