"""Benchmark how reliably the closed loop makes tea over many layouts, clean and noisy.

For each layout (a ``TeaEnv`` seed: the props jittered within the documented
``DEFAULT_JITTER``) and each plan order, the closed loop (:class:`ClosedLoopExecutor`,
3 attempts of an action per state, 20 actions) runs the policy "the first action of the
order whose bit is still 0" — what a learner's plan does, retries and replans included —
once with the clean script (seeds ``--clean-start`` ..) and once with the default motion
noise (seeds ``--noisy-start`` ..). Printed per setting and order, and in all:

- tea made (the closed loop's own verdict: all six bits, water poured hot and still hot);
- episodes with a failed action (a failed pour may still have poured enough), with a
  retry, and those that stopped ``stuck``;
- episodes in which two consecutive actions failed on the same contact;
- MuJoCo warnings (``data.warning``, summed over kinds) over all episodes.

    nice .venv/bin/python scripts/bench_reliability.py [--layouts 200] [--jobs 2] [--out r.json] [--require-tea 99.5]

It prints the versions it ran on first (mujoco, mink, rerun-sdk, ...); ``--out`` holds them too.
"""

from __future__ import annotations

import argparse
import json
import re
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Sequence

from tasks.task import ACTION_BIT

# The plan orders: the learners' plan from the empty cup (`teabot run`, README) and the
# order of scripts/bench_episode.py.
ORDERS: dict[str, tuple[str, ...]] = {
    "run": ("switch_kettle", "add_water", "add_milk", "add_sugar", "add_teabag", "stir"),
    "bench": ("switch_kettle", "add_teabag", "add_water", "add_milk", "add_sugar", "stir"),
}
_CONTACT = re.compile(r"([\w.-]+) touches ([\w.-]+)")


def order_policy(order: Sequence[str]):
    """The policy of a plan: the first action of ``order`` whose bit is still 0."""

    def policy(state: Sequence[int]) -> str:
        return next((action for action in order if not state[ACTION_BIT[action]]), order[-1])

    return policy


def contacts(detail: str | None) -> set[tuple[str, str]]:
    """The contacts (``"a touches b"``, as unordered pairs) an outcome's detail names."""
    return {tuple(sorted(pair)) for pair in _CONTACT.findall(detail or "")}  # type: ignore[misc]


def same_contact_twice(steps: Sequence[dict[str, Any]]) -> bool:
    """Whether two consecutive actions failed on the same contact."""
    return any(
        not a["ok"] and not b["ok"] and contacts(a.get("detail")) & contacts(b.get("detail"))
        for a, b in zip(steps, steps[1:])
    )


def episode(seed: int, order: str, noise: float | None) -> dict[str, Any]:
    """One closed-loop episode on layout ``seed``: what it did, as JSON-ready data."""
    from teabot import TeaEnv
    from teabot.run.closed_loop import ClosedLoopExecutor

    env = TeaEnv(seed=seed)
    started = time.perf_counter()
    result = ClosedLoopExecutor(order_policy(ORDERS[order]), noise=noise).run(env)
    steps = [step.to_dict() for step in result.steps]
    return {
        "seed": seed,
        "order": order,
        "noisy": noise is not None,
        "success": result.success,
        "stop_reason": result.stop_reason,
        "retries": result.retries,
        "stuck": any(step["reason"] == "stuck" for step in steps),
        "same_contact_twice": same_contact_twice(steps),
        "warnings": int(sum(int(w.number) for w in env.data.warning)),
        "failures": [(s["action"], s["reason"], s.get("detail")) for s in steps if not s["ok"]],
        "wall": time.perf_counter() - started,
    }


def _run(job: tuple[int, str, float | None]) -> dict[str, Any]:
    return episode(*job)


