"""How often a generated procedure study without any mistake looks, to ``auto``, like one with mistakes.

Why ``n_trusted="auto"`` flags only the goal (a coordinate the others reach) and lists order and
repeat breakers as *unsure* (:mod:`learners.support`): in studies where every demonstration is
correct (:func:`tasks.procedures.generate_procedure_study`, k = 0), count those with a
demonstration that breaks, alone, a rule of :mod:`learners.order_rules` which every other
demonstration it applies to keeps (at least 3 of them, ``learners.support.MIN_OTHERS``):

* ``after`` — a step taken before a coordinate that every other demonstration sets first: what
  an order mistake (``early``, ``late``, ``swap``) looks like;
* ``once`` — a step taken again once its effect is set, which no other demonstration taking it
  repeats: what a ``double`` looks like (correct ones repeat the steps that are repeatable);
* ``end`` — a coordinate every other demonstration ends with left unset: a skipped step.

An ``auto`` that flagged such breakers would flag something in that share of mistake-free studies
(the target is at most 5 %). Printed per people × shape, over ``--seeds`` studies each.

    .venv/bin/python scripts/procedure_ambiguity.py [--seeds 16] [--first-seed 9100]
"""

from __future__ import annotations

import argparse

import numpy as np

from learners.demos import stack_demos
from learners.order_rules import OrderRules
from learners.support import lone_breakers
from tasks.procedures import ProcedureStudyDesign, generate_procedure_study

SHAPES = ((8, 12), (12, 24), (20, 40))
KINDS = ("after", "once", "end")


def lone_breakers_of(rules: OrderRules, kind: str) -> np.ndarray:
    """(D,) bool: who breaks, alone, a rule of ``kind`` that every other demonstration it applies to
    keeps (:func:`learners.support.lone_breakers` on those rules, everyone trusted)."""
    columns = np.array([rule[0] == kind for rule in rules.rules], dtype=bool)
    of_kind = OrderRules(rules=tuple(r for r, keep in zip(rules.rules, columns) if keep),
                         applies=rules.applies[:, columns], broken=rules.broken[:, columns], at=rules.at[:, columns])
    return lone_breakers(of_kind, np.ones(len(rules.applies), dtype=bool))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=16, help="studies per people × shape (default 16)")
    parser.add_argument("--first-seed", type=int, default=9100, help="the first seed (default 9100)")
    args = parser.parse_args()
    print(f"{'people':<6} {'shape':>6} " + " ".join(f"{kind + ': studies':>15} {'demos':>6}" for kind in KINDS))
    for people in ("few", "each"):
        for n_steps, n_demos in SHAPES:
            studies, demos = {kind: [] for kind in KINDS}, {kind: [] for kind in KINDS}
            for seed in range(args.first_seed, args.first_seed + args.seeds):
                study = generate_procedure_study(ProcedureStudyDesign(
                    n_steps=n_steps, n_demos=n_demos, n_wrong=0, seed=seed,
                    participants=n_demos if people == "each" else None))
                rules = OrderRules.from_stacked(stack_demos(study.arrays(), n_steps), n_steps)
                for kind in KINDS:
                    alone = lone_breakers_of(rules, kind)
                    studies[kind].append(alone.any())
                    demos[kind].append(alone.mean())
            print(f"{people:<6} {f'{n_steps}x{n_demos}':>6} " + " ".join(
                f"{np.mean(studies[kind]):>15.0%} {np.mean(demos[kind]):>6.1%}" for kind in KINDS))


if __name__ == "__main__":
    main()
