"""Learners: task-precedence-graph features, R-MaxEnt and baselines (numpy/scipy/scikit-learn).

Nothing in this package knows about tea or MuJoCo. A demonstration is a pair
``(states (T, d), actions (T,))`` of action indices; see :mod:`learners.demos`.
"""

from learners.bc import BehaviorCloning
from learners.demos import Demo, drop_idle_steps
from learners.features import PrecedenceFeatures, StateActionFeatures, TPGFeatures
from learners.planning import plan
from learners.rmaxent import MaxEnt, RMaxEnt
from learners.termination import TerminationFeatures
from learners.tpg import PrecedenceGraph, build_precedence_graph

__all__ = [
    "BehaviorCloning",
    "Demo",
    "MaxEnt",
    "PrecedenceFeatures",
    "PrecedenceGraph",
    "RMaxEnt",
    "StateActionFeatures",
    "TerminationFeatures",
    "TPGFeatures",
    "build_precedence_graph",
    "drop_idle_steps",
    "plan",
]
