"""Recorded procedures: real people's step sequences, labelled, read from a CSV file.

A recordings file holds one recording per row, with a header naming at least these columns:

* ``recording_id`` — unique in the file, without spaces;
* ``activity`` — the procedure recorded (the recordings of one activity form one study);
* ``steps`` — the steps in the order they were taken, separated by spaces (any names without
  spaces; a step may appear more than once);
* ``wrong`` (optional: recordings nobody labelled) — ``1`` if the recording is a wrong way to do
  the activity, ``0`` if not, empty if not known;
* ``kinds`` (optional) — what makes it wrong, names separated by spaces (e.g. ``missing order``).

Each activity becomes a :class:`RecordedStudy`: its steps numbered in sorted order of their names,
and every recording turned into what :mod:`learners` reads, one bit per step ("done so far"),
exactly as a generated procedure (:func:`tasks.procedures.done_so_far`). The reader is strict: a missing or
unreadable file, a missing column, an empty step list, a duplicate id, a label that is not 0/1 (or empty), or an
empty file raises :class:`RecordingsError` naming the file, the line and the problem, and nothing is returned.
"""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass

import numpy as np

from tasks.procedures.study import done_so_far

REQUIRED_COLUMNS: tuple[str, ...] = ("recording_id", "activity", "steps")
OPTIONAL_COLUMNS: tuple[str, ...] = ("wrong", "kinds")
MAX_RECORDING_STEPS = 10_000


class RecordingsError(ValueError):
    """A recordings file that cannot be read: ``path:line: problem``."""

    def __init__(self, path: str | os.PathLike[str], line: int, problem: str) -> None:
        self.path, self.line, self.problem = str(path), line, problem
        super().__init__(f"{self.path}:{line}: {problem}")


@dataclass(frozen=True)
class Recording:
    """One recorded attempt: ``steps`` (names, in the order taken), ``wrong`` (``None``: not
    labelled), ``kinds`` (what makes it wrong)."""

    id: str
    activity: str
    steps: tuple[str, ...]
    wrong: bool | None
    kinds: tuple[str, ...] = ()


@dataclass(frozen=True)
class RecordedStudy:
    """The recordings of one activity; ``step_names[s]`` is step s of the arrays."""

    activity: str
    step_names: tuple[str, ...]
    recordings: tuple[Recording, ...]

    @property
    def n_steps(self) -> int:
        return len(self.step_names)

    @property
    def labelled(self) -> bool:
        """Whether every recording says whether it is wrong."""
        return all(r.wrong is not None for r in self.recordings)

    @property
    def wrong(self) -> np.ndarray:
        """(D,) bool: which recordings are wrong; ``ValueError`` when some are not labelled."""
        if not self.labelled:
            raise ValueError(f"activity {self.activity!r}: not every recording is labelled (wrong 0 or 1)")
        return np.array([r.wrong for r in self.recordings], dtype=bool)

    def arrays(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Per recording, ``(states (T + 1, n), actions (T,))`` as :mod:`learners` reads them."""
        index = {name: s for s, name in enumerate(self.step_names)}
        out = []
        for recording in self.recordings:
            steps = [index[name] for name in recording.steps]
            out.append((done_so_far(steps, self.n_steps), np.asarray(steps, dtype=int)))
        return out


def _row(path: str, line: int, row: dict[str, str | None], seen: set[str]) -> Recording:
    values = {column: (row.get(column) or "").strip() for column in (*REQUIRED_COLUMNS, *OPTIONAL_COLUMNS)}
    if None in row:  # csv puts surplus fields under the None key
        raise RecordingsError(path, line, "more fields than the header names")
    if not values["recording_id"]:
        raise RecordingsError(path, line, "recording_id is empty")
    if len(values["recording_id"].split()) > 1:
        raise RecordingsError(path, line, f"recording_id {values['recording_id']!r} has spaces")
    if values["recording_id"] in seen:
        raise RecordingsError(path, line, f"duplicate recording_id {values['recording_id']!r}")
    if not values["activity"]:
        raise RecordingsError(path, line, "activity is empty")
    steps = tuple(values["steps"].split())
    if not steps:
        raise RecordingsError(path, line, "steps is empty (a recording takes at least one step)")
    if len(steps) > MAX_RECORDING_STEPS:
        raise RecordingsError(path, line, f"more than {MAX_RECORDING_STEPS} steps")
    if values["wrong"] not in ("0", "1", ""):
        raise RecordingsError(path, line, f"wrong must be 0, 1 or empty (not known), got {values['wrong']!r}")
    seen.add(values["recording_id"])
    wrong = None if values["wrong"] == "" else values["wrong"] == "1"
    return Recording(values["recording_id"], values["activity"], steps, wrong, tuple(values["kinds"].split()))


def read_recordings(path: str | os.PathLike[str]) -> list[RecordedStudy]:
    """The studies of a recordings file (see the module docstring), one per activity, in the order
    the activities first appear; :class:`RecordingsError` for a file that is not one."""
    name = str(path)
    try:
        with open(path, newline="", encoding="utf-8") as handle:
            reader = csv.DictReader(handle)
            missing = [c for c in REQUIRED_COLUMNS if c not in (reader.fieldnames or [])]
            if missing:
                raise RecordingsError(name, 1, f"the header lacks {', '.join(missing)} (needs {', '.join(REQUIRED_COLUMNS)})")
            seen: set[str] = set()
            recordings = [_row(name, reader.line_num, row, seen) for row in reader]
    except FileNotFoundError:
        raise RecordingsError(name, 0, "no such file") from None
    except IsADirectoryError:
        raise RecordingsError(name, 0, "not a file (a folder)") from None
    except UnicodeDecodeError as error:
        raise RecordingsError(name, 0, f"not UTF-8 text ({error.reason})") from None
    except csv.Error as error:
        raise RecordingsError(name, 0, f"not CSV ({error})") from None
    if not recordings:
        raise RecordingsError(name, 1, "no recordings (an empty study)")
    activities: dict[str, list[Recording]] = {}
    for recording in recordings:
        activities.setdefault(recording.activity, []).append(recording)
    return [RecordedStudy(activity, tuple(sorted({s for r in group for s in r.steps})), tuple(group))
            for activity, group in activities.items()]


def write_recordings(path: str | os.PathLike[str], recordings: list[Recording]) -> None:
    """``recordings`` as a recordings file (kinds included), rows in the given order."""
    with open(path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow([*REQUIRED_COLUMNS, *OPTIONAL_COLUMNS])
        for r in recordings:
            label = "" if r.wrong is None else int(r.wrong)
            writer.writerow([r.id, r.activity, " ".join(r.steps), label, " ".join(r.kinds)])
