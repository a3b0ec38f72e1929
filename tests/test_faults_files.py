"""Hostile demonstration files from a hypothesis strategy (part of #17): deep nesting, huge and
many keys, lone surrogates, CRLF line ends, a byte-order mark, control characters, random bytes
spliced into a valid study. Through ``teabot demos --check`` and ``teabot learn`` each one is
either valid or exit 2 with one line ``FILE:LINE: problem`` — never a traceback, never another
exit code — and the strict reader raises only its own ``DemoFileError``.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tasks import DemoFileError, generate_study, read_demos, write_demos
from tasks.demo_file import to_line
from teabot.cli import EXIT_USAGE, main

VALID_LINES = [to_line(demo) for demo in generate_study(participants=1, trials=3, adversarial=1, seed=3)]


@st.composite
def hostile_line(draw: st.DrawFn) -> bytes:
    """One line of a demonstration file that an adversary wrote."""
    record = json.loads(draw(st.sampled_from(VALID_LINES)))
    record["id"] = "x-hostile"  # its own id: the reader's complaint is about what was done to it
    base = json.dumps(record)
    kind = draw(st.sampled_from(["nesting", "nested_meta", "huge_key", "many_keys", "surrogate_id",
                                 "surrogate_raw", "control_id", "bom", "crlf", "bytes", "truncate", "number"]))
    if kind == "nesting":
        depth = draw(st.integers(60, 5000))
        return (draw(st.sampled_from(["[", '{"a":'])) * depth + "0").encode()  # unclosed: the reader stops at its limit
    if kind == "nested_meta":
        depth = draw(st.integers(60, 3000))
        return (base[:-1] + ', "meta": ' + '{"k": ' * depth + "1" + "}" * depth + "}").encode()
    if kind == "huge_key":
        key = draw(st.text(min_size=1, max_size=3)) * draw(st.integers(1000, 200_000))
        record["meta"] = {key: 1}
        return json.dumps(record).encode()
    if kind == "many_keys":
        record["meta"] = {f"k{i}": i for i in range(draw(st.integers(100, 20_000)))}
        return json.dumps(record).encode()
    if kind == "surrogate_id":
        return base.replace(f'"{record["id"]}"', '"\\ud800x"', 1).encode()
    if kind == "surrogate_raw":  # the UTF-8 bytes of a lone surrogate: not UTF-8 at all
        return base.encode().replace(record["id"].encode(), b"\xed\xa0\x80", 1)
    if kind == "control_id":
        record["id"] = draw(st.sampled_from(["\x1b[2J", "a\nb", "\x00", "\u202e"])) + record["id"]
        return json.dumps(record).encode()
    if kind == "bom":
        return b"\xef\xbb\xbf" + base.encode()
    if kind == "crlf":
        return base.encode() + b"\r"
    if kind == "bytes":
        raw = bytearray(base.encode())
        at = draw(st.integers(0, len(raw)))
        raw[at:at] = draw(st.binary(min_size=1, max_size=8))
        return bytes(raw)
    if kind == "truncate":
        return base.encode()[: draw(st.integers(0, len(base) - 1))]
    return base.replace("[0, 0, 0, 0, 0, 0]", draw(st.sampled_from(["[1e400, 0, 0, 0, 0, 0]", "[NaN, 0, 0, 0, 0, 0]",
                                                                     "[-0, 0, 0, 0, 0, 0]", "[true, 0, 0, 0, 0, 0]"])),
                        1).encode()


@st.composite
def hostile_file(draw: st.DrawFn) -> tuple[bytes, int]:
    """A study with one hostile line among valid ones; the 1-based number of that line."""
    lines = [line.encode() for line in VALID_LINES]
    at = draw(st.integers(0, len(lines)))
    lines.insert(at, draw(hostile_line()))
    return b"\n".join(lines) + b"\n", at + 1


SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                            HealthCheck.too_slow])


@SETTINGS
@given(hostile_file())
def test_the_reader_raises_only_its_own_error_naming_file_and_line(tmp_path: Path, case: tuple[bytes, int]) -> None:
    data, line = case
    path = tmp_path / "hostile.jsonl"
    path.write_bytes(data)
    try:
        demos = read_demos(path)
    except DemoFileError as exc:
        assert str(exc).startswith(f"{path}:{exc.line}: ")
        assert line <= exc.line <= line + data.count(b"\n") - len(VALID_LINES) - 1  # the hostile line (split by a newline?)
        return
    # accepted: it was valid after all, and it round-trips
    write_demos(tmp_path / "again.jsonl", demos)  # and it round-trips
    assert read_demos(tmp_path / "again.jsonl") == demos


@pytest.mark.parametrize("command", [["demos", "--check"], ["learn"]])
@SETTINGS
@given(case=hostile_file())
def test_the_commands_answer_a_hostile_file_in_one_line(command: list[str], tmp_path: Path, case, capsys) -> None:
    data, _ = case
    path = tmp_path / "hostile.jsonl"
    path.write_bytes(data)
    code = main([*command, str(path)])
    out, err = capsys.readouterr()
    assert code in (0, EXIT_USAGE), err
    if code == EXIT_USAGE:
        assert err.count("\n") == 1 and "Traceback" not in err
        assert re.search(rf"{re.escape(str(path))}:\d+: ", err), err
        assert "valid" not in out  # never "valid" and then an error
    else:
        assert err == "" and all(line.isprintable() for line in out.splitlines())
