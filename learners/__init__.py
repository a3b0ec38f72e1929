"""Learners: task-precedence-graph features, R-MaxEnt, baselines and robust-imitation peers
(numpy/scipy/scikit-learn).

Nothing in this package knows about tea or MuJoCo. A demonstration is a pair
``(states (T, d), actions (T,))`` of action indices; see :mod:`learners.demos`. Every
estimator follows the protocol of :mod:`learners.estimator` (scikit-learn estimators with
``fit(demos, groups=None)``, ``predict_proba``, ``weights_``).
"""

from learners.bc import BehaviorCloning
from learners.demos import Demo, drop_idle_steps
from learners.estimator import DemoEstimator
from learners.features import PrecedenceFeatures, StateActionFeatures, TPGFeatures
from learners.ileed import ILEED
from learners.longest import LongestDemos
from learners.mixture import ExpertAdversaryEM
from learners.planning import plan
from learners.rmaxent import MaxEnt, RMaxEnt
from learners.segments import SegmentFilter
from learners.surprise import SurpriseDetector, wrong_steps
from learners.task_graph import LearnedTaskGraph, broken_edges, edge_scores, learn_task_graph
from learners.termination import TerminationFeatures
from learners.tpg import PrecedenceGraph, build_precedence_graph
from learners.trimmed import TrimmedBC

__all__ = [
    "BehaviorCloning",
    "Demo",
    "DemoEstimator",
    "ExpertAdversaryEM",
    "ILEED",
    "LearnedTaskGraph",
    "LongestDemos",
    "MaxEnt",
    "PrecedenceFeatures",
    "PrecedenceGraph",
    "RMaxEnt",
    "SegmentFilter",
    "StateActionFeatures",
    "SurpriseDetector",
    "TerminationFeatures",
    "TPGFeatures",
    "TrimmedBC",
    "broken_edges",
    "build_precedence_graph",
    "drop_idle_steps",
    "edge_scores",
    "learn_task_graph",
    "plan",
    "wrong_steps",
]
