"""The R-MaxEnt objective of the paper's Fig. 2, on aggregated rows.

For a log-linear policy π_λ(a|s) = exp(λ·f(s,a)) / z_λ(s) and D demonstrations, the
mean log-likelihood of demonstration d over its own steps (p̃(s, d) uniform over them) is

    ℓ_d(λ) = (1/T_d) Σ_t log π_λ(a_dt | s_dt),

and the problem of Fig. 2, with an L2 term on λ (see :class:`learners.RMaxEnt` for why), is

    min_{λ, w}  Λ(λ, w) = -(1/M) Σ_d w_d ℓ_d(λ) + (α/2) ‖λ‖²,
    s.t.        Σ_d w_d = M,  0 ≤ w_d ≤ 1.

ℓ_d only depends on how often each distinct (state, action) pair occurs in d, so the
steps are aggregated: U distinct states, a sparse count matrix C (D × U·A) with
C[d, (u, a)] = #{t : s_dt = u, a_dt = a} / T_d, and ℓ(λ) = C · vec(log π_λ). For fixed
w the row weights v = Cᵀw turn the λ-problem into weighted multinomial logistic
regression over at most U·A rows, whose cost does not grow with D.

C is a ``scipy.sparse`` CSR matrix: its products sum each row's non-zeros in order, so
identical demonstrations get bit-identical ℓ_d and ties between them stay ties (a BLAS
product of a dense C does not promise that).

The features of the U·A rows are kept dense, or as CSR when they are large and mostly zero:
per-action maps such as the paper's TPG features are zero outside their action's block, so
about 1/A of the U·A·K entries is non-zero, and K itself grows with the square of the number
of steps. Small problems (the tea task's) stay dense, so their arithmetic does not change.
"""

from __future__ import annotations

import numpy as np
from scipy import sparse

from learners.demos import StackedDemos

# Rows (u, a) go sparse when f has at least this many entries and at most this share non-zero.
SPARSE_MIN_ENTRIES = 1 << 20
SPARSE_MAX_DENSITY = 0.1


def _rows(flat: np.ndarray) -> np.ndarray | sparse.csr_matrix:
    """``flat`` (U·A, K) as it is, or as CSR when it is large and sparse (see the module docstring)."""
    if flat.size >= SPARSE_MIN_ENTRIES and np.count_nonzero(flat) <= SPARSE_MAX_DENSITY * flat.size:
        return sparse.csr_matrix(flat)
    return flat


