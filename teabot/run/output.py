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
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping, Sequence


class UnwritableFolder(ValueError):
    """An output folder that is not, and cannot be made, a writable folder."""


# The longest file name a folder takes (ext4, tmpfs, most others).
NAME_MAX = 255


def check_names(path: Path, option: str = "--out") -> Path:
    """``path`` unless one of its names is longer than a folder takes (a stat of it would fail)."""
    for part in path.parts:
        if len(os.fsencode(part)) > NAME_MAX:
            raise UnwritableFolder(f"{option} {path}: the name {part[:20]}... is longer than {NAME_MAX} bytes")
    return path


def check_writable_folder(out: Path, option: str = "--out", files: Sequence[str] = ()) -> Path:
    """``out`` if it is, or can be created as, a writable folder into which the named ``files``
    can be written; nothing is left behind.

    Checked before any work, so that a run never does everything and then fails to save it:
    a name too long for a folder, a dangling link, a path through a file, each of ``files``
    existing as something other than a file (a folder called ``report.json``), and writability,
    probed by creating and removing a temporary file in the nearest folder that exists
    (permission bits alone say nothing when running as root).
    """
    check_names(out, option)
    if out.is_symlink() and not out.exists():
        raise UnwritableFolder(f"{option} {out} is a link to nothing ({os.readlink(out)})")
    if out.exists() and not out.is_dir():
        raise UnwritableFolder(f"{option} {out} exists and is not a folder")
    for name in files:
        target = out / name
        if (target.exists() or target.is_symlink()) and not target.is_file():
            raise UnwritableFolder(f"{option} {out}: {target} exists and is not a file")
    existing = out.absolute()
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        raise UnwritableFolder(f"{option} {out}: {existing} is not a folder")
    _probe(existing, f"{option} {out}")
    return out


def check_writable_file(path: Path, option: str = "--out") -> Path:
    """``path`` if a file can be written there: every name at most :data:`NAME_MAX` bytes, not a
    folder (or a link to nothing), in a folder that exists and takes a file (probed, as for folders)."""
    check_names(path, option)
    if path.is_dir():
        raise UnwritableFolder(f"{option} {path} is a folder, not a file")
    if path.is_symlink() and not path.exists():
        raise UnwritableFolder(f"{option} {path} is a link to nothing ({os.readlink(path)})")
    folder = path.parent
    if not folder.is_dir():
        raise UnwritableFolder(f"{option} {path}: folder {folder} does not exist")
    _probe(folder, f"{option} {path}")
    return path


def _probe(folder: Path, what: str) -> None:
    """Create and remove a file in ``folder``: whether it takes one (permission bits say nothing to root)."""
    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".teabot-probe-"):
            pass
    except OSError as exc:
        raise UnwritableFolder(f"{what}: cannot write into {folder} ({exc.strerror})") from None


def _new_temporary(folder: Path, name: str, suffix: str) -> Path:
    """An empty file in ``folder`` with the permissions a plain ``open`` would give it
    (``mkstemp`` makes it private, which a results file should not be)."""
    # a short prefix: the target's own name may be as long as a folder allows
    fd, temporary = tempfile.mkstemp(dir=folder, prefix=".teabot-", suffix=f".partial{suffix}")
    umask = os.umask(0)
    os.umask(umask)
    os.fchmod(fd, 0o666 & ~umask)
    os.close(fd)
    return Path(temporary)


@contextmanager
def writing(target: Path) -> Iterator[None]:
    """Inside: an ``OSError`` (a full disk, EIO, ...) names ``target``, the file the user asked for.

    A failed ``write`` names no file at all, and a failed temporary names a hidden name the
    user never gave; the CLI prints the file this says (exit code 3)."""
    try:
        yield
    except OSError as exc:
        if exc.filename == str(target):
            raise
        raise OSError(exc.errno, exc.strerror or str(exc), str(target)) from exc


def write_atomically(path: Path, write: Callable[[Path], None]) -> None:
    """Call ``write(temporary)`` and rename the result to ``path``.

    The temporary file sits next to ``path`` and keeps its suffix (matplotlib and PIL
    read the format off it); it is removed if ``write`` fails. An ``OSError`` names ``path``.
    """
    with writing(path):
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


