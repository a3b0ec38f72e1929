"""Turn CaptainCook4D's step annotations into a recordings file (:mod:`tasks.procedures.recordings`).

CaptainCook4D (Peddi et al., NeurIPS 2024 Datasets and Benchmarks; annotations under Apache-2.0 at
https://github.com/CaptainCook4D/annotations) films people cooking 24 recipes and annotates every
recording step by step: when each step started, and its errors. This reads its
``annotation_csv/error_annotations.csv`` (one row per recording and recipe step) and writes one row
per recording: the steps taken in the order they started (a step without a start time was not
taken), ``wrong`` = 1 when a step is annotated "Missing Step" or "Order Error" (the mistakes the
order of the steps can show; preparation, measurement, timing, technique and temperature errors
cannot be seen in it), and ``kinds`` (``missing``, ``order``). ``docs/data/captaincook4d.csv`` is
this script's output (with its attribution in ``docs/data/NOTICE.txt``)::

    python scripts/captaincook4d.py annotations/annotation_csv/error_annotations.csv docs/data/captaincook4d.csv
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tasks.procedures.recordings import Recording, write_recordings  # noqa: E402

NEEDED = ("recording_id", "step_id", "start_time", "Order Error", "Missing Step")


def _start(text: str) -> float | None:
    """The step's start time, ``None`` when it was not taken (``None`` or a negative time)."""
    try:
        value = float(text)
    except ValueError:
        return None
    return value if value >= 0 else None


def convert(source: Path) -> list[Recording]:
    """The recordings of an ``error_annotations.csv``, in the order they first appear."""
    with open(source, newline="", encoding="utf-8") as handle:
        rows = csv.reader(handle)
        header = next(rows)
        missing = [name for name in NEEDED if name not in header]
        if missing:
            raise SystemExit(f"{source}: not CaptainCook4D's error annotations (no column {', '.join(missing)})")
        column = {name: header.index(name) for name in NEEDED}  # the first of equal names
        taken: dict[str, list[tuple[float, int, str]]] = {}
        kinds: dict[str, set[str]] = {}
        for number, row in enumerate(rows):
            recording = row[column["recording_id"]]
            steps = taken.setdefault(recording, [])
            flags = kinds.setdefault(recording, set())
            start = _start(row[column["start_time"]])
            if start is not None:
                steps.append((start, number, row[column["step_id"]]))
            if row[column["Order Error"]].strip() == "1":
                flags.add("order")
            if row[column["Missing Step"]].strip() == "1":
                flags.add("missing")
    return [Recording(recording, recording.split("_")[0], tuple(step for *_, step in sorted(steps)),
                      bool(kinds[recording]), tuple(sorted(kinds[recording])))
            for recording, steps in taken.items() if steps]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("source", type=Path, help="CaptainCook4D's annotation_csv/error_annotations.csv")
    parser.add_argument("out", type=Path, help="the recordings file to write")
    args = parser.parse_args()
    recordings = convert(args.source)
    write_recordings(args.out, recordings)
    wrong = sum(r.wrong for r in recordings)
    print(f"{len(recordings)} recordings of {len({r.activity for r in recordings})} activities, {wrong} wrong "
          f"-> {args.out}")


if __name__ == "__main__":
    main()
