"""``teabot detect FILE.csv``: which recordings of a procedure to trust, and why the others not.

For every activity of a recordings file (:mod:`tasks.procedures.recordings`; labels are not
needed and never looked at), the default detector (``learners.support``) with M given
(``--trusted M``, the same for every activity, or ``labels``: D − the recordings labelled wrong)
or not (``auto``, the default). Printed per recording: trusted, flagged or unsure, its score,
the step that makes it wrong and the rules it breaks that every trusted one keeps;
``--json`` prints one JSON object (``activities``: :func:`teabot.experiments.recorded_detection.detect_activity`'s).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

from teabot.cli import EXIT_OK, UsageError, bad_input

if TYPE_CHECKING:
    from tasks.procedures.recordings import RecordedStudy


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("detect", help="which recordings of a procedure to trust (a CSV of step sequences)",
                            description=__doc__.splitlines()[0])
    parser.add_argument("file", type=Path, metavar="FILE.csv",
                        help="recordings: recording_id, activity, steps[, wrong, kinds] (docs/procedures.md)")
    parser.add_argument("--trusted", default="auto", metavar="M|auto|labels",
                        help="recordings to trust per activity: a number M (the same for each), 'auto' (default) "
                             "or 'labels' (D minus those labelled wrong)")
    parser.add_argument("--activity", action="append", default=None, metavar="NAME",
                        help="only this activity (repeatable; default: every one)")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    parser.add_argument("--graph", type=Path, default=None, metavar="FILE",
                        help="also write the task graph the trusted recordings of the (one) activity agree on, the "
                             "edges each flagged one broke in red: .dot (Graphviz), .svg or .png")
    parser.set_defaults(func=run)


def _trusted_for(study: RecordedStudy, trusted: str) -> int | str:
    if trusted == "auto":
        return "auto"
    if trusted == "labels":
        return len(study.recordings) - int(study.wrong.sum())
    try:
        m = int(trusted)
    except ValueError:
        raise ValueError(f"--trusted must be a whole number, 'auto' or 'labels', got {trusted!r}") from None
    if not 0 < m <= len(study.recordings):
        raise ValueError(f"--trusted {m}: activity {study.activity!r} has {len(study.recordings)} recordings "
                         f"(0 < M <= D)")
    return m


def _write_graph(study: RecordedStudy, activity: dict[str, Any], path: Path) -> None:
    """The task graph the trusted recordings agree on, the edges the flagged broke, to ``path``."""
    from teabot.task_graph import trusted_task_graph, write_task_graph

    weights = [r["weight"] for r in activity["recordings"]]
    graph, broken = trusted_task_graph(study.arrays(), weights, study.n_steps, 0.5, [r.id for r in study.recordings])
    write_task_graph(graph, study.step_names, path, broken)


def run(args: argparse.Namespace) -> int:
    from tasks.procedures.recordings import read_recordings
    from teabot.cli.commands.learn import check_graph_file
    from teabot.experiments.recorded_detection import detect_activity

    if args.graph is not None:
        check_graph_file(args.graph)
    with bad_input():
        studies = read_recordings(args.file)
        if args.activity:
            unknown = sorted(set(args.activity) - {s.activity for s in studies})
            if unknown:
                raise ValueError(f"no activity {', '.join(map(repr, unknown))} in {args.file}")
            studies = [s for s in studies if s.activity in args.activity]
        trusted = [_trusted_for(study, args.trusted) for study in studies]
        if args.graph is not None and len(studies) != 1:
            raise ValueError(f"--graph draws one activity; the file has {len(studies)}: pick one with --activity")
    if any(m == 0 for m in trusted):
        raise UsageError("--trusted labels: an activity has every recording labelled wrong; nobody to trust")
    report = [detect_activity(study, m) for study, m in zip(studies, trusted)]
    if args.graph is not None:
        _write_graph(studies[0], report[0], args.graph)
    if args.json:
        print(json.dumps({"file": str(args.file), "trusted": args.trusted, "activities": report}, indent=2))
        return EXIT_OK
    for activity in report:
        verdicts = [r["verdict"] for r in activity["recordings"]]
        counts = ", ".join(f"{verdicts.count(v)} {v}" for v in ("trusted", "unsure", "flagged") if v in verdicts)
        plural = "s" if activity["n_recordings"] != 1 else ""
        print(f"activity {activity['activity']}: {activity['n_recordings']} recording{plural} of {activity['n_steps']} steps: "
              f"{counts} (reading: {activity['reading']})")
        width = max(len(r["id"]) for r in activity["recordings"])
        for r in activity["recordings"]:
            line = f"  {r['id']:<{width}}  {r['verdict']:<7}  score {r['score']:5.2f}"
            if r["verdict"] != "trusted" and r["wrong_step"] is not None:
                step = r["wrong_step"]
                line += (f"  wrong at step {step['index'] + 1} ({step['step']})" if step["step"] is not None
                         else "  wrong at its end (it stops short)")
            if r["reasons"]:
                line += f"  ({'; '.join(r['reasons'])})"
            print(line)
    if args.graph is not None:
        print(f"wrote {args.graph}")
    return EXIT_OK
