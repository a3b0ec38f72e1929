"""How often a study without any mistake holds an order rule that looks like one.

Why ``n_trusted="auto"`` decides only the goal (README, *Detection*): in studies where every
demonstration is correct, count those that contain an order rule of
:mod:`learners.invariants` which a rule-based ``auto`` would have to call a mistake —

* ``single``: broken by exactly one demonstration, kept by every other one it applies to
  (at least 10 of them);
* ``every participant``: kept by each participant in most of its trials, yet broken by at
  least 2 (or 3) demonstrations — what a mistake spread over the participants looks like.

    .venv/bin/python scripts/habit_rules.py [--seeds 30] [--first-seed 2000] [--participants 3 --trials 12]
"""

from __future__ import annotations

import argparse

import numpy as np

from learners.demos import stack_demos
from learners.invariants import RuleTable
from tasks import ACTIONS, generate_study
from teabot.run.learning import demo_arrays


def order_rule_counts(table: RuleTable, groups: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per order rule: breakers, keepers, and whether each participant keeps it in most of its trials."""
    order = ~table.is_goal
    applies, broken = table.applies[:, order], table.broken[:, order]
    kept_by_each = np.ones(applies.shape[1], dtype=bool)
    for group in np.unique(groups):
        mine = groups == group
        kept_by_each &= broken[mine].sum(axis=0) < 0.5 * applies[mine].sum(axis=0)
    breakers = broken.sum(axis=0)
    return breakers, applies.sum(axis=0) - breakers, kept_by_each


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=30)
    parser.add_argument("--first-seed", type=int, default=2000)
    parser.add_argument("--participants", type=int, default=3)
    parser.add_argument("--trials", type=int, default=12)
    parser.add_argument("--hesitation", type=float, default=0.1)
    args = parser.parse_args()
    found = {"single": 0, "every participant, >= 2": 0, "every participant, >= 3": 0}
    for seed in range(args.first_seed, args.first_seed + args.seeds):
        demos = generate_study(args.participants, args.trials, adversarial=0, seed=seed, hesitation=args.hesitation)
        table = RuleTable.from_stacked(stack_demos(demo_arrays(demos), len(ACTIONS)), len(ACTIONS))
        breakers, keepers, kept_by_each = order_rule_counts(table, np.array([d.participant for d in demos]))
        found["single"] += bool(np.any((breakers == 1) & (keepers >= 10)))
        found["every participant, >= 2"] += bool(np.any(kept_by_each & (breakers >= 2)))
        found["every participant, >= 3"] += bool(np.any(kept_by_each & (breakers >= 3)))
    print(f"{args.seeds} studies without mistakes ({args.participants} x {args.trials}, "
          f"hesitation {args.hesitation:.0%}, seeds {args.first_seed}...):")
    for name, count in found.items():
        print(f"  an order rule that looks like a mistake ({name}): {count} studies ({100 * count / args.seeds:.0f} %)")


if __name__ == "__main__":
    main()
