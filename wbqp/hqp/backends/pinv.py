"""The report's reference formulation (backend ``pinv``): recursive nullspace projection.

Siciliano–Slotine form of eq. 16–17 with damped pseudo-inverses, equality rows only:

    x₀ = 0, N₀ = I;   for k = 1..p:  J = W_k A_k,  x ← x + (J N)^†_λ (W_k b_k − J x),  N ← N − (J N)^† (J N)

with (M)^†_λ = Mᵀ(M Mᵀ + λ² I)⁻¹ for the task step and the exact pseudo-inverse (a
rank-revealing QR, rank tolerance 1e-9) for the projector, as is common practice: with
the damped one in the projector too, N keeps a remainder ≈ λ²/σ² that the next level's
damped inverse amplifies (measured: costs of 1e11 on the random families). (M)^†_λ is
computed on row(M) only (:func:`_damped_pinv_and_rowspace`), λ = ``damping`` (default
1e-6). Damping biases
the solution by O(λ²/σ²) where σ is the smallest singular value of a projected level: the
reference formulation is exact only for well-conditioned projections. Hard
equality rows form level 0. Inequalities cannot be expressed: level inequality rows are
ignored, and hard inequality rows that are simple bounds (one unit entry) are enforced by
clipping x afterwards; a level whose projected matrix J N is round-off (‖J N‖ ≤ 1e-9‖J‖:
no freedom left) is skipped; ``info["hard_violation_before_clip"]`` and the Solution's
``hard_violation`` report what that leaves. Cost: O(p·n²·m) dense algebra, no QP.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from ..linalg import lstsq_and_null
from ..problem import Level
from .base import Backend


def _damped_pinv_and_rowspace(M: np.ndarray, damping: float):
    """(M^†_λ, Q₁): the damped pseudo-inverse restricted to row(M), and an orthonormal basis of row(M).

    With Mᵀ P = Q R (rank-revealing QR, rank k) and B = M Q₁ (full column rank):
    M^†_λ = Q₁ (BᵀB + λ²I)⁻¹ Bᵀ — the damped least-squares inverse on the directions M
    actually has (equal to Mᵀ(MMᵀ + λ²I)⁻¹ in exact arithmetic), without amplifying the
    round-off directions of a rank-deficient M by 1/λ².
    """
    _, _, k, Q = lstsq_and_null(M, None, full=True)
    Q1 = Q[:, :k]
    if k == 0:
        return np.zeros(M.T.shape), Q1
    B = M @ Q1
    G = B.T @ B
    G[np.diag_indices_from(G)] += damping**2
    return Q1 @ scipy.linalg.cho_solve(scipy.linalg.cho_factor(G, check_finite=False), B.T, check_finite=False), Q1


class PinvBackend(Backend):
    name = "pinv"
    filters = False  # the constant λ only (docs/hqp.md, "Damped levels")

    def __init__(self, damping: float = 1e-6):
        self.damping = damping

    def solve(self, levels: list[Level], hard: Level | None, n: int):
        self.warn_step_limits(levels)
        self.warn_filters(levels)
        x = np.zeros(n)
        N = np.eye(n)
        stack = ([hard] if hard is not None and hard.A is not None else []) + list(levels)
        for lvl in stack:
            if lvl.A is None:
                continue
            J = lvl.w_eq[:, None] * lvl.A
            JN = J @ N
            if np.linalg.norm(JN) <= 1e-9 * max(1.0, np.linalg.norm(J)):
                continue  # no freedom left for this level: N J is round-off, not a direction
            P, Q1 = _damped_pinv_and_rowspace(JN, max(self.damping, lvl.damping))
            x = x + P @ (lvl.w_eq * lvl.b - J @ x)
            # the projector is the exact one, N − (JN)^†(JN) = N − Q₁Q₁ᵀ: a damped one leaves
            # N ≈ λ²/σ² behind, which the next damped inverse amplifies without bound
            N = N - Q1 @ Q1.T
        info = {}
        status = ["optimal (equalities only)" if lvl.C is None else "inequalities ignored" for lvl in levels]
        if hard is not None and hard.C is not None:
            info["hard_violation_before_clip"] = float(np.max(hard.violation(x), initial=0.0))
            for row, lo, hi in zip(hard.C, hard.lower, hard.upper):
                nz = np.flatnonzero(row)
                if nz.size == 1 and row[nz[0]] != 0:
                    i, a = nz[0], row[nz[0]]
                    lo_x, hi_x = sorted((lo / a, hi / a))
                    x[i] = min(max(x[i], lo_x), hi_x)
        return x, status, info
