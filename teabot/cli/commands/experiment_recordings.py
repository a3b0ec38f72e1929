"""``teabot experiment recordings FILE``: detection on recorded procedures, every method beside the
baselines (its argparse only; the study is
:func:`teabot.experiments.recorded_detection.run_recorded_detection`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from teabot.cli import EXIT_OK, UsageError, bad_input, comma_list, output_path

SUMMARY_FILE, RESULTS_FILE = "summary.csv", "results.csv"


def register(sub: argparse._SubParsersAction) -> None:
    from teabot.experiments.recorded_detection import DEFAULT_METHODS

    parser = sub.add_parser("recordings", help="detection on recorded procedures (a CSV of labelled step sequences)",
                            description="Detection on recorded procedures: per activity of the file, every method "
                                        "with M = D - k given, beside the baselines (docs/procedures.md).")
    parser.add_argument("file", metavar="FILE.csv", type=Path,
                        help="recordings: recording_id, activity, steps, wrong[, kinds] "
                             "(docs/data/captaincook4d.csv is one)")
    parser.add_argument("--out", required=True, type=output_path, help="output directory (created if missing)")
    parser.add_argument("--methods", default=",".join(DEFAULT_METHODS), help="comma-separated methods (default %(default)s)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from tasks.procedures.recordings import read_recordings
    from teabot.experiments.recorded_detection import COLUMNS, check_methods, pooled, pooled_table, run_recorded_detection
    from teabot.run.output import check_writable_folder, csv_writer, write_results

    with bad_input():
        methods = check_methods(comma_list(args.methods, str, "--methods"))
        check_writable_folder(args.out, files=(RESULTS_FILE, SUMMARY_FILE))
        studies = read_recordings(args.file)
        unlabelled = [s.activity for s in studies if not s.labelled]
        if unlabelled:
            raise ValueError(f"{args.file}: the recordings of {', '.join(unlabelled[:5])} are not all labelled "
                             "(wrong 0 or 1); teabot detect reads unlabelled recordings")
    rows = run_recorded_detection(studies, methods)
    if not rows:
        raise UsageError(f"{args.file}: no activity has both right and wrong recordings: nothing to detect")
    summary = pooled(studies, rows)
    columns = list(dict.fromkeys(key for row in summary for key in row))
    written = write_results(args.out, rows, {RESULTS_FILE: csv_writer(COLUMNS),
                                             SUMMARY_FILE: lambda _rows, path: csv_writer(columns)(summary, path)})
    print(pooled_table(summary))
    print(f"wrote {', '.join(map(str, written))}")
    return EXIT_OK
