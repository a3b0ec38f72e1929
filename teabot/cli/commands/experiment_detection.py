"""``teabot experiment detection``: does each learner flag exactly the wrong demonstrations?

Its argparse only; the study is :func:`teabot.experiments.detection.run_detection`.
"""

from __future__ import annotations

import argparse

from tasks.adversaries import KINDS, SPREADS
from teabot.cli.sweep_options import add_tea_study_arguments, run_and_report
from teabot.experiments.detection import DEFAULT_KS, DEFAULT_LEARNERS, DetectionStudy, run_detection
from teabot.usage import bad_input, comma_list, output_path


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("detection", help="how exactly each learner flags the wrong demonstrations",
                            description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, type=output_path, help="output directory (created if missing)")
    parser.add_argument("--seeds", type=int, default=8, help="studies per condition (default 8)")
    parser.add_argument("--first-seed", type=int, default=0, help="seeds FIRST ... FIRST + N - 1 (default 0)")
    parser.add_argument("--kinds", default=",".join(KINDS), help="comma-separated mistakes (default missing,cold)")
    parser.add_argument("--spreads", default=",".join(SPREADS), help="comma-separated spreads (default random,systematic)")
    parser.add_argument("--hesitation", default="0.1", help="comma-separated hesitation rates (default 0.1)")
    parser.add_argument("--k", default=",".join(map(str, DEFAULT_KS)),
                        help=f"comma-separated numbers of wrong demonstrations (default {','.join(map(str, DEFAULT_KS))}: "
                             "k = D is left out by default, with no correct demonstration there is nothing to "
                             "detect; values above D are left out)")
    parser.add_argument("--participants", type=int, default=3, help="participants per study (default 3)")
    parser.add_argument("--trials", type=int, default=12, help="trials per participant (default 12)")
    add_tea_study_arguments(parser, DEFAULT_LEARNERS)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    with bad_input():
        study = DetectionStudy(seeds=args.seeds, first_seed=args.first_seed,
                               kinds=comma_list(args.kinds, str, "--kinds"),
                               spreads=comma_list(args.spreads, str, "--spreads"),
                               hesitations=comma_list(args.hesitation, float, "--hesitation"),
                               ks=comma_list(args.k, int, "--k"), participants=args.participants,
                               trials=args.trials, learners=comma_list(args.learners, str, "--learners"))
    return run_and_report(run_detection, study, args, study.summary)
