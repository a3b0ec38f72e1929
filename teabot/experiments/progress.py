"""Progress of a sweep on stderr: a tqdm bar with an ETA on a terminal, a line every few percent elsewhere.

In CI or under ``nohup`` stderr is a file, where a bar is noise; there a line such as
``adversarial: 120/468 cells (25 %), 0:01:10 elapsed, ETA 0:03:25`` is printed each time
another :data:`STEP_PERCENT` of the cells has finished (and at the end). The ETA is the
mean time per cell finished *in this run* times the cells left (cells resumed from a
journal cost nothing and are not counted in the rate).
"""

from __future__ import annotations

import sys
import time
from typing import IO, Any

STEP_PERCENT = 5


def _clock(seconds: float) -> str:
    seconds = int(round(seconds))
    return f"{seconds // 3600}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"


class ProgressBar:
    """Counts finished cells of ``total``; ``skip(n)`` counts cells that were already done."""

    def __init__(self, total: int, desc: str, stream: IO[str] | None = None, unit: str = "cells") -> None:
        self.total, self.desc, self.unit = total, desc, unit
        self.stream = stream if stream is not None else sys.stderr
        self.done = self._skipped = 0
        self._started = time.perf_counter()
        self._next_line = 0
        self._bar: Any = None
        isatty = getattr(self.stream, "isatty", None)
        if total and callable(isatty) and isatty():
            from tqdm import tqdm

            self._bar = tqdm(total=total, desc=desc, unit=f" {unit}", file=self.stream, leave=False, dynamic_ncols=True)

    def skip(self, n: int) -> None:
        """``n`` cells that a journal already held."""
        if n <= 0:
            return
        self.done += n
        self._skipped += n
        if self._bar is not None:
            self._bar.update(n)
        else:
            self.stream.write(f"{self.desc}: {n} of {self.total} {self.unit} already done (journal)\n")
            self._next_line = self._step_after(self.done)

    def update(self, n: int = 1) -> None:
        self.done += n
        if self._bar is not None:
            self._bar.update(n)
        elif self.done >= self._next_line or self.done >= self.total:
            self.stream.write(self.line() + "\n")
            self.stream.flush()
            self._next_line = self._step_after(self.done)

    def _step_after(self, done: int) -> int:
        step = max(1, -(-self.total * STEP_PERCENT // 100))
        return (done // step + 1) * step

    def line(self) -> str:
        elapsed = time.perf_counter() - self._started
        ran = self.done - self._skipped
        percent = 100 * self.done // self.total if self.total else 100
        eta = _clock(elapsed / ran * (self.total - self.done)) if ran else "?"
        return f"{self.desc}: {self.done}/{self.total} {self.unit} ({percent} %), {_clock(elapsed)} elapsed, ETA {eta}"

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> "ProgressBar":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()
