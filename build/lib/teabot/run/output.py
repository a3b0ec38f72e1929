"""Writing results safely: output folders checked before any work, files that appear whole.

Every command that writes files validates its output folder first (a bad one is an
:class:`UnwritableFolder`, which the CLI reports as bad input, exit 2, with nothing
written) and writes each file
under a temporary name in the same folder, renamed into place when complete, so that a
crash or an interrupt never leaves half a file behind.
"""

from __future__ import annotations

import csv
import json
import os
import tempfile
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence



class UnwritableFolder(ValueError):
    """An output folder that is not, and cannot be made, a writable folder."""


def check_writable_folder(out: Path, option: str = "--out") -> Path:
    """``out`` if it is, or can be created as, a writable folder; nothing is left behind.

    Writability is probed by creating and removing a temporary file in the nearest folder
    that exists (permission bits alone say nothing when running as root).
    """
    if out.exists() and not out.is_dir():
        raise UnwritableFolder(f"{option} {out} exists and is not a folder")
    existing = out.absolute()
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        raise UnwritableFolder(f"{option} {out}: {existing} is not a folder")
    try:
        with tempfile.NamedTemporaryFile(dir=existing, prefix=".teabot-probe-"):
            pass
    except OSError as exc:
        raise UnwritableFolder(f"{option} {out}: cannot write into {existing} ({exc.strerror})") from None
    return out


def _new_temporary(folder: Path, name: str, suffix: str) -> Path:
    """An empty file in ``folder`` with the permissions a plain ``open`` would give it
    (``mkstemp`` makes it private, which a results file should not be)."""
    fd, temporary = tempfile.mkstemp(dir=folder, prefix=f".{name}.", suffix=f".partial{suffix}")
    umask = os.umask(0)
    os.umask(umask)
    os.fchmod(fd, 0o666 & ~umask)
    os.close(fd)
    return Path(temporary)


def write_atomically(path: Path, write: Callable[[Path], None]) -> None:
    """Call ``write(temporary)`` and rename the result to ``path``.

    The temporary file sits next to ``path`` and keeps its suffix (matplotlib and PIL
    read the format off it); it is removed if ``write`` fails.
    """
    temporary = _new_temporary(path.parent, path.name, path.suffix)
    try:
        write(temporary)
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)


def write_json_atomically(path: Path, payload: Mapping[str, Any]) -> None:
    """Write ``payload`` as indented JSON to ``path`` through a temporary file."""

    def dump(temporary: Path) -> None:
        temporary.write_text(json.dumps(payload, indent=2) + "\n")

    write_atomically(path, dump)


def write_results(out: Path, rows: Any, writers: Mapping[str, Callable[[Any, Path], None]]) -> list[Path]:
    """Write each ``name: writer(rows, path)`` into ``out``, all staged before any is renamed.

    Either every file of a study appears, or (on a failure while writing) none of them.
    """
    out.mkdir(parents=True, exist_ok=True)
    staged: dict[Path, Path] = {}
    try:
        for name, write in writers.items():
            target = out / name
            staged[target] = _new_temporary(out, name, target.suffix)
            write(rows, staged[target])
        for target, temporary in staged.items():
            os.replace(temporary, target)
    finally:
        for temporary in staged.values():
            temporary.unlink(missing_ok=True)
    return list(staged)


def csv_writer(columns: Sequence[str]) -> Callable[[Sequence[Mapping[str, Any]], Path], None]:
    """A writer for :func:`write_results`: the rows as CSV with a header of ``columns``, in that order."""

    def write(rows: Sequence[Mapping[str, Any]], path: Path) -> None:
        with path.open("w", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=list(columns))
            writer.writeheader()
            writer.writerows(rows)

    return write
