"""The README's Fig. 8 table from a ``teabot experiment adversarial`` results.csv, symbolic or with the robot.

Per spread and learner, at each k shown: per-step accuracy / P(correct action) / plans that make
tea in the symbolic model / (with ``--source sim``: teas the robot made closed-loop /) recall, in %,
the mean over seeds at one hesitation rate. With the robot in the loop the labels are what the
physics did, so a correct trial whose primitive failed counts as a wrong demonstration, and
``tea`` can fall below ``plan`` where a primitive fails while a correct plan is executed.

    .venv/bin/python scripts/fig8_table.py runs/fig8-sim/results.csv [--hesitation 0.2] [--k 0,6,12,18,24,30]
"""

from __future__ import annotations

import argparse
import csv
import math
import statistics
from pathlib import Path


def _percent(rows: list[dict], column: str) -> str:
    values = [float(row[column]) for row in rows if not math.isnan(float(row[column]))]
    return f"{100 * statistics.mean(values):.0f}" if values else "–"


def table(rows: list[dict], hesitation: float, ks: list[int]) -> str:
    sim = "tea_made" in rows[0]
    columns = ["accuracy", "expected_accuracy", "plan_ok", *(["tea_made"] if sim else []), "recall"]
    lines = [f"| spread | learner | {' | '.join(f'k = {k}' if i == 0 else str(k) for i, k in enumerate(ks))} |",
             "|---|---|" + "---|" * len(ks)]
    chosen = [row for row in rows if float(row["hesitation"]) == hesitation]
    for spread in dict.fromkeys(row["spread"] for row in chosen):
        for n, learner in enumerate(dict.fromkeys(row["learner"] for row in chosen)):
            cells = []
            for k in ks:
                at = [row for row in chosen if row["spread"] == spread and row["learner"] == learner
                      and int(row["n_adversarial"]) == k]
                cells.append("/".join(_percent(at, column) for column in columns) if at else "")
            lines.append(f"| {spread if n == 0 else ''} | {learner} | {' | '.join(cells)} |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", type=Path)
    parser.add_argument("--hesitation", type=float, default=0.2)
    parser.add_argument("--k", default="0,6,12,18,24,30")
    args = parser.parse_args()
    with args.results.open() as handle:
        rows = list(csv.DictReader(handle))
    print(table(rows, args.hesitation, [int(k) for k in args.k.split(",")]))


if __name__ == "__main__":
    main()
