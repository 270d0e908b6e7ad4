"""Soft priorities (backend ``weighted``): one QP with the levels combined by weights.

    min Σ_k ω_k f_k(x) + ½ε‖x‖²   s.t. hard rows

with f_k in the metric of :mod:`wbqp.hqp.problem` (inequality rows through slacks), as pink,
mink and placo do. ``level_weights`` ω_k default to 10^(4 − 2(k − 1)) (1e4, 1e2, 1, …). This
is **not** a strict hierarchy: a lower level trades a higher one in proportion to ω. One QP of
n + Σ m_in variables, hard equality rows eliminated as in :mod:`.nullspace`; the QP engine is
``qp`` (default DAQP). ε (``regularization``, default 1e-10) picks a near-minimum-norm x.
"""

from __future__ import annotations

import numpy as np

from ..linalg import lstsq_and_null
from ..problem import Level, NoSolutionFound
from .base import Backend
from .nullspace import eliminate_hard_equalities, make_engine


class WeightedBackend(Backend):
    name = "weighted"
    filters = False  # the constant λ only (docs/hqp.md, "Damped levels")

    def __init__(self, level_weights=None, qp: str = "daqp", regularization: float = 1e-10):
        self.level_weights = level_weights
        self.engine = make_engine(qp)
        self.eps = regularization

    def solve(self, levels: list[Level], hard: Level | None, n: int):
        self.warn_step_limits(levels)
        self.warn_filters(levels)
        omega = self.level_weights
        if omega is None:
            omega = [10.0 ** (4 - 2 * k) for k in range(len(levels))]
        if len(omega) != len(levels):
            raise NoSolutionFound(1, self.name, f"{len(omega)} level weights for {len(levels)} levels")
        x0, Z = eliminate_hard_equalities(hard, n)
        r = Z.shape[1]
        m = sum(int(np.count_nonzero(lvl.w_in > 0)) for lvl in levels)
        H = np.zeros((r + m, r + m))
        g = np.zeros(r + m)
        rows, lo, hi = [], [], []
        col = r
        for w_k, lvl in zip(omega, levels):
            if lvl.A is not None:
                WA = (lvl.w_eq[:, None] * lvl.A) @ Z
                res0 = lvl.w_eq * (lvl.A @ x0 - lvl.b)
                H[:r, :r] += w_k * WA.T @ WA
                g[:r] += w_k * WA.T @ res0
                if lvl.damping:  # ½λ²‖P x‖², P the projector on row(W A Z) (x₀ ⟂ Z has no part in it)
                    _, _, k_rank, Q = lstsq_and_null(WA, None, full=True)
                    Q1 = Q[:, :k_rank]
                    H[:r, :r] += w_k * lvl.damping**2 * (Q1 @ Q1.T)
            keep = lvl.w_in > 0
            mk = int(keep.sum())
            if mk:
                idx = col + np.arange(mk)
                H[idx, idx] = w_k * lvl.w_in[keep] ** 2
                G = np.zeros((mk, r + m))
                G[:, :r] = lvl.C[keep] @ Z
                G[np.arange(mk), idx] = -1.0
                rows.append(G)
                Cx0 = lvl.C[keep] @ x0
                lo.append(lvl.lower[keep] - Cx0)
                hi.append(lvl.upper[keep] - Cx0)
                col += mk
        if hard is not None and hard.C is not None:
            rows.append(np.hstack([hard.C @ Z, np.zeros((hard.m_in, m))]))
            lo.append(hard.lower - hard.C @ x0)
            hi.append(hard.upper - hard.C @ x0)
        H[np.diag_indices_from(H)] += self.eps
        g[:r] += self.eps * (Z.T @ x0)
        G = np.vstack(rows) if rows else np.zeros((0, r + m))
        out = self.engine.solve(0, H, g, G, np.concatenate(lo) if lo else np.zeros(0), np.concatenate(hi) if hi else np.zeros(0))
        if out is None:
            raise NoSolutionFound(1, self.name, f"the {self.engine.name} QP found no solution")
        return x0 + Z @ out[0][:r], ["weighted"] * len(levels), {"level_weights": list(omega)}
