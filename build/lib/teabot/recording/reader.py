"""Reading a recording back: what a ``.rrd`` file holds."""

from __future__ import annotations

import os


def recording_summary(path: str | os.PathLike[str]) -> dict[str, dict[str, int]]:
    """What a ``.rrd`` file holds, read back with the SDK: entity path -> component -> rows.

    Only the recording is summarised, not the blueprint that comes with it.
    """
    from rerun.chunk import RrdReader

    summary: dict[str, dict[str, int]] = {}
    for chunk in RrdReader(path).store().stream():
        components = summary.setdefault(chunk.entity_path, {})
        for column in chunk.to_record_batch().schema.names:
            if ":" in column:  # archetype components are named "Archetype:field"; time columns are not
                components[column] = components.get(column, 0) + chunk.num_rows
    return summary
