"""Draw a tea study's figure again from its results.csv (no fitting): the docs' figures are made so.

    .venv/bin/python scripts/replot.py detection docs/results/detection.csv docs/detection.png
    .venv/bin/python scripts/replot.py adversarial runs/fig8-sim/results.csv docs/fig8_sim.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

from teabot.experiments.replot import STUDIES, replot


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", choices=STUDIES)
    parser.add_argument("results", type=Path, help="a results.csv the study wrote")
    parser.add_argument("out", type=Path, help="the PNG to write")
    args = parser.parse_args()
    replot(args.study, args.results, args.out)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
