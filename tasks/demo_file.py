"""The ``teabot-demo/1`` file: JSON Lines, one demonstration per line.

The writer is canonical: keys in a fixed order (``format, id, participant, label,
source, steps, final_state, meta``), ``meta`` keys sorted, ASCII only, ``\\n`` line
ends. The same demonstrations therefore always give the same bytes, and
``write_demos(read_demos(f))`` reproduces a written file byte for byte.

The reader is strict: a line that is not exactly a demonstration (truncated JSON, a
missing or unknown key, a wrong format tag, a state that is not six 0/1 integers, an
unknown action, a duplicate id, a symbolic demonstration whose states do not follow
the model, a label the correctness predicate contradicts, a blank line, an empty file,
text that is not Unicode, or a line beyond the limits below) raises :class:`DemoFileError`
naming the file, the line and the problem, and nothing of that file is returned. It reads
in time linear in the file's size.

Limits, so that a hostile or broken file is an error and not a crash or a hang:
:data:`MAX_LINE_BYTES` per line, :data:`MAX_NESTING` levels of arrays and objects,
:data:`MAX_STEPS` steps per demonstration.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any, Iterable

from tasks.demonstration import Demonstration, Step
from tasks.task import BITS

FORMAT = "teabot-demo/1"
REQUIRED_KEYS: tuple[str, ...] = ("format", "id", "participant", "label", "source", "steps", "final_state")
OPTIONAL_KEYS: tuple[str, ...] = ("meta",)
STEP_KEYS: frozenset[str] = frozenset({"state", "action"})
MAX_LINE_BYTES = 4 * 1024 * 1024  # a demonstration of MAX_STEPS steps is about 0.6 MB
MAX_NESTING = 64  # a line is nested 3 deep; meta may nest, but not without bound (Python's parser recurses)
MAX_STEPS = 10_000


class DemoFileError(ValueError):
    """A demonstration file that is not valid ``teabot-demo/1``: ``path:line: problem``."""

    def __init__(self, path: str | os.PathLike[str], line: int, problem: str) -> None:
        self.path = str(path)
        self.line = line
        self.problem = problem
        super().__init__(f"{self.path}:{line}: {problem}")


def to_line(demo: Demonstration) -> str:
    """One canonical line (without its ``\\n``); ``ValueError`` if ``meta`` would not read back equal."""
    # A sorted copy of meta, so that key order never depends on how meta was built.
    meta_text = json.dumps(demo.meta, sort_keys=True, ensure_ascii=True, allow_nan=False)
    meta = json.loads(meta_text)
    if meta != demo.meta:
        raise ValueError("it would not read back equal (tuples, non-string keys or non-JSON values)")
    record = {
        "format": FORMAT,
        "id": demo.id,
        "participant": demo.participant,
        "label": demo.label,
        "source": demo.source,
        "steps": [{"state": list(s.state), "action": s.action} for s in demo.steps],
        "final_state": list(demo.final_state),
        "meta": meta,
    }
    return json.dumps(record, ensure_ascii=True)


def write_demos(path: str | os.PathLike[str], demos: Iterable[Demonstration]) -> None:
    """Write ``demos`` to ``path`` atomically: the file appears whole or not at all.

    Raises ``ValueError`` for duplicate ids or a ``meta`` that JSON cannot hold
    exactly (NaN, infinities, non-string keys, objects), and an ``OSError`` naming ``path``
    when the disk refuses it (full, EIO); ``path`` is then untouched.
    """
    demos = list(demos)
    if not demos:
        raise ValueError("no demonstrations to write (an empty file is not a valid demonstration file)")
    seen: set[str] = set()
    lines = []
    for demo in demos:
        if demo.id in seen:
            raise ValueError(f"duplicate id {demo.id!r}")
        seen.add(demo.id)
        try:
            lines.append(to_line(demo))
        except (TypeError, ValueError) as exc:
            raise ValueError(f"demonstration {demo.id!r}: meta is not plain JSON: {exc}") from exc
    target = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=".teabot-", suffix=".tmp")  # short: the name may be long
        umask = os.umask(0)
        os.umask(umask)
        os.fchmod(fd, 0o666 & ~umask)  # mkstemp makes the file private; a study is an ordinary file
        try:
            with os.fdopen(fd, "w", encoding="ascii", newline="\n") as out:
                out.write("\n".join(lines) + "\n")
            os.replace(tmp, target)
        except BaseException:
            os.unlink(tmp)
            raise
    except OSError as exc:  # a full disk, EIO: named by the file asked for, not the temporary (or none)
        if exc.filename == str(target):
            raise
        raise OSError(exc.errno, exc.strerror or str(exc), str(target)) from exc


def read_demos(path: str | os.PathLike[str]) -> list[Demonstration]:
    """Every demonstration of a ``teabot-demo/1`` file, or :class:`DemoFileError` for the first bad line."""
    data = Path(path).read_bytes()
    if not data.strip():
        raise DemoFileError(path, 1, "empty file: no demonstrations")
    raw_lines = data.split(b"\n")
    if raw_lines[-1] == b"":
        raw_lines.pop()  # the final newline ends the last line; it does not start a new one
    demos: list[Demonstration] = []
    first_line_of: dict[str, int] = {}
    for number, raw in enumerate(raw_lines, start=1):
        try:
            demo = parse_line(raw)
        except ValueError as exc:
            raise DemoFileError(path, number, str(exc)) from None
        if demo.id in first_line_of:
            raise DemoFileError(path, number, f"duplicate id {demo.id!r} (first on line {first_line_of[demo.id]})")
        first_line_of[demo.id] = number
        demos.append(demo)
    return demos


def parse_line(raw: bytes) -> Demonstration:
    """One line's demonstration; ``ValueError`` says what is wrong with it."""
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ValueError(f"not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    if not text.strip():
        raise ValueError("blank line (every line must hold one demonstration)")
    if len(raw) > MAX_LINE_BYTES:
        raise ValueError(f"line of {len(raw)} bytes, longer than the limit of {MAX_LINE_BYTES}")
    depth = _nesting(text)
    if depth > MAX_NESTING:
        raise ValueError(f"arrays and objects nested {depth} deep, more than the limit of {MAX_NESTING}")
    record = _load_json(text)
    try:
        json.dumps(record, ensure_ascii=False).encode("utf-8")
    except UnicodeEncodeError:
        raise ValueError("a string holds a lone surrogate (\\ud800-\\udfff): not Unicode text") from None
    if not isinstance(record, dict):
        raise ValueError(f"a line must be a JSON object, got {type(record).__name__}")
    missing = [k for k in REQUIRED_KEYS if k not in record]
    if missing:
        raise ValueError(f"missing key {missing[0]!r}")
    unknown = sorted(set(record) - set(REQUIRED_KEYS) - set(OPTIONAL_KEYS))
    if unknown:
        raise ValueError(f"unknown key {unknown[0]!r} (extra keys go under \"meta\")")
    if record["format"] != FORMAT:
        raise ValueError(f"wrong format tag {record['format']!r}, expected {FORMAT!r}")
    steps = record["steps"]
    if not isinstance(steps, list) or not steps:
        raise ValueError("steps must be a non-empty list")
    if len(steps) > MAX_STEPS:
        raise ValueError(f"{len(steps)} steps, more than the limit of {MAX_STEPS}")
    parsed_steps = [_parse_step(i, step) for i, step in enumerate(steps)]
    final_state = _parse_bits("final_state", record["final_state"])
    meta = record.get("meta", {})
    if not isinstance(meta, dict):
        raise ValueError(f"meta must be a JSON object, got {type(meta).__name__}")
    return Demonstration(
        id=record["id"],
        participant=record["participant"],
        label=record["label"],
        source=record["source"],
        steps=tuple(parsed_steps),
        final_state=final_state,
        meta=meta,
    )


def _load_json(text: str) -> Any:
    def reject_constant(name: str) -> None:
        raise ValueError(f"non-standard JSON constant {name}")

    def no_duplicate_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        record = dict(pairs)
        if len(record) < len(pairs):
            seen: set[str] = set()
            duplicate = next(k for k, _ in pairs if k in seen or seen.add(k))
            raise ValueError(f"duplicate key {duplicate!r} in one object")
        return record

    try:
        return json.loads(text, parse_constant=reject_constant, object_pairs_hook=no_duplicate_keys)
    except json.JSONDecodeError as exc:
        kind = "truncated JSON" if exc.pos >= len(text.rstrip()) else "invalid JSON"
        raise ValueError(f"{kind}: {exc.msg} at column {exc.colno}") from None


def _nesting(text: str) -> int:
    """How deep arrays and objects nest in a JSON text (brackets inside strings do not count), or,
    for a text with at most :data:`MAX_NESTING` opening brackets, their count: it cannot nest
    deeper, and such a text (every ordinary line) is not scanned character by character."""
    opening = text.count("[") + text.count("{")
    if opening <= MAX_NESTING:
        return opening
    depth = deepest = 0
    in_string = escaped = False
    for char in text:
        if in_string:
            if escaped:
                escaped = False
            elif char == "\\":
                escaped = True
            elif char == '"':
                in_string = False
        elif char == '"':
            in_string = True
        elif char in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif char in "]}":
            depth -= 1
    return deepest


def _parse_step(index: int, step: Any) -> Step:
    if not isinstance(step, dict) or set(step) != STEP_KEYS:
        raise ValueError(f"steps[{index}] must be an object with exactly the keys 'action' and 'state'")
    state = _parse_bits(f"steps[{index}].state", step["state"])
    try:
        return Step(state, step["action"])
    except ValueError as exc:
        raise ValueError(f"steps[{index}]: {exc}") from None


def _parse_bits(where: str, value: Any) -> tuple[int, ...]:
    """Six JSON integers 0/1 (a float ``1.0`` or ``true`` is not a bit)."""
    if not isinstance(value, list):
        raise ValueError(f"{where} must be a list of {len(BITS)} bits, got {json.dumps(value)}")
    if len(value) != len(BITS):
        raise ValueError(f"{where} has {len(value)} bits, expected {len(BITS)}: {json.dumps(value)}")
    if any(type(v) is not int or v not in (0, 1) for v in value):
        raise ValueError(f"{where} has a bit that is not 0 or 1: {json.dumps(value)}")
    return tuple(value)
