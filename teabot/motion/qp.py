"""The differential-IK quadratic program of mink, handed to daqp in its compact form.

mink's ``solve_ik`` stacks every limit as dense inequality rows ``G dq <= h``: the joint
position and joint speed limits become four identity blocks (56 rows for 14 joints) and each
collision-avoidance limit one row per geom pair, ``h = inf`` for the pairs out of detection
range (most of them). The solution is the same when the identity blocks are passed as daqp's
simple bounds ``lower <= dq <= upper`` and the rows with ``h = inf`` are left out, and the QP is
then a few rows instead of ~190: this halves the cost of an IK step, which runs every control
tick.
"""

from __future__ import annotations

from typing import Sequence

import daqp
import mink
import numpy as np

_INFINITY = 1e30  # daqp's "no bound"


class CompactIK:
    """``min 1/2 dq' H dq + c' dq`` over mink tasks, subject to mink limits.

    Args:
        configuration: the mink configuration the problem is posed at.
        box_limits: limits whose rows are ``[P; -P] dq <= [upper; -lower]`` for a selection ``P``
            of the dofs (``mink.ConfigurationLimit``, ``mink.VelocityLimit``); checked here.
        row_limits: other limits (``mink.CollisionAvoidanceLimit``), passed as general rows.
        damping: Levenberg-Marquardt damping added to the Hessian's diagonal.
    """

    def __init__(
        self,
        configuration: mink.Configuration,
        box_limits: Sequence[mink.Limit],
        row_limits: Sequence[mink.Limit],
        damping: float,
    ) -> None:
        nv = configuration.nv
        for limit in box_limits:
            constraint = limit.compute_qp_inequalities(configuration, 1.0)
            indices = getattr(limit, "indices", None)
            selection = None if indices is None else np.eye(nv)[indices]
            if selection is None or constraint.G is None or not np.array_equal(
                constraint.G, np.vstack([selection, -selection])
            ):
                raise ValueError(f"{type(limit).__name__} is not a box limit on its dofs")
        self.box_limits = list(box_limits)
        self.row_limits = list(row_limits)
        self.damping = damping
        self._bounds = np.empty((2, nv))  # lower, upper

    def solve(self, configuration: mink.Configuration, tasks: Sequence[mink.Task], dt: float) -> np.ndarray:
        """The joint velocity ``dq / dt`` (nv,) that solves the QP at ``configuration``.

        The objective is mink's: with each task's weighted Jacobian ``W_i J_i``, weighted error
        ``W_i e_i`` and Levenberg-Marquardt term ``mu_i`` stacked into ``A`` and ``b``,
        ``H = A' A + (damping + sum mu_i) I`` and ``c = -A' b``. Raises ``mink.NoSolutionFound``
        when daqp reports no optimum (e.g. infeasible limits).
        """
        residuals = [task.compute_qp_residual(configuration) for task in tasks]
        jacobian = np.vstack([r[0] for r in residuals])
        error = np.concatenate([r[1] for r in residuals])
        hessian = jacobian.T @ jacobian
        hessian.flat[:: configuration.nv + 1] += self.damping + sum(r[2] for r in residuals)
        linear = -(error @ jacobian)

        lower, upper = self._bounds
        lower.fill(-_INFINITY)
        upper.fill(_INFINITY)
        for limit in self.box_limits:
            h = limit.compute_qp_inequalities(configuration, dt).h
            k = len(limit.indices)
            upper[limit.indices] = np.minimum(upper[limit.indices], h[:k])
            lower[limit.indices] = np.maximum(lower[limit.indices], -h[k:])

        rows, row_bounds = [], []
        for limit in self.row_limits:
            constraint = limit.compute_qp_inequalities(configuration, dt)
            active = np.isfinite(constraint.h)
            if active.any():
                rows.append(constraint.G[active])
                row_bounds.append(constraint.h[active])
        if rows:
            matrix = np.vstack(rows)
            bupper = np.concatenate([upper, *row_bounds])
            blower = np.concatenate([lower, np.full(len(matrix), -_INFINITY)])
        else:
            matrix, bupper, blower = np.zeros((0, configuration.nv)), upper, lower
        sense = np.zeros(len(bupper), dtype=np.intc)
        dq, _, exitflag, _ = daqp.solve(hessian, linear, matrix, bupper, blower, sense)
        if exitflag <= 0:
            raise mink.NoSolutionFound("daqp")
        return dq / dt
