"""``teabot experiment adversarial``: the paper's Fig. 8 — tea-making accuracy vs adversarial demonstrations.

Its argparse only; the study is :func:`teabot.experiments.adversarial.run_adversarial`.
"""

from __future__ import annotations

import argparse

from tasks.adversaries import KINDS, SPREADS
from teabot.cli.sweep_options import add_tea_study_arguments, run_and_report
from teabot.experiments.adversarial import HESITATIONS, LEARNERS, N_DEMOS, AdversarialStudy, run_adversarial
from teabot.usage import bad_input, comma_list, output_path


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("adversarial", help="Fig. 8: tea-making accuracy of R-MaxEnt, MaxEnt and BC vs the "
                                                "number of adversarial demonstrations",
                            description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, type=output_path, help="output directory (created if missing)")
    parser.add_argument("--seeds", type=int, default=3, help="studies per condition, seeds 0 ... N-1 (default 3)")
    parser.add_argument("--k-step", type=int, default=1, help="step in the number of adversarial demonstrations "
                                                             f"0, S, 2S, ... {N_DEMOS} (default 1)")
    parser.add_argument("--hesitation", default=",".join(str(h) for h in HESITATIONS),
                        help="comma-separated per-action hesitation rates (default 0.0,0.1,0.2)")
    parser.add_argument("--spread", default=",".join(SPREADS),
                        help="comma-separated spreads (default random,systematic)")
    parser.add_argument("--kind", choices=KINDS, default="missing",
                        help="missing: ingredients left out (the paper's, default); cold: water poured before it boiled")
    add_tea_study_arguments(parser, LEARNERS)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    with bad_input():
        study = AdversarialStudy(seeds=args.seeds, k_step=args.k_step,
                                 hesitations=comma_list(args.hesitation, float, "--hesitation"),
                                 spreads=comma_list(args.spread, str, "--spread"), kind=args.kind,
                                 learners=comma_list(args.learners, str, "--learners"))
    return run_and_report(run_adversarial, study, args, study.summary)
