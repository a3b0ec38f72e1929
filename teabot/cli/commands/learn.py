"""``teabot learn FILE.jsonl``: fit a learner to a demonstration file, show its trust and its plan.

Prints each demonstration's weight (flagged ``*`` when below 0.5: the learner distrusts
it) and the plan from the empty cup through the symbolic task model. ``--json`` prints
one JSON object instead: ``weights`` (id → weight), ``flagged`` (ids), ``plan`` (action
names), ``plan_makes_tea``, ``objective``, ``fit_seconds``, ``n_trusted``, ``reasons``
(flagged id → the rules it breaks, where the learner says), ``wrong_steps``, ``unsure``
(ids the learner keeps but lists apart, where it says), ``task_graph`` (the task the trusted
demonstrations agree on: ``edges`` [before, after] action names, ``required``) and
``broken_edges`` (flagged id → the edges of that graph it breaks). ``--graph FILE`` also writes
that graph (``.dot``, ``.svg`` or ``.png``, :mod:`teabot.task_graph`). The labels in the file are
never shown to the learner.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

from teabot.cli import EXIT_OK, UsageError, bad_input, shown
from teabot.learner_names import FEATURES, LEARNERS, SOLVERS



def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("learn", help="fit a learner to a demonstration file; print weights, flags and the plan",
                            description=__doc__.splitlines()[0])
    parser.add_argument("file", type=Path, metavar="FILE.jsonl", help="demonstrations in the teabot-demo/1 format")
    parser.add_argument("--learner", default="rmaxent", metavar="NAME|module:callable",
                        help=f"the learner: {', '.join(LEARNERS)} (default rmaxent), or a plug-in module:callable "
                             "(docs/learners.md)")
    parser.add_argument("--trusted", default=None, metavar="M|auto",
                        help="the number of demonstrations to trust, M (0 < M <= D), or 'auto' (the default), "
                             "for the learners given M (rmaxent, em, itlm, plug-ins)")
    parser.add_argument("--solver", choices=SOLVERS, default="fast",
                        help="R-MaxEnt's solver: fast (alternating, default) or sqp (SLSQP, the paper's)")
    parser.add_argument("--features", choices=FEATURES, default="precedence",
                        help="log-linear features: precedence (shared-weight strict TPG, hesitations skipped; "
                             "default) or tpg (the paper's per-action TPG features)")
    parser.add_argument("--seed", type=int, default=0,
                        help="seed of the learner's random restarts / network (default 0)")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    parser.add_argument("--graph", type=Path, default=None, metavar="FILE",
                        help="also write the task graph the trusted demonstrations agree on, the edges each flagged "
                             "one broke in red: .dot (Graphviz), .svg or .png")
    parser.set_defaults(func=run)


def parse_trusted(text: str) -> float | str:
    """``"auto"`` or a positive finite number (checked against D once the file is read)."""
    if text == "auto":
        return text
    try:
        value = float(text)
    except ValueError:
        raise UsageError(f"--trusted must be a number or 'auto', got {text!r}") from None
    if not math.isfinite(value) or value <= 0:
        raise UsageError(f"--trusted must be > 0, got {text!r}")
    return int(value) if value.is_integer() else value


def run(args: argparse.Namespace) -> int:
    from learners.rmaxent import check_n_trusted
    from tasks import ACTIONS, DemoFileError, read_demos
    from teabot.run.learning import (TAKES_M, TRUST_THRESHOLD, distrusted, fit_learner, flag_reasons, is_plugin,
                                     make_learner, plan_makes_tea, plan_tea, tea_task_graph)

    if args.seed < 0:
        raise UsageError(f"--seed must be >= 0, got {args.seed}")
    trusted = parse_trusted("auto" if args.trusted is None else args.trusted)
    if not args.file.is_file():
        raise UsageError(f"no such demonstration file: {args.file}")
    if args.graph is not None:
        check_graph_file(args.graph)
    with bad_input(DemoFileError):
        demos = read_demos(args.file)
    if not demos:
        raise UsageError(f"{args.file} holds no demonstrations")
    with bad_input():
        if args.learner in TAKES_M or is_plugin(args.learner):
            check_n_trusted(trusted, len(demos))
        elif args.trusted is not None:
            raise UsageError(f"--trusted is for the learners given M ({', '.join(TAKES_M)}, plug-ins); "
                             f"the {args.learner} learner weighs the demonstrations itself")
        unfitted = make_learner(args.learner, n_trusted=trusted, solver=args.solver, seed=args.seed,
                                features=args.features)
    learner = fit_learner(unfitted, demos)
    plan = plan_tea(learner)
    weights = {demo.id: round(float(w), 6) for demo, w in zip(demos, learner.weights_)}
    flagged = distrusted(weights)
    reasons = {demo.id: why for demo, why in zip(demos, flag_reasons(learner)) if demo.id in flagged and why}
    wrong_at = named_wrong_steps(demos, learner.weights_)
    graph, broken = tea_task_graph(demos, learner.weights_)
    unsure = [demos[i].id for i in getattr(learner, "unsure_", ())]
    report = {
        "learner": args.learner,
        "n_trusted": getattr(learner, "n_trusted_", float(len(demos))),
        "weights": weights,
        "flagged": flagged,
        "plan": plan,
        "plan_makes_tea": plan_makes_tea(plan),
        "objective": float(learner.objective_) if hasattr(learner, "objective_") else None,
        "fit_seconds": float(learner.fit_seconds_),
        "reasons": reasons,
        "wrong_steps": {demo_id: step for demo_id, step in wrong_at.items() if demo_id in flagged},
        "unsure": unsure,
        "task_graph": {"edges": [[ACTIONS[b], ACTIONS[a]] for b, a in graph.edges],
                       "required": [ACTIONS[a] for a in graph.required]},
        "broken_edges": {demo_id: [[ACTIONS[b], ACTIONS[a]] for b, a in pairs] for demo_id, pairs in broken.items()},
    }
    if args.graph is not None:
        from teabot.task_graph import write_task_graph

        with bad_input(OSError):
            write_task_graph(graph, ACTIONS, args.graph, broken)
    if args.json:
        print(json.dumps(report))
        return EXIT_OK
    width = max(len(shown(demo_id)) for demo_id in weights)
    for demo in demos:
        w = weights[demo.id]
        why = f" ({'; '.join(reasons[demo.id])})" if demo.id in reasons else ""
        if demo.id in report["wrong_steps"]:
            why += f"; wrong at {describe_step(report['wrong_steps'][demo.id])}"
        mark = "  * flagged" + why if w < TRUST_THRESHOLD else ("  ? unsure" if demo.id in unsure else "")
        print(f"{shown(demo.id):<{width}}  {shown(demo.participant):<4} weight {w:.3f}{mark}")
    print(f"{args.learner}: trusted M = {report['n_trusted']:g} of {len(demos)}, flagged {len(flagged)}: "
          f"{', '.join(map(shown, flagged)) or 'none'}")
    if unsure:
        print(f"unsure (kept, listed apart: each breaks a rule all the others keep, or leaves out what a majority "
              f"does): {', '.join(map(shown, unsure))}")
    print(f"task graph of the trusted: {len(graph.edges)} edges, required {', '.join(report['task_graph']['required'])}"
          + (f"; written to {args.graph}" if args.graph is not None else ""))
    objective = "" if report["objective"] is None else f"objective {report['objective']:.6f}, "
    print(f"{objective}fitted in {report['fit_seconds'] * 1000:.1f} ms")
    print(f"plan from the empty cup: {' -> '.join(plan) or '(nothing)'}  "
          f"({'makes' if report['plan_makes_tea'] else 'does NOT make'} correct tea)")
    return EXIT_OK


def check_graph_file(path: Path) -> None:
    """A ``--graph`` file this command can write: a known suffix, in a folder that exists, not a folder."""
    from teabot.task_graph import check_graph_path

    if path.is_dir():
        raise UsageError(f"--graph {path} is a folder; give a file name")
    with bad_input():
        check_graph_path(path)
    if not path.parent.is_dir():
        raise UsageError(f"--graph {path}: the folder {path.parent} does not exist")


def named_wrong_steps(demos: list, weights: Any) -> dict[str, dict[str, Any]]:
    """Per demonstration, the step that makes it wrong under the rules the trusted ones keep
    (:func:`learners.wrong_steps`): ``{"index": i, "action": name}``, ``action`` ``None`` when
    the demonstration only ends wrong (``i`` is then its length)."""
    from learners import wrong_steps
    from tasks import ACTIONS
    from teabot.run.learning import TRUST_THRESHOLD, demo_arrays

    named = wrong_steps(demo_arrays(demos), weights, len(ACTIONS), threshold=TRUST_THRESHOLD)
    return {demo.id: {"index": int(i), "action": demo.actions[i] if i < len(demo.actions) else None}
            for demo, i in zip(demos, named) if i is not None}


def describe_step(step: dict[str, Any]) -> str:
    return f"step {step['index'] + 1} ({step['action']})" if step["action"] is not None else "its end (it stops short)"
