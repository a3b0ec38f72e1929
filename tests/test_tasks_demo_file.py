"""The teabot-demo/1 file: canonical writer, strict reader, exact round trips."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tasks import (
    ACTIONS,
    BITS,
    DemoFileError,
    Demonstration,
    generate_study,
    is_correct,
    read_demos,
    rollout,
    steps_from,
    write_demos,
)

GOOD = {
    "format": "teabot-demo/1", "id": "p2-t07", "participant": "p2", "label": None, "source": "symbolic",
    "steps": [{"state": [0, 0, 0, 0, 0, 0], "action": "switch_kettle"},
              {"state": [1, 0, 0, 0, 0, 0], "action": "add_teabag"}],
    "final_state": [1, 0, 0, 0, 1, 0],
}


def with_(**changes: object) -> str:
    record = {**GOOD, **changes}
    return json.dumps({k: v for k, v in record.items() if v != "<drop>"})


def test_the_contract_example_is_accepted(tmp_path: Path) -> None:
    path = tmp_path / "one.jsonl"
    path.write_text(with_(label=None) + "\n")
    (demo,) = read_demos(path)
    assert demo.id == "p2-t07" and demo.final_state == (1, 0, 0, 0, 1, 0)
    states, actions = demo.arrays()
    assert states.shape == (2, len(BITS)) and actions.tolist() == [0, 4]


BAD_LINES = [
    ("truncated JSON", with_()[:120], "truncated JSON"),
    ("not JSON", "{format: teabot-demo/1}", "invalid JSON"),
    ("not an object", "[1, 2, 3]", "must be a JSON object"),
    ("blank line", "   ", "blank line"),
    ("missing key", with_(final_state="<drop>"), "missing key 'final_state'"),
    ("unknown key", with_(colour="green"), "unknown key 'colour'"),
    ("duplicate key", with_()[:-1] + ', "id": "again"}', "duplicate key 'id'"),
    ("wrong format tag", with_(format="teabot-demo/2"), "wrong format tag 'teabot-demo/2'"),
    ("five bits", with_(final_state=[1, 0, 0, 0, 1]), "final_state has 5 bits, expected 6"),
    ("seven bits in a step",
     with_(steps=[{"state": [0] * 7, "action": "switch_kettle"}], final_state=[1, 0, 0, 0, 0, 0]),
     r"steps\[0\].state has 7 bits"),
    ("a bit that is 2", with_(final_state=[1, 0, 0, 0, 2, 0]), "bit that is not 0 or 1"),
    ("a bit that is true", with_(final_state=[True, 0, 0, 0, 1, 0]), "bit that is not 0 or 1"),
    ("a bit that is a float", with_(final_state=[1.0, 0, 0, 0, 1, 0]), "bit that is not 0 or 1"),
    ("state is not a list", with_(final_state="111111"), "must be a list of 6 bits"),
    ("unknown action",
     with_(steps=[{"state": [0] * 6, "action": "add_lemon"}], final_state=[0] * 6),
     r"steps\[0\]: unknown action 'add_lemon'"),
    ("step with an extra key",
     with_(steps=[{"state": [0] * 6, "action": "switch_kettle", "t": 1}]), r"steps\[0\] must be an object"),
    ("no steps", with_(steps=[]), "steps must be a non-empty list"),
    ("bad label", with_(label="maybe"), "label must be"),
    ("bad source", with_(source="video"), "source must be one of"),
    ("empty id", with_(id=""), "id must be a non-empty string"),
    ("id not a string", with_(id=7), "id must be a non-empty string"),
    ("meta not an object", with_(meta=[1]), "meta must be a JSON object"),
    ("NaN in meta", with_()[:-1] + ', "meta": {"x": NaN}}', "non-standard JSON constant NaN"),
    ("symbolic final state off the model", with_(final_state=[1, 0, 0, 0, 0, 0]),
     r"final_state is \[1, 0, 0, 0, 0, 0\] but add_teabag in \[1, 0, 0, 0, 0, 0\] gives \[1, 0, 0, 0, 1, 0\]"),
    ("symbolic middle state off the model",
     with_(steps=[{"state": [0] * 6, "action": "switch_kettle"}, {"state": [0] * 6, "action": "add_teabag"}],
           final_state=[0, 0, 0, 0, 1, 0]),
     r"steps\[1\].state is \[0, 0, 0, 0, 0, 0\] but switch_kettle"),
    ("label contradicts the predicate", with_(label="correct"), "label 'correct' but the demonstration violates"),
]


@pytest.mark.parametrize("name, line, message", BAD_LINES, ids=[b[0] for b in BAD_LINES])
def test_the_reader_rejects_a_bad_line_naming_file_line_and_problem(
    tmp_path: Path, name: str, line: str, message: str
) -> None:
    path = tmp_path / "bad.jsonl"
    good = with_(id="first")
    path.write_text(f"{good}\n{line}\n{with_(id='third')}\n")
    with pytest.raises(DemoFileError, match=message) as caught:
        read_demos(path)
    assert caught.value.line == 2 and caught.value.path == str(path)
    assert str(caught.value).startswith(f"{path}:2: ")
    assert "\n" not in str(caught.value)


def test_the_reader_rejects_duplicate_ids_and_says_where_the_first_was(tmp_path: Path) -> None:
    path = tmp_path / "dup.jsonl"
    path.write_text(with_() + "\n" + with_(id="other") + "\n" + with_() + "\n")
    with pytest.raises(DemoFileError, match=r"dup.jsonl:3: duplicate id 'p2-t07' \(first on line 1\)"):
        read_demos(path)


@pytest.mark.parametrize("content", [b"", b"\n", b"  \n\n"])
def test_the_reader_rejects_an_empty_file(tmp_path: Path, content: bytes) -> None:
    path = tmp_path / "empty.jsonl"
    path.write_bytes(content)
    with pytest.raises(DemoFileError, match="empty file"):
        read_demos(path)


def test_the_reader_rejects_bytes_that_are_not_utf8(tmp_path: Path) -> None:
    path = tmp_path / "latin.jsonl"
    path.write_bytes(with_().encode() + b"\n" + b'{"id": "\xe9"}\n')
    with pytest.raises(DemoFileError, match=r":2: not UTF-8"):
        read_demos(path)


def test_sim_states_need_not_follow_the_symbolic_model(tmp_path: Path) -> None:
    # A failed add_teabag leaves the bit at 0 in a simulated demonstration: that is what happened.
    path = tmp_path / "sim.jsonl"
    path.write_text(with_(source="sim", final_state=[1, 0, 0, 0, 0, 0], label="adversarial") + "\n")
    (demo,) = read_demos(path)
    assert demo.final_state == (1, 0, 0, 0, 0, 0) and not demo.is_correct()


def test_the_same_seed_gives_the_same_bytes_and_another_seed_does_not(tmp_path: Path) -> None:
    files = []
    for name, seed in (("a", 5), ("b", 5), ("c", 6)):
        path = tmp_path / f"{name}.jsonl"
        write_demos(path, generate_study(adversarial=9, seed=seed, spread="systematic"))
        files.append(path.read_bytes())
    assert files[0] == files[1]
    assert files[0] != files[2]


def test_a_written_file_reads_back_equal_and_rewrites_byte_for_byte(tmp_path: Path) -> None:
    demos = generate_study(adversarial=0.25, kind="cold", seed=2)
    first, second = tmp_path / "first.jsonl", tmp_path / "second.jsonl"
    write_demos(first, demos)
    assert read_demos(first) == demos
    write_demos(second, read_demos(first))
    assert second.read_bytes() == first.read_bytes()
    assert first.read_bytes().endswith(b"\n") and first.read_bytes().count(b"\n") == len(demos)


def test_the_writer_refuses_what_would_not_read_back_and_leaves_no_file(tmp_path: Path) -> None:
    (demo,) = generate_study(participants=1, trials=1)
    path = tmp_path / "out.jsonl"
    for meta in ({"x": float("nan")}, {"x": (1, 2)}, {1: "int key"}, {"x": object()}):
        bad = Demonstration("other", demo.participant, demo.label, demo.source, demo.steps, demo.final_state, meta)
        with pytest.raises(ValueError, match="meta is not plain JSON"):
            write_demos(path, [demo, bad])
        assert not path.exists()
        assert list(tmp_path.iterdir()) == []  # no temporary file left behind either
    with pytest.raises(ValueError, match="duplicate id"):
        write_demos(path, [demo, demo])
    with pytest.raises(ValueError, match="no demonstrations"):
        write_demos(path, [])
    assert not path.exists()


# -- property: every file the writer writes, the reader accepts, and it round-trips ------------

json_scalars = st.none() | st.booleans() | st.integers(-10**6, 10**6) | st.floats(allow_nan=False, allow_infinity=False) | st.text(max_size=8)
json_values = st.recursive(
    json_scalars,
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=5), inner, max_size=3),
    max_leaves=8,
)
bits = st.tuples(*[st.integers(0, 1)] * len(BITS))


@st.composite
def demonstrations(draw: st.DrawFn) -> Demonstration:
    actions = draw(st.lists(st.sampled_from(ACTIONS), min_size=1, max_size=12))
    if draw(st.booleans()):
        source = "symbolic"
        states = rollout(actions, start=draw(bits))
    else:  # sim: any states at all, as the physics may do anything
        source = "sim"
        states = [draw(bits) for _ in range(len(actions) + 1)]
    truth = "correct" if is_correct(states[:-1], actions, states[-1]) else "adversarial"
    return Demonstration(
        id=draw(st.text(min_size=1, max_size=10)),
        participant=draw(st.text(min_size=1, max_size=6)),
        label=draw(st.sampled_from([truth, None])),
        source=source,
        steps=steps_from(states[:-1], actions),
        final_state=states[-1],
        meta=draw(st.dictionaries(st.text(max_size=6), json_values, max_size=4)),
    )


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(st.lists(demonstrations(), min_size=1, max_size=5, unique_by=lambda d: d.id))
def test_the_reader_accepts_every_file_the_writer_wrote(tmp_path: Path, demos: list[Demonstration]) -> None:
    path = tmp_path / "any.jsonl"
    write_demos(path, demos)
    assert read_demos(path) == demos
    again = tmp_path / "again.jsonl"
    write_demos(again, read_demos(path))
    assert again.read_bytes() == path.read_bytes()


@st.composite
def corrupted_lines(draw: st.DrawFn) -> str:
    """The contract's example with one value anywhere replaced by any JSON value, or cut short."""
    record = json.loads(json.dumps(GOOD))
    target = draw(st.sampled_from(["top", "step", "bit", "cut"]))
    if target == "top":
        record[draw(st.sampled_from(sorted(record)))] = draw(json_values)
    elif target == "step":
        record["steps"][draw(st.integers(0, 1))][draw(st.sampled_from(["state", "action"]))] = draw(json_values)
    elif target == "bit":
        record["final_state"][draw(st.integers(0, 5))] = draw(json_values)
    text = json.dumps(record)
    return text[: draw(st.integers(0, len(text)))] if target == "cut" else text


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(corrupted_lines())
def test_the_reader_fails_only_with_demo_file_error(tmp_path: Path, line: str) -> None:
    path = tmp_path / "fuzz.jsonl"
    path.write_text(line + "\n")
    try:
        read_demos(path)
    except DemoFileError as exc:
        assert str(exc).startswith(f"{path}:1: ") and "\n" not in str(exc)


