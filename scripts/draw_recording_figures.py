"""The README's two pictures of a recording, drawn from the data in the ``.rrd`` (read back
with :mod:`teabot.recording.reader`), so that they can be regenerated:

- ``recording_trails.png``: where the hands went in the two pours — the TCP trail of the
  pouring hand over each pour action (``world/tcp/<side>/trail`` at the action's end),
  coloured by time, with the goals of its Cartesian moves (``world/tcp/<side>/waypoints``),
  the finger contacts that held the container (``world/contacts/fingers``) and the cup,
  from above and from the side;
- ``recording_policy.png``: π(a | s) at each closed-loop decision (``decisions/policy``),
  the chosen action (``decisions/chosen``) in green, the state (``decisions/log``) above it.

Usage: ``MUJOCO_GL=egl .venv/bin/python scripts/draw_recording_figures.py [--recording
episode.rrd] [--out docs]``; without ``--recording`` it runs ``teabot run --seed 0`` into a
temporary folder first.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import re
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")

from tasks.task import ACTIONS  # noqa: E402
from teabot.recording.reader import entity_values  # noqa: E402

POURS = (("add_water", "right", "kettle"), ("add_milk", "left", "milk_jug"))


def action_spans(path: Path) -> list[tuple[str, float, float]]:
    """(action, start, end) of every executed action, from the ``action/current`` lane."""
    changes = [(t, value[0]) for t, value in entity_values(path, "/action/current", "StateChange:state")]
    return [(action, t, changes[i + 1][0]) for i, (t, action) in enumerate(changes[:-1]) if action != "idle"]


def latest(rows: list[tuple[float | None, Any]], t: float) -> Any:
    return [value for time, value in rows if time is not None and time <= t + 1e-9][-1]


def draw_trails(path: Path, out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    spans = action_spans(path)
    figure, axes = plt.subplots(2, 2, figsize=(10, 7.5), constrained_layout=True)
    cup = np.asarray(entity_values(path, "/world/cup", "Transform3D:translation")[0][1][0])
    for column, (action, side, container) in enumerate(POURS):
        _, start, end = next(span for span in spans if span[0] == action)
        # The trail grows over the action: its longest strip is the whole of it (logged at the end).
        strips = [np.asarray(v[0]) for t, v in entity_values(path, f"/world/tcp/{side}/trail", "LineStrips3D:strips")
                  if start < t <= end]
        strip = max(strips, key=len)
        goals = np.asarray(max((v for t, v in entity_values(path, f"/world/tcp/{side}/waypoints", "Points3D:positions")
                                if start < t <= end), key=len)).reshape(-1, 3)
        held = [np.asarray(p) for t, p in entity_values(path, "/world/contacts/fingers", "Points3D:positions")
                if start <= t <= end and len(p)]
        contacts = np.concatenate(held)[::4] if held else np.zeros((0, 3))
        origin = np.asarray(latest(entity_values(path, f"/world/{container}", "Transform3D:translation"), start)[0])
        when = np.linspace(start, end, len(strip))
        for row, (i, j, names) in enumerate(((0, 1, ("x (m)", "y (m)")), (0, 2, ("x (m)", "z (m)")))):
            ax = axes[row, column]
            ax.scatter(contacts[:, i], contacts[:, j], s=3, color="#FB8C00", alpha=0.12, label="finger contacts (every 4th)")
            trail = ax.scatter(strip[:, i], strip[:, j], c=when, cmap="viridis", s=6, label="TCP trail")
            ax.plot(strip[:, i], strip[:, j], color="#607D8B", linewidth=0.5)
            if len(goals):
                ax.scatter(goals[:, i], goals[:, j], marker="x", s=40, color="#D32F2F", label="move goals")
            ax.scatter([cup[i]], [cup[j]], marker="o", s=160, facecolors="none", edgecolors="black", label="cup")
            ax.scatter([origin[i]], [origin[j]], marker="s", s=80, facecolors="none", edgecolors="#455A64",
                       label=f"{container} at the start")
            ax.set_xlabel(names[0])
            ax.set_ylabel(names[1])
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_title(f"{action}, {side} hand, {'from above' if row == 0 else 'from the side'}")
            if row == 0 and column == 0:
                ax.legend(loc="best", fontsize=7)
        figure.colorbar(trail, ax=axes[:, column], label="simulated time (s)", shrink=0.6)
    figure.suptitle("Where the pouring hand went (teabot run --seed 0, read from episode.rrd)")
    target = out / "recording_trails.png"
    figure.savefig(target, dpi=110)
    plt.close(figure)
    return target


def draw_policy(path: Path, out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    bars = [(t, np.asarray(v[0]["buffer"])) for t, v in entity_values(path, "/decisions/policy", "BarChart:values")]
    chosen = [v[0] for _, v in entity_values(path, "/decisions/chosen", "StateChange:state")]
    states = [re.match(r"in (\[[^\]]*\])", v[0]).group(1)  # type: ignore[union-attr]
              for _, v in entity_values(path, "/decisions/log", "TextLog:text") if v[0].startswith("in [")]
    columns = 3
    rows = int(np.ceil(len(bars) / columns))
    figure, axes = plt.subplots(rows, columns, figsize=(11, 3.1 * rows), squeeze=False, constrained_layout=True)
    for k, ((t, pi), action, state) in enumerate(zip(bars, chosen, states)):
        ax = axes[k // columns, k % columns]
        colours = ["#43A047" if a == action else "#90A4AE" for a in ACTIONS]
        ax.bar(range(len(ACTIONS)), pi, color=colours)
        ax.set_xticks(range(len(ACTIONS)), [a.replace("_", "\n") for a in ACTIONS], fontsize=7)
        ax.set_ylim(0, 1)
        ax.set_title(f"t = {t:.1f} s, state {state}\nchosen: {action} (π = {pi[ACTIONS.index(action)]:.2f})",
                     fontsize=9)
    for k in range(len(bars), rows * columns):
        axes[k // columns, k % columns].axis("off")
    axes[0, 0].set_ylabel("π(a | s)")
    figure.suptitle("The policy at each closed-loop decision (teabot run --seed 0, read from episode.rrd)")
    target = out / "recording_policy.png"
    figure.savefig(target, dpi=110)
    plt.close(figure)
    return target


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--recording", type=Path, help="an episode.rrd of teabot run (default: run seed 0 now)")
    parser.add_argument("--out", type=Path, default=Path("docs"), help="folder of the PNGs (default docs)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        recording = args.recording
        if recording is None:
            from teabot.cli import main as teabot

            with contextlib.redirect_stdout(io.StringIO()):
                teabot(["run", "--seed", "0", "--out", tmp])
            recording = Path(tmp) / "episode.rrd"
        for target in (draw_trails(recording, args.out), draw_policy(recording, args.out)):
            print(target)


if __name__ == "__main__":
    main()
