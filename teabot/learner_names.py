"""The learners by name: the one registry that the commands, the studies and their figures read.

Names only, on purpose: ``teabot --help`` lists them at once, while the estimators behind them
(:mod:`teabot.run.learning`, which imports the learners, scipy and scikit-learn: about 0.7 s)
load when a learner is built. Any other name of the form ``module:callable`` is a plug-in
(``docs/learners.md``).
"""

from __future__ import annotations

__all__ = ["CONTESTANTS", "FEATURES", "LEARNERS", "SOLVERS", "TAKES_M", "VARIANTS"]

# R-MaxEnt, its baselines, then the robust-imitation peers (learners.ileed, .mixture, .segments, .trimmed).
LEARNERS: tuple[str, ...] = ("rmaxent", "maxent", "bc", "ileed", "em", "segments", "itlm")
# The learners given the number to trust, M (the others weigh the demonstrations by themselves).
TAKES_M: tuple[str, ...] = ("rmaxent", "em", "itlm")
SOLVERS: tuple[str, ...] = ("fast", "sqp")  # learners.rmaxent.SOLVERS (tests/test_learn_cli.py holds them equal)
FEATURES: tuple[str, ...] = ("precedence", "tpg")  # the default, and the paper's task-precedence-graph set-up

# A study's variants of a learner, as suffixes: ``-paper`` (the paper's set-up: TPG features, every
# step counted) and ``-auto`` (M not given: the learner estimates it).
VARIANTS: dict[str, tuple[str, ...]] = {"rmaxent": ("auto", "paper", "paper-auto"), "maxent": ("paper",)}
# What the tea studies compare, in the order their tables and figures list them.
CONTESTANTS: tuple[str, ...] = tuple(
    name
    for learner in LEARNERS
    for name in (learner, *(f"{learner}-{variant}" for variant in VARIANTS.get(learner, ())))
)
