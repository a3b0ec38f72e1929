"""The learners' names as the commands offer them, without importing the learners.

``teabot --help`` must stay instant, and :mod:`teabot.run.learning` loads scipy and
scikit-learn (about 0.7 s); these copies of its names are checked against it by
``tests/test_learn_cli.py``.
"""

LEARNERS: tuple[str, ...] = ("rmaxent", "maxent", "bc", "ileed", "em", "segments", "itlm")  # teabot.run.learning.LEARNERS
SOLVERS: tuple[str, ...] = ("fast", "sqp")  # teabot.run.learning.SOLVERS
FEATURES: tuple[str, ...] = ("precedence", "tpg")  # teabot.run.learning.FEATURES
