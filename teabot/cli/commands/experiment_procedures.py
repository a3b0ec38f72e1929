"""``teabot experiment procedures``: the detection study on generated procedures (its argparse only;
the study is :func:`teabot.experiments.procedure_detection.run_procedure_detection`)."""

from __future__ import annotations

import argparse

from teabot.cli import EXIT_OK, bad_input, comma_list, output_path

SUMMARY_FILE, RESULTS_FILE = "summary.csv", "results.csv"


def _pairs(text: str) -> tuple[tuple[int, int], ...]:
    try:
        return tuple((int(n), int(d)) for n, d in (part.split("x") for part in text.split(",") if part.strip()))
    except ValueError:
        raise ValueError(f"--shapes are NxD pairs such as 8x12,20x40, got {text!r}") from None


def register(sub: argparse._SubParsersAction) -> None:
    from teabot.experiments.procedure_detection import DEFAULT_K_SHARES, DEFAULT_METHODS, DEFAULT_SHAPES, MIXTURES, PEOPLE

    parser = sub.add_parser("procedures", help="detection on generated procedures, beside the baselines",
                            description="Detection on generated procedures (partial orders, habits, mistakes "
                                        "each made differently), every method beside the baselines.")
    parser.add_argument("--out", required=True, type=output_path, help="output directory (created if missing)")
    parser.add_argument("--shapes", default=",".join(f"{n}x{d}" for n, d in DEFAULT_SHAPES),
                        help="comma-separated STEPSxDEMOS (default %(default)s)")
    parser.add_argument("--k-shares", default=",".join(map(str, DEFAULT_K_SHARES)),
                        help="comma-separated shares of D that are wrong (default %(default)s)")
    parser.add_argument("--mixtures", default=",".join(MIXTURES), help="comma-separated mistake mixtures (default %(default)s)")
    parser.add_argument("--methods", default=",".join(DEFAULT_METHODS), help="comma-separated methods (default %(default)s)")
    parser.add_argument("--people", default=",".join(PEOPLE),
                        help="few (a participant per six demonstrations, each with a habit) and/or each (every "
                             "demonstration its own participant) (default %(default)s)")
    parser.add_argument("--seeds", type=int, default=8, help="studies per cell (default 8)")
    parser.add_argument("--first-seed", type=int, default=0, help="seeds FIRST ... FIRST + N - 1 (default 0)")
    parser.add_argument("--workers", type=int, default=1, help="processes (default 1)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from teabot.experiments.procedure_detection import (COLUMNS, ProcedureStudyConfig, run_procedure_detection,
                                                        summarise, summary_table)
    from teabot.run.output import check_writable_folder, csv_writer, write_results

    with bad_input():
        config = ProcedureStudyConfig(shapes=_pairs(args.shapes),
                                      k_shares=comma_list(args.k_shares, float, "--k-shares"),
                                      mixtures=comma_list(args.mixtures, str, "--mixtures"),
                                      methods=comma_list(args.methods, str, "--methods"),
                                      people=comma_list(args.people, str, "--people"), seeds=args.seeds,
                                      first_seed=args.first_seed)
        if args.workers < 1:
            raise ValueError(f"--workers must be >= 1, got {args.workers}")
        check_writable_folder(args.out, files=(RESULTS_FILE, SUMMARY_FILE))
    rows = run_procedure_detection(config, workers=args.workers)
    summary = summarise(rows)
    written = write_results(args.out, rows, {RESULTS_FILE: csv_writer(COLUMNS),
                                             SUMMARY_FILE: lambda _rows, path: csv_writer(list(summary[0]))(summary, path)})
    print(summary_table(rows))
    print(f"wrote {', '.join(map(str, written))}")
    return EXIT_OK
