"""A sweep's journal: every finished cell, one JSON line each, on disk as soon as it finishes.

``journal.jsonl`` in the sweep's ``--out`` folder: a header line naming the experiment and
its parameters, then ``{"cell": key, "result": ...}`` per finished cell, each line written
whole, flushed and ``fsync`` ed before the sweep goes on (a kill loses at most the cells
still running). ``--resume`` reads it and runs only the cells it lacks; the results it
holds are the JSON the engines return too (:func:`teabot.experiments.cells.run_cells`), so
a resumed sweep writes the same bytes as an uninterrupted one. Once the final files are
written the journal is removed.

Refused, and never overwritten: a journal of another sweep (another experiment or other
parameters: :class:`ForeignJournal`), a line that is not a complete journal entry
(:class:`CorruptJournal`, naming the line), and, without ``--resume``, any journal (an
unfinished sweep whose work would be lost: :class:`UnfinishedJournal`). The one thing a
resume removes is a last line without its newline: every entry is written with its newline
in one ``write``, so that is an append a kill cut short, and it held no complete cell.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Mapping

from teabot.run.output import writing

FORMAT = "teabot-journal/1"
NAME = "journal.jsonl"


class JournalError(ValueError):
    """A journal that cannot be used; the file is left as it is."""


class ForeignJournal(JournalError):
    """The journal belongs to another sweep (another experiment or other parameters)."""


class CorruptJournal(JournalError):
    """A line of the journal is not a complete entry (``FILE:LINE: problem``)."""


class UnfinishedJournal(JournalError):
    """A journal exists and ``--resume`` was not given."""


def _canonical(value: Any) -> Any:
    """``value`` as JSON gives it back (tuples become lists), to compare parameters."""
    return json.loads(json.dumps(value))


class Journal:
    """The journal of one sweep in ``folder``; ``finished`` maps each journaled cell key to its result."""

    def __init__(self, folder: Path, experiment: str, params: Mapping[str, Any], resume: bool = False) -> None:
        self.path = folder / NAME
        self.header = {"format": FORMAT, "experiment": experiment, "params": _canonical(dict(params))}
        self.finished: dict[tuple, Any] = {}
        self._handle: Any = None
        self._torn_at: int | None = None
        if self.path.exists() or self.path.is_symlink():
            if not resume:
                raise UnfinishedJournal(f"{self.path} holds an unfinished sweep: --resume continues it "
                                        "(same parameters), or remove it to start again")
            self._read()

    @property
    def resumed(self) -> int:
        return len(self.finished)

    def _read(self) -> None:
        try:
            data = self.path.read_bytes()
        except OSError as exc:
            raise JournalError(f"{self.path}: cannot read it ({exc.strerror})") from None
        lines = data.split(b"\n")
        torn = lines.pop()  # after the last newline: empty, or an append the kill interrupted
        if torn and lines:
            self._torn_at = len(data) - len(torn)  # dropped when appending resumes: it holds no whole entry
        elif torn:
            raise CorruptJournal(f"{self.path}:1: no complete header line")
        for number, line in enumerate(lines, start=1):
            try:
                entry = json.loads(line)
            except (ValueError, UnicodeDecodeError) as exc:
                raise CorruptJournal(f"{self.path}:{number}: not JSON ({exc})") from None
            if number == 1:
                self._check_header(entry)
                continue
            if not (isinstance(entry, dict) and set(entry) == {"cell", "result"} and isinstance(entry["cell"], list)):
                raise CorruptJournal(f"{self.path}:{number}: not a journal entry (keys cell and result)")
            self.finished[tuple(entry["cell"])] = entry["result"]
        if not lines:
            raise CorruptJournal(f"{self.path}:1: empty, no header")

    def _check_header(self, entry: Any) -> None:
        if not (isinstance(entry, dict) and entry.get("format") == FORMAT):
            raise CorruptJournal(f"{self.path}:1: not a {FORMAT} header")
        if entry.get("experiment") != self.header["experiment"]:
            raise ForeignJournal(f"{self.path} is the journal of a {entry.get('experiment')!r} sweep, "
                                 f"not of this {self.header['experiment']!r} one")
        theirs, ours = entry.get("params") or {}, self.header["params"]
        differ = sorted(name for name in set(theirs) | set(ours) if theirs.get(name) != ours.get(name))
        if differ:
            shown = ", ".join(f"{name} {theirs.get(name)!r} there, {ours.get(name)!r} here" for name in differ[:3])
            raise ForeignJournal(f"{self.path} is the journal of another sweep ({shown}); "
                                 "--resume needs the same parameters")

    def open(self) -> "Journal":
        """Start appending (writing the header of a new journal)."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        new = not self.path.exists()
        if self._torn_at is not None:  # the line a kill cut short (no newline): its cell runs again
            os.truncate(self.path, self._torn_at)
            self._torn_at = None
        self._handle = self.path.open("ab")
        if new:
            self._write(self.header)
        return self

    def append(self, key: tuple, result: Any) -> None:
        """One finished cell, on disk (flushed and fsync'ed) before this returns."""
        self.finished[tuple(key)] = result
        self._write({"cell": list(key), "result": result})

    def _write(self, entry: Mapping[str, Any]) -> None:
        with writing(self.path):  # a full disk names the journal (exit 3), not a bare errno
            self._handle.write(json.dumps(entry, separators=(",", ":")).encode() + b"\n")
            self._handle.flush()
            os.fsync(self._handle.fileno())

    def close(self) -> None:
        if self._handle is not None:
            self._handle.close()
            self._handle = None

    def remove(self) -> None:
        """Once the sweep's final files are written: nothing is left to resume."""
        self.close()
        self.path.unlink(missing_ok=True)

    def __enter__(self) -> "Journal":
        return self.open()

    def __exit__(self, *exc: Any) -> None:
        self.close()
