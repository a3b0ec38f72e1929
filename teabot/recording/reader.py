"""Reading a recording back: what a ``.rrd`` file holds."""

from __future__ import annotations

import functools
import os
from pathlib import Path
from typing import Any


def _chunks(path: str | os.PathLike[str]) -> list[Any]:
    """The recording's chunks, decoded once per file version (a test or a figure asks many questions of one file)."""
    resolved = Path(path).resolve()
    stat = resolved.stat()
    return _decoded(str(resolved), stat.st_mtime_ns, stat.st_size)


@functools.lru_cache(maxsize=4)
def _decoded(path: str, mtime_ns: int, size: int) -> list[Any]:
    from rerun.chunk import RrdReader

    return list(RrdReader(path).store().stream())


def recording_summary(path: str | os.PathLike[str]) -> dict[str, dict[str, int]]:
    """What a ``.rrd`` file holds, read back with the SDK: entity path -> component -> rows.

    Only the recording is summarised, not the blueprint that comes with it.
    """
    summary: dict[str, dict[str, int]] = {}
    for chunk in _chunks(path):
        components = summary.setdefault(chunk.entity_path, {})
        for column in chunk.to_record_batch().schema.names:
            if ":" in column:  # archetype components are named "Archetype:field"; time columns are not
                components[column] = components.get(column, 0) + chunk.num_rows
    return summary


def entity_values(path: str | os.PathLike[str], entity: str, component: str) -> list[tuple[float | None, Any]]:
    """Every value of ``component`` (e.g. ``"Points3D:positions"``) logged to ``entity``
    (e.g. ``"/world/contacts/fingers"``), as ``(sim_time in s, or None when static, value)`` in
    time order; a value is what Arrow makes of one row (a list of the row's instances)."""
    rows: list[tuple[float | None, Any]] = []
    for chunk in _chunks(path):
        if chunk.entity_path != entity:
            continue
        batch = chunk.to_record_batch()
        if component not in batch.schema.names:
            continue
        times = batch.column("sim_time").to_pylist() if "sim_time" in batch.schema.names else [None] * batch.num_rows
        for time, value in zip(times, batch.column(component).to_pylist()):
            if value is not None:
                rows.append((None if time is None else time.total_seconds(), value))
    return sorted(rows, key=lambda row: -1.0 if row[0] is None else row[0])


def recording_properties(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The recording's name and its ``run`` properties (:mod:`teabot.recording.identity`), read back."""
    found: dict[str, Any] = {}
    for chunk in _chunks(path):
        if not chunk.entity_path.startswith("/__properties"):
            continue
        batch = chunk.to_record_batch()
        for column in batch.schema.names:
            values = [v for v in batch.column(column).to_pylist() if v]
            if values and column != "rerun.controls.RowId":
                found["name" if column == "RecordingInfo:name" else column] = values[-1][0]
    return found