VERSIONS_FILE = "versions.json"


def _write_versions(_rows: Any, path: Path) -> None:
    from teabot.versions import versions

    path.write_text(json.dumps(versions(), indent=2) + "\n")


def with_versions(report: Mapping[str, Any]) -> dict[str, Any]:
    """``report`` and the versions it was made with (:func:`teabot.versions.versions`: mujoco,
    mink, rerun-sdk, ...) as its ``versions``."""
    from teabot.versions import versions

    return {**report, "versions": versions()}


def write_report(out: Path, report: Mapping[str, Any]) -> Path:
    """Write ``out/report.json``: :func:`with_versions` of ``report``. Returns the file's path."""
    path = out / "report.json"
    write_json_atomically(path, with_versions(report))
    return path


def write_results(out: Path, rows: Any, writers: Mapping[str, Callable[[Any, Path], None]]) -> list[Path]:
    """Write each ``name: writer(rows, path)`` into ``out``, all staged before any is renamed.

    Either every file of a study appears, or (on a failure while writing) none of them; an
    ``OSError`` names the file being written. ``versions.json`` goes with them: the versions
    the results were made with (:func:`teabot.versions.versions`).
    """
    writers = {**writers, VERSIONS_FILE: _write_versions}
    with writing(out):
        out.mkdir(parents=True, exist_ok=True)
    staged: dict[Path, Path] = {}
    try:
        for name, write in writers.items():
            target = out / name
            with writing(target):
                staged[target] = _new_temporary(out, name, target.suffix)
                write(rows, staged[target])
        placed: list[Path] = []
        try:
            for target, temporary in staged.items():
                with writing(target):
                    os.replace(temporary, target)
                placed.append(target)
        except OSError:  # a rename refused (EIO): take back those already in place, none is left
            for target in placed:
                target.unlink(missing_ok=True)
            raise
    finally:
        for temporary in staged.values():
            temporary.unlink(missing_ok=True)
    return list(staged)


def csv_writer(columns: Sequence[str], *, only: bool = False) -> Callable[[Sequence[Mapping[str, Any]], Path], None]:
    """A writer for :func:`write_results`: the rows as CSV with a header of ``columns``, in that order.

    A row with a key not in ``columns`` is an error, unless ``only``: then the CSV holds just
    ``columns`` of rows that carry more (a sweep's timings, its policy tables)."""

    def write(rows: Sequence[Mapping[str, Any]], path: Path) -> None:
        with path.open("w", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=list(columns), extrasaction="ignore" if only else "raise")
            writer.writeheader()
            writer.writerows(rows)

    return write


# Bytes kept free for a run's report while its recording is written (a report of the default
# study is ~10 kB; one of 10 000 demonstrations ~0.6 MB, beyond this only on an already full disk).
RESERVE_BYTES = 256 * 1024
RESERVE_NAME = ".teabot-reserve"

# What a run or an execution writes into its folder: a folder holds the files of one run.
RUN_FILES: tuple[str, ...] = ("report.json", "episode.rrd", "episode.rrd.partial", RESERVE_NAME)


class SpaceReserve:
    """A file of :data:`RESERVE_BYTES` zeros that keeps room on the disk for the report.

    A recording that fills the disk (ENOSPC) would leave no room for ``report.json``, the one
    file that says what happened; so a run claims the room first (before any work: a disk
    already full fails here, at once, exit 3) and gives it back with :meth:`release` just
    before it writes the report."""

    def __init__(self, folder: Path, size: int = RESERVE_BYTES) -> None:
        self.path = folder / RESERVE_NAME
        with writing(folder / "report.json"):  # what it is for: the message names the report
            try:
                with self.path.open("wb") as handle:
                    handle.write(bytes(size))
                    handle.flush()
                    os.fsync(handle.fileno())
            except BaseException:
                self.path.unlink(missing_ok=True)
                raise

    def release(self) -> None:
        """Give the room back (idempotent)."""
        self.path.unlink(missing_ok=True)


def clear_previous_run(folder: Path) -> None:
    """Remove the files of an earlier run from ``folder`` as a new one starts, so that an
    interrupted run never leaves its partial recording beside another run's report."""
    for name in RUN_FILES:
        (folder / name).unlink(missing_ok=True)
