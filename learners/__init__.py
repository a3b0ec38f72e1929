"""Learners: task-precedence-graph features, R-MaxEnt and baselines (numpy/scipy only).

Nothing in this package knows about tea or MuJoCo.
"""
