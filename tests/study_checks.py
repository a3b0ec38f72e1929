"""What the tests of the study commands read alike: a ``results.csv``."""

from __future__ import annotations

import csv
from pathlib import Path


def read_rows(path: Path) -> list[dict[str, str]]:
    """A ``results.csv`` as the reader sees it: one dict of strings per row."""
    with path.open() as handle:
        return list(csv.DictReader(handle))
