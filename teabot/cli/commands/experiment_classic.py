"""``teabot experiment classic``: Mountain-Car / Acrobot with 0 ... 6 adversarial demonstrations of 6.

Writes ``results.csv`` (one row per seed, number of adversarial demonstrations and
learner; each cell's ``fit_seconds`` in ``timings.csv``), ``returns.png`` (Fig. 3(a-b): return and held-out accuracy, expert and random
returns as reference lines) and ``fit_times.png`` (Fig. 3(c)) into ``--out``, and prints
the mean return per learner. The files appear only when the whole sweep has finished; the
cells run on :mod:`teabot.experiments.cells` (``--workers``, ``--ray``), journaled (``--resume``).
Its argparse only; the study is :func:`teabot.experiments.classic.sweep.run_classic`.
"""

from __future__ import annotations

import argparse

from teabot.cli.sweep_options import add_engine_arguments, run_and_report
from teabot.usage import UsageError, bad_input, output_path


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "classic",
        help="Mountain-Car / Acrobot: R-MaxEnt, MaxEnt and BC vs the number of adversarial demonstrations",
        description=__doc__.splitlines()[0],
    )
    parser.add_argument("--env", required=True, help="mountaincar | acrobot")
    parser.add_argument("--out", required=True, type=output_path, help="output directory (created if missing)")
    parser.add_argument("--seeds", type=int, default=3, help="repetitions of the sweep, seeds 0 ... N-1 (default 3)")
    parser.add_argument("--features", default="onehot",
                        help="onehot: state ⊗ one-hot action, as in the paper (default); rbf: Gaussian bumps added")
    parser.add_argument("--adversarial", default=None,
                        help="comma-separated numbers of adversarial demonstrations (default: 0,1,...,6)")
    parser.add_argument("--alpha", type=float, default=None,
                        help="L2 weight on lambda for rmaxent and maxent (default 1e-4: near the paper's unregularised problem)")
    parser.add_argument("--episodes", type=int, default=20, help="evaluation episodes per policy (default 20)")
    parser.add_argument("--learners", default="rmaxent,maxent,bc",
                        help="comma-separated learners: rmaxent, maxent, bc (default), the peers ileed, em, segments, "
                             "itlm, or module:callable plug-ins (docs/learners.md)")
    add_engine_arguments(parser)
    parser.set_defaults(func=run)


def _parse_counts(text: str | None) -> tuple[int, ...]:
    if text is None:
        return ()
    try:
        return tuple(int(part) for part in text.split(","))
    except ValueError:
        raise UsageError(f"--adversarial must be comma-separated integers, got {text!r}") from None


def run(args: argparse.Namespace) -> int:
    from teabot.experiments.classic.study import ClassicStudy, summary
    from teabot.experiments.classic.sweep import run_classic

    options = {} if args.alpha is None else {"alpha": args.alpha}
    with bad_input():
        study = ClassicStudy(env=args.env, seeds=args.seeds, features=args.features,
                             n_adversarial=_parse_counts(args.adversarial), n_eval_episodes=args.episodes,
                             learners=tuple(name.strip() for name in args.learners.split(",") if name.strip()),
                             **options)
    return run_and_report(run_classic, study, args, summary)