# --- limits: a hostile line is an error naming the line, never a crash or a hang


def _one_line(tmp_path, text: str):
    path = tmp_path / "hostile.jsonl"
    path.write_text(text + "\n")
    return path


def _valid_record() -> dict:
    import json

    from tasks import generate_study
    from tasks.demo_file import to_line

    return json.loads(to_line(generate_study(seed=1)[0]))


@pytest.mark.parametrize("text", [
    "[" * 100_000,
    '{"format": "teabot-demo/1", "meta": ' + '{"a": ' * 50_000 + "1" + "}" * 50_000 + "}",
])
def test_deep_nesting_is_rejected_by_line(tmp_path, text: str) -> None:
    with pytest.raises(DemoFileError, match=r"hostile.jsonl:1: arrays and objects nested \d+ deep"):
        read_demos(_one_line(tmp_path, text))


def test_brackets_inside_strings_do_not_count_as_nesting(tmp_path) -> None:
    import json

    record = _valid_record()
    record["meta"] = {"note": "[" * 1000 + '"\\' + "{" * 1000}
    assert read_demos(_one_line(tmp_path, json.dumps(record)))[0].meta == record["meta"]


def test_a_hundred_thousand_meta_keys_read_and_a_duplicate_among_them_is_named(tmp_path) -> None:
    import json

    record = _valid_record()
    record["meta"] = {f"k{i}": i for i in range(100_000)}
    assert len(read_demos(_one_line(tmp_path, json.dumps(record)))[0].meta) == 100_000
    text = json.dumps(record)[:-2] + ', "k99999": 0}}'
    with pytest.raises(DemoFileError, match="duplicate key 'k99999'"):
        read_demos(_one_line(tmp_path, text))


def test_lone_surrogates_are_not_text(tmp_path) -> None:
    import json

    text = json.dumps(_valid_record()).replace('"p1-t01"', '"p1-\\ud800"')
    with pytest.raises(DemoFileError, match="lone surrogate"):
        read_demos(_one_line(tmp_path, text))


def test_too_many_steps_and_too_long_lines_are_rejected(tmp_path) -> None:
    import json

    from tasks.demo_file import MAX_LINE_BYTES, MAX_STEPS

    record = _valid_record()
    record["steps"] = record["steps"][:1] * (MAX_STEPS + 1)
    with pytest.raises(DemoFileError, match=f"{MAX_STEPS + 1} steps, more than the limit"):
        read_demos(_one_line(tmp_path, json.dumps(record)))
    record = _valid_record()
    record["meta"] = {"blob": "x" * MAX_LINE_BYTES}
    with pytest.raises(DemoFileError, match="longer than the limit"):
        read_demos(_one_line(tmp_path, json.dumps(record)))
