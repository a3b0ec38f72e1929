"""The closed loop's reliability over many layouts (issue #18), as scripts/bench_reliability.py
measures it: 100 clean and 100 noisy layouts (200 in all), each with the plan order of
`teabot run` and that of the episode benchmark, 400 episodes (about 15 minutes on one core).
Tea is made in at least 99.5 % of them after retries, no episode has two consecutive actions
fail on the same contact, and MuJoCo reports no warnings."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def bench():
    spec = importlib.util.spec_from_file_location("bench_reliability", ROOT / "scripts" / "bench_reliability.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_tea_is_made_on_200_layouts_clean_and_noisy():
    module = bench()
    rows = module.run_benchmark(100, list(module.ORDERS), echo=None)
    assert len(rows) == 400
    made = sum(row["success"] for row in rows)
    failed = [(r["seed"], r["order"], r["noisy"], r["stop_reason"]) for r in rows if not r["success"]]
    assert made >= 0.995 * len(rows), failed
    assert not [r for r in rows if r["same_contact_twice"]]
    assert sum(r["warnings"] for r in rows) == 0


def test_the_benchmark_counts_same_contact_failures():
    module = bench()
    fail = {"ok": False, "detail": "yumi_link_5_l touches spoon_handle"}
    other = {"ok": False, "detail": "spoon_handle touches yumi_link_5_l; in contact"}
    assert module.same_contact_twice([fail, other])
    assert not module.same_contact_twice([fail, {"ok": True}, fail])
    assert not module.same_contact_twice([fail, {"ok": False, "detail": None}])
