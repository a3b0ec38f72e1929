"""What the tests of the study commands check alike: bad arguments are one line, exit 2, nothing written."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any, Sequence

from teabot.cli import main


def read_rows(path: Path) -> list[dict[str, str]]:
    """A ``results.csv`` as the reader sees it: one dict of strings per row."""
    with path.open() as handle:
        return list(csv.DictReader(handle))


def exits_2_with_nothing_written(capsys: Any, out: Path, command: Sequence[str], message: str) -> None:
    """``teabot *command --out OUT`` exits 2 with ``message`` in one line on stderr, and ``OUT`` never appears."""
    assert main([*command, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err
    assert not out.exists()