def summary(rows: Sequence[dict[str, Any]]) -> str:
    n = len(rows)
    made = sum(r["success"] for r in rows)
    return (f"{n:4d} episodes: tea made {made}/{n} ({100.0 * made / max(n, 1):.2f} %), "
            f"with a failed action {sum(bool(r['failures']) for r in rows)}, "
            f"with a retry {sum(r['retries'] > 0 for r in rows)}, stuck {sum(r['stuck'] for r in rows)}, "
            f"same contact twice in a row {sum(r['same_contact_twice'] for r in rows)}, "
            f"MuJoCo warnings {sum(r['warnings'] for r in rows)}")


def run_benchmark(layouts: int, orders: Sequence[str], *, clean_start: int = 0, noisy_start: int = 1000,
                  jobs: int = 1, echo: Any = print) -> list[dict[str, Any]]:
    """Every (layout, order) clean and noisy; returns the episodes' rows (see :func:`episode`)."""
    from teabot.primitives.noise import DEFAULT_NOISE_SCALE

    work = [(clean_start + i, order, None) for i in range(layouts) for order in orders]
    work += [(noisy_start + i, order, DEFAULT_NOISE_SCALE) for i in range(layouts) for order in orders]
    rows: list[dict[str, Any]] = []
    if jobs > 1:
        with ProcessPoolExecutor(jobs) as pool:
            for row in pool.map(_run, work, chunksize=4):
                rows.append(row)
                _report(row, echo)
    else:
        for job in work:
            rows.append(_run(job))
            _report(rows[-1], echo)
    return rows


def _report(row: dict[str, Any], echo: Any) -> None:
    if echo is not None and (not row["success"] or row["retries"] or row["warnings"]):
        echo(f"  seed {row['seed']} {'noisy' if row['noisy'] else 'clean'} {row['order']}: "
             f"{'tea' if row['success'] else 'NO TEA'} ({row['stop_reason']}); failures {row['failures']}"
             f"{'; warnings ' + str(row['warnings']) if row['warnings'] else ''}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--layouts", type=int, default=200, help="layouts per setting (default: 200)")
    parser.add_argument("--orders", nargs="+", choices=sorted(ORDERS), default=list(ORDERS))
    parser.add_argument("--clean-start", type=int, default=0, help="first seed of the clean layouts (default: 0)")
    parser.add_argument("--noisy-start", type=int, default=1000, help="first seed of the noisy ones (default: 1000)")
    parser.add_argument("--jobs", type=int, default=1, help="worker processes (default: 1)")
    parser.add_argument("--out", help="write every episode's row to this JSON file")
    parser.add_argument("--require-tea", type=float, default=None, metavar="PERCENT",
                        help="exit 1 unless tea is made in at least PERCENT %% of the episodes, none stuck "
                             "(scripts/canary.sh)")
    args = parser.parse_args()
    if args.layouts < 1 or args.jobs < 1:
        parser.error("--layouts and --jobs must be >= 1")
    from teabot.versions import version_line

    print(version_line(), flush=True)
    started = time.perf_counter()
    rows = run_benchmark(args.layouts, args.orders, clean_start=args.clean_start, noisy_start=args.noisy_start,
                         jobs=args.jobs)
    for noisy in (False, True):
        for order in args.orders:
            part = [r for r in rows if r["noisy"] == noisy and r["order"] == order]
            print(f"{'noisy' if noisy else 'clean'} {order:5s} {summary(part)}")
    print(f"all         {summary(rows)}")
    print(f"{time.perf_counter() - started:.0f} s wall, {args.jobs} job(s)")
    if args.out:
        from teabot.versions import versions

        with open(args.out, "w") as file:
            json.dump({"versions": versions(), "episodes": rows}, file, indent=1)
    if args.require_tea is not None:
        made = 100.0 * sum(r["success"] for r in rows) / len(rows)
        if made < args.require_tea or any(r["stuck"] for r in rows):
            print(f"FAILED: tea in {made:.2f} % of the episodes (required {args.require_tea:.2f} %), "
                  f"stuck {sum(r['stuck'] for r in rows)}")
            raise SystemExit(1)


if __name__ == "__main__":
    main()
