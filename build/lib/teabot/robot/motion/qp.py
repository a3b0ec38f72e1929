"""The differential-IK quadratic program of mink, handed to daqp in its compact form.

mink's ``solve_ik`` stacks every limit as dense inequality rows ``G dq <= h``: the joint
position and joint speed limits become four identity blocks (56 rows for 14 joints) and each
collision-avoidance limit one row per geom pair, ``h = inf`` for the pairs out of detection
range (most of them). The solution is the same when the identity blocks are passed as daqp's
simple bounds ``lower <= dq <= upper`` and the rows with ``h = inf`` are left out, and the QP is
then a few rows instead of ~190: this halves the cost of an IK step, which runs every control
tick. The bounds are computed directly rather than read off mink's dense rows, and the collision
rows only for the geom pairs that survive mink's broadphase (one vectorised pass over both
limits' pairs), with mink's own operations: the same rows, bit for bit, at a fraction of the cost.
"""

from __future__ import annotations

from typing import Callable, Sequence

import daqp
import mink
import mujoco
import numpy as np
from mink.limits.collision_avoidance_limit import compute_contact_normal_jacobian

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
        self._box_bounds = [_box_bounds(limit, configuration) for limit in self.box_limits]
        # Limits on every dof in order need no scatter into the bound vectors.
        self._on_all_dofs = all(np.array_equal(limit.indices, np.arange(nv)) for limit in self.box_limits)
        self._no_rows = np.zeros((0, nv))
        self._senses: dict[int, np.ndarray] = {}  # daqp's constraint kinds (all 0: inequality) by count
        mergeable = self.row_limits and all(
            isinstance(limit, mink.CollisionAvoidanceLimit) and hasattr(limit, "_ss_g1") for limit in self.row_limits
        )
        self._collision_rows = _CollisionRows(self.row_limits) if mergeable else None

    def solve(self, configuration: mink.Configuration, tasks: Sequence[mink.Task], dt: float) -> np.ndarray:
        """The joint velocity ``dq / dt`` (nv,) that solves the QP at ``configuration``.

        The objective is mink's: with each task's weighted Jacobian ``W_i J_i``, weighted error
        ``W_i e_i`` and Levenberg-Marquardt term ``mu_i`` stacked into ``A`` and ``b``,
        ``H = A' A + (damping + sum mu_i) I`` and ``c = -A' b``. Raises ``mink.NoSolutionFound``
        when daqp reports no optimum (e.g. infeasible limits).
        """
        residuals = [task.compute_qp_residual(configuration) for task in tasks]
        jacobian = np.concatenate([r[0] for r in residuals])
        error = np.concatenate([r[1] for r in residuals])
        hessian = jacobian.T @ jacobian
        hessian.flat[:: configuration.nv + 1] += self.damping + sum(r[2] for r in residuals)
        linear = -(error @ jacobian)

        lower, upper = self._box(configuration, dt)
        if self._collision_rows is not None:
            matrix, bound = self._collision_rows(configuration, dt)
        else:
            matrix, bound = self._generic_rows(configuration, dt)
        if len(bound):
            bupper = np.concatenate([upper, bound])
            blower = np.concatenate([lower, np.full(len(bound), -_INFINITY)])
        else:
            matrix, bupper, blower = self._no_rows, upper, lower
        sense = self._senses.get(len(bupper))
        if sense is None:
            sense = self._senses[len(bupper)] = np.zeros(len(bupper), dtype=np.intc)
        dq, _, exitflag, _ = daqp.solve(hessian, linear, matrix, bupper, blower, sense)
        if exitflag <= 0:
            raise mink.NoSolutionFound("daqp")
        return dq / dt

    def _box(self, configuration: mink.Configuration, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """``(lower, upper)`` on dq: the tightest of the box limits' bounds, dof by dof."""
        if self._on_all_dofs and self._box_bounds:
            upper, lower = self._box_bounds[0](configuration, dt)
            for bounds in self._box_bounds[1:]:
                limit_upper, limit_lower = bounds(configuration, dt)
                upper, lower = np.minimum(upper, limit_upper), np.maximum(lower, limit_lower)
            return lower, upper
        lower, upper = self._bounds
        lower.fill(-_INFINITY)
        upper.fill(_INFINITY)
        for limit, bounds in zip(self.box_limits, self._box_bounds):
            limit_upper, limit_lower = bounds(configuration, dt)
            upper[limit.indices] = np.minimum(upper[limit.indices], limit_upper)
            lower[limit.indices] = np.maximum(lower[limit.indices], limit_lower)
        return lower, upper

    def _generic_rows(self, configuration: mink.Configuration, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """The finite rows of the row limits, limit after limit, for limits :class:`_CollisionRows` does not merge."""
        rows, row_bounds = [], []
        for limit in self.row_limits:
            matrix, bound = _active_rows(limit, configuration, dt)
            if len(bound):
                rows.append(matrix)
                row_bounds.append(bound)
        if not rows:
            return self._no_rows, np.zeros(0)
        return np.vstack(rows), np.concatenate(row_bounds)


BoxBounds = Callable[[mink.Configuration, float], tuple[np.ndarray, np.ndarray]]


def _box_bounds(limit: mink.Limit, configuration: mink.Configuration) -> BoxBounds:
    """``(upper, lower)`` of ``limit``'s dofs as a function of (configuration, dt).

    The generic form reads them off ``compute_qp_inequalities`` (rows ``[P; -P]``). For the
    two limits of this IK it is computed directly, a few microseconds instead of tens, each
    tick: a ``VelocityLimit`` is ``+-v_max dt``; a ``ConfigurationLimit`` on hinge and slide
    joints only (``nq == nv``, qpos address = dof address) is ``gain (q_max - q)`` and
    ``-gain (q - q_min)``, which is what ``mj_differentiatePos`` gives for such joints.
    """
    k = len(limit.indices)

    def generic(configuration: mink.Configuration, dt: float) -> tuple[np.ndarray, np.ndarray]:
        h = limit.compute_qp_inequalities(configuration, dt).h
        return h[:k], -h[k:]

    model = configuration.model
    if isinstance(limit, mink.VelocityLimit):
        speeds = np.asarray(limit.limit, dtype=float)
        return lambda configuration, dt: (speeds * dt, -speeds * dt)
    simple_joints = np.isin(model.jnt_type, (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE)).all()
    if isinstance(limit, mink.ConfigurationLimit) and model.nq == model.nv and simple_joints:
        indices = np.asarray(limit.indices)
        q_max, q_min, gain = limit.upper[indices], limit.lower[indices], limit.gain

        def joint_range(configuration: mink.Configuration, dt: float) -> tuple[np.ndarray, np.ndarray]:
            q = configuration.data.qpos[indices]
            return gain * (q_max - q), -(gain * (q - q_min))  # mink's operations, bit for bit

        return joint_range
    return generic


def _active_rows(limit: mink.Limit, configuration: mink.Configuration, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The rows of ``limit`` with a finite bound, in row order: ``(G, h)``.

    For a ``mink.CollisionAvoidanceLimit`` only the geom pairs that survive mink's own
    broadphase are evaluated, with mink's formulas (a pair within the detection distance
    bounds ``n . (J_b - J_a) dq`` by ``gain (d - d_min) / dt`` plus the relaxation, or by the
    relaxation alone once inside the clearance); the generic path builds a row for every
    pair (~100 here, nearly all ``h = inf``) and filters. Same rows, same order.
    """
    if isinstance(limit, mink.CollisionAvoidanceLimit) and hasattr(limit, "_broadphase_survivors"):
        return _collision_rows(limit, configuration, dt)
    constraint = limit.compute_qp_inequalities(configuration, dt)
    if constraint.h is None:
        return np.zeros((0, configuration.nv)), np.zeros(0)
    active = np.isfinite(constraint.h)
    return constraint.G[active], constraint.h[active]


def _collision_rows(
    limit: mink.CollisionAvoidanceLimit, configuration: mink.Configuration, dt: float
) -> tuple[np.ndarray, np.ndarray]:
    model, data = limit.model, configuration.data
    if limit.broadphase and limit.max_num_contacts >= limit.broadphase_min_pairs:
        indices = np.sort(limit._broadphase_survivors(data))
    else:
        indices = range(limit.max_num_contacts)
    pairs = [_pair_row(limit, data, idx, dt) for idx in indices]
    return _stack_rows([pair for pair in pairs if pair is not None], model.nv)


def _pair_row(
    limit: mink.CollisionAvoidanceLimit, data: mujoco.MjData, pair: int, dt: float
) -> tuple[np.ndarray, float] | None:
    """The row and bound of geom pair ``pair`` of ``limit``, as mink builds them, or ``None``
    when the pair is beyond the detection distance (its bound would be infinite)."""
    model = limit.model
    geom1, geom2 = limit.geom_id_pairs[pair]
    distmax, min_dist = limit.collision_detection_distance, limit.minimum_distance_from_collisions
    dist = mujoco.mj_geomDistance(model, data, geom1, geom2, distmax, limit._fromto)
    if abs(dist - distmax) < 1e-12:
        return None
    row = compute_contact_normal_jacobian(
        model, data, geom1, geom2, limit._fromto, limit._normal, limit._jac1, limit._jac2
    )
    if dist > min_dist:
        bound = limit.gain * (dist - min_dist) / dt + limit.bound_relaxation
    else:
        bound = limit.bound_relaxation
    return (-1.0 if dist >= 0 else 1.0) * row, bound


def _stack_rows(pairs: Sequence[tuple[np.ndarray, float]], nv: int) -> tuple[np.ndarray, np.ndarray]:
    if not pairs:
        return np.zeros((0, nv)), np.zeros(0)
    rows, bounds = zip(*pairs)
    return np.array(rows), np.array(bounds)


class _CollisionRows:
    """The active rows of several ``mink.CollisionAvoidanceLimit``, limit after limit, each in
    row order, as :func:`_collision_rows` gives them one limit at a time, with mink's
    broadphase (bounding spheres, or a plane and a bounding sphere, within the detection
    distance) done for all limits' pairs in one vectorised pass.

    Every pair has a key ``limit * stride + pair``; the broadphase fills a boolean mask over
    the keys (whose non-zeros come out sorted, so no sort is needed) from one gather of the
    sphere pairs' centres. A plane on a body welded to the world (the table top) never moves:
    its normal ``n`` and offset ``n . p`` are read once, and its test ``n . (x - p) <= r`` is one
    product per tick.
    """

    def __init__(self, limits: Sequence[mink.CollisionAvoidanceLimit]) -> None:
        self.limits = list(limits)
        stride = max(limit.max_num_contacts for limit in self.limits) + 1
        keep, ss, pg = [], [], []
        for k, limit in enumerate(self.limits):
            key = k * stride
            if not (limit.broadphase and limit.max_num_contacts >= limit.broadphase_min_pairs):
                keep.append(key + np.arange(limit.max_num_contacts))
                continue
            margin = limit.collision_detection_distance
            keep.append(key + np.asarray(limit._keep_idx, dtype=int))
            bound = limit._ss_rsum + margin
            ss.append((key + limit._ss_idx, limit._ss_g1, limit._ss_g2, bound * bound))
            pg.append((key + limit._pg_idx, limit._pg_plane, limit._pg_other, margin + limit._pg_rother))
        self.stride = stride
        self._always = np.zeros(stride * len(self.limits), dtype=bool)
        for keys in keep:
            self._always[keys] = True
        self._ss_keys, g1, g2, self._ss_bound2 = (
            [np.concatenate(column) for column in zip(*ss)] if ss else [np.zeros(0, dtype=int)] * 3 + [np.zeros(0)]
        )
        self._ss_geoms = np.concatenate([g1, g2])  # first centres, then second centres
        self._n_ss = len(g1)
        self._pg_keys, self._pg_plane, self._pg_other, self._pg_threshold = (
            [np.concatenate(column) for column in zip(*pg)] if pg else [np.zeros(0, dtype=int)] * 3 + [np.zeros(0)]
        )
        model = self.limits[0].model
        self._static_planes = bool(np.all(model.body_weldid[model.geom_bodyid[self._pg_plane]] == 0))
        self._plane_normal: np.ndarray | None = None  # (P, 3) and (P,), read at the first call
        self._plane_offset: np.ndarray | None = None

    def _planes(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """Each plane pair's plane normal (the z-axis of the plane's frame) and ``n . p``."""
        if self._plane_normal is not None:
            return self._plane_normal, self._plane_offset
        normal = data.geom_xmat[self._pg_plane][:, [2, 5, 8]]
        offset = np.einsum("ij,ij->i", normal, data.geom_xpos[self._pg_plane])
        if self._static_planes:
            self._plane_normal, self._plane_offset = normal, offset
        return normal, offset

    def survivors(self, data: mujoco.MjData) -> np.ndarray:
        """Keys ``limit * stride + pair`` of the pairs to evaluate, sorted."""
        xpos = data.geom_xpos
        mask = self._always.copy()
        if self._n_ss:
            centres = xpos[self._ss_geoms]
            diff = centres[: self._n_ss] - centres[self._n_ss :]
            mask[self._ss_keys] = np.einsum("ij,ij->i", diff, diff) <= self._ss_bound2
        if len(self._pg_keys):
            normal, offset = self._planes(data)
            mask[self._pg_keys] = np.einsum("ij,ij->i", normal, xpos[self._pg_other]) - offset <= self._pg_threshold
        return np.flatnonzero(mask)

    def __call__(self, configuration: mink.Configuration, dt: float) -> tuple[np.ndarray, np.ndarray]:
        data = configuration.data
        pairs = []
        for key in self.survivors(data).tolist():
            k, pair = divmod(key, self.stride)
            row = _pair_row(self.limits[k], data, pair, dt)
            if row is not None:
                pairs.append(row)
        return _stack_rows(pairs, configuration.nv)