class LogLinearProblem:
    """Features of the distinct states and the per-demonstration counts of Fig. 2.

    ``features``: (U, A, K), f(s_u, a) for every distinct state ``s_u`` and action ``a``.
    ``counts``: C (D × U·A), row ``d`` the empirical p̃(s, d) π̃(a|s, d).
    """

    def __init__(self, features: np.ndarray, counts: sparse.csr_matrix) -> None:
        self.n_states, self.n_actions, self.n_features = features.shape
        self._flat = _rows(features.reshape(-1, self.n_features))  # (U·A, K)
        self.is_sparse = sparse.issparse(self._flat)
        # S (U × U·A): row u sums state u's actions
        self._by_state = sparse.csr_matrix(
            (np.ones(self.n_states * self.n_actions), (np.repeat(np.arange(self.n_states), self.n_actions),
                                                        np.arange(self.n_states * self.n_actions))),
            shape=(self.n_states, self.n_states * self.n_actions)) if self.is_sparse else None
        self.counts = counts

    @property
    def features(self) -> np.ndarray:
        """f(s_u, a), (U, A, K), dense (built anew from the sparse rows when they are kept so)."""
        flat = self._flat.toarray() if self.is_sparse else self._flat
        return flat.reshape(self.n_states, self.n_actions, self.n_features)

    def _pull(self, v: np.ndarray) -> np.ndarray:
        """Σ_(u,a) v_(u,a) f(s_u, a), (K,), for ``v`` of shape (U·A,)."""
        return self._flat.T @ v if self.is_sparse else v @ self._flat

    def _mean_features(self, pi: np.ndarray) -> np.ndarray:
        """E_π[f(s_u, ·)] = Σ_a π(a|s_u) f(s_u, a), (U, K)."""
        if self.is_sparse:
            return (self._by_state @ self._flat.multiply(pi.reshape(-1, 1))).toarray()
        return (pi[:, :, None] * self.features).sum(axis=1)

    @staticmethod
    def aggregate(stacked: StackedDemos) -> tuple[np.ndarray, np.ndarray]:
        """The distinct states (U, d) and, for every step, the index of its state."""
        unique, inverse = np.unique(stacked.states, axis=0, return_inverse=True)
        return unique, inverse.ravel()

    @classmethod
    def from_steps(cls, features: np.ndarray, state_index: np.ndarray, stacked: StackedDemos) -> "LogLinearProblem":
        """Build the problem from the features of the distinct states and each step's state index."""
        n_states, n_actions, _ = features.shape
        n_rows = n_states * n_actions
        # each step's entry (d, (u, a)), sorted; repeated entries are summed in step order
        entries, entry_of_step = np.unique(stacked.demo_index * n_rows + state_index * n_actions + stacked.actions,
                                           return_inverse=True)
        values = np.bincount(entry_of_step.ravel(), weights=1.0 / stacked.lengths[stacked.demo_index])
        counts = sparse.csr_matrix((values, (entries // n_rows, entries % n_rows)), shape=(stacked.n_demos, n_rows))
        return cls(features, counts)

    @property
    def n_demos(self) -> int:
        return self.counts.shape[0]

    def row_weights(self, w: np.ndarray) -> np.ndarray:
        """v = Cᵀw, the weight of every row (u, a), shape (U, A)."""
        return (self.counts.T @ w).reshape(self.n_states, self.n_actions)

    def log_policy(self, lam: np.ndarray) -> np.ndarray:
        """log π_λ(a | s_u), shape (U, A)."""
        logits = np.asarray(self._flat @ lam).reshape(self.n_states, self.n_actions)
        logits -= logits.max(axis=1, keepdims=True)
        return logits - np.log(np.exp(logits).sum(axis=1, keepdims=True))

    def demo_loglik(self, lam: np.ndarray) -> np.ndarray:
        """ℓ_d(λ) for every demonstration, shape (D,)."""
        return self.counts @ self.log_policy(lam).ravel()

    def demo_loglik_grad(self, lam: np.ndarray) -> np.ndarray:
        """∇_λ ℓ_d(λ) for every demonstration, shape (D, K):
        C · (f(s_u, a) − E_π[f(s_u, ·)]) row by row."""
        pi = np.exp(self.log_policy(lam))
        mean = self._mean_features(pi)  # (U, K)
        if self.is_sparse:  # C·F − (C Sᵀ)·mean, without the dense (U·A, K) residual
            return (self.counts @ self._flat).toarray() - (self.counts @ self._by_state.T) @ mean
        residual = (self.features - mean[:, None, :]).reshape(-1, self.n_features)
        return np.asarray(self.counts @ residual)

    def objective(self, lam: np.ndarray, w: np.ndarray, n_trusted: float, alpha: float) -> float:
        """Λ(λ, w) of Fig. 2 plus (α/2)‖λ‖²."""
        return float(-(w @ self.demo_loglik(lam)) / n_trusted + 0.5 * alpha * lam @ lam)

    def lambda_objective(self, lam: np.ndarray, w: np.ndarray, n_trusted: float,
                         alpha: float) -> tuple[float, np.ndarray]:
        """Λ(·, w) and its gradient in λ for fixed w (convex: weighted logistic regression).

        ∇_λ Λ = -(1/M) Σ_{u,a} (v_ua - v_u π_λ(a|s_u)) f(s_u, a) + αλ,  v = Cᵀw, v_u = Σ_a v_ua.
        """
        row_weights = self.row_weights(w)
        log_pi = self.log_policy(lam)
        value = -np.sum(row_weights * log_pi) / n_trusted + 0.5 * alpha * lam @ lam
        residual = row_weights - row_weights.sum(axis=1, keepdims=True) * np.exp(log_pi)
        grad = -self._pull(residual.reshape(-1)) / n_trusted + alpha * lam
        return float(value), grad

    def lambda_hessian(self, lam: np.ndarray, w: np.ndarray, n_trusted: float, alpha: float) -> np.ndarray:
        """∇²_λ Λ(·, w) = (1/M) Σ_u v_u Cov_{π_λ(·|s_u)}[f(s_u, ·)] + αI (positive semi-definite)."""
        row_weights = self.row_weights(w).sum(axis=1)
        pi = np.exp(self.log_policy(lam))
        mass = (row_weights[:, None] * pi).reshape(-1, 1)  # v_u π(a|s_u) per row (u, a)
        mean = self._mean_features(pi)  # E_π[f(s_u, ·)], (U, K)
        if self.is_sparse:
            second = (self._flat.multiply(mass).T @ self._flat).toarray()
        else:
            second = (self._flat * mass).T @ self._flat
        hessian = (second - (mean * row_weights[:, None]).T @ mean) / n_trusted
        return hessian + alpha * np.eye(self.n_features)

    def joint_objective(self, x: np.ndarray, n_trusted: float, alpha: float) -> tuple[float, np.ndarray]:
        """Λ and its gradient in ``x = [λ, w]`` (for SLSQP); ∂Λ/∂w_d = -ℓ_d(λ)/M."""
        lam, w = x[: self.n_features], x[self.n_features:]
        value, grad_lam = self.lambda_objective(lam, w, n_trusted, alpha)
        grad_w = -self.demo_loglik(lam) / n_trusted
        return value, np.concatenate([grad_lam, grad_w])
