"""Rank-revealing QR helpers shared by the exact backends.

Written here because scipy offers the factorisation (``geqp3``) but not these uses of it:
a minimum-norm least-squares solve together with the nullspace basis from one QR, and
active-set polishing of a QP solution.

Everything here is one column-pivoted Householder QR (LAPACK ``geqp3`` through
scipy), never an SVD: the rank is read off |R_ii| with a relative tolerance
``rank_tol`` (default 1e-9, relative to max(1, |R_00|)).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

RANK_TOL = 1e-9


def _rank(R: np.ndarray, tol: float) -> int:
    d = np.abs(np.diag(R))
    if d.size == 0:
        return 0
    return int(np.count_nonzero(d > tol * max(1.0, d[0])))


def lstsq_and_null(M: np.ndarray, c: np.ndarray | None, tol: float = RANK_TOL, full: bool = False):
    """Minimum-norm least-squares z of ‖M z − c‖ and an orthonormal basis N of null(M).

    M is (m, r). Returns (z or None, N (r, r − rank), rank), and with ``full`` also the
    orthogonal Q (r, r) whose first ``rank`` columns span row(M) and the rest null(M).
    Uses M^T P = Q R.
    """
    m, r = M.shape
    if m == 0 or r == 0:
        out = (np.zeros(r) if c is not None else None), np.eye(r), 0
        return (*out, np.eye(r)) if full else out
    Q, R, piv = scipy.linalg.qr(M.T, pivoting=True, mode="full", check_finite=False)
    k = _rank(R, tol)
    z = None
    if c is not None:
        if k == 0:
            z = np.zeros(r)
        elif k == m:  # full row rank (the common case): M Q1 = P R11ᵀ, a triangular solve
            y = scipy.linalg.solve_triangular(R[:k, :k], c[piv], trans="T", check_finite=False)
            z = Q[:, :k] @ y
        else:
            # M = P R^T Q^T, so M Q1 y = P (R[:k])^T y: solve min ‖R[:k]^T y − P^T c‖ (m × k, full column rank)
            T = R[:k].T
            Qt, Rt = np.linalg.qr(T)
            y = scipy.linalg.solve_triangular(Rt, Qt.T @ c[piv], check_finite=False)
            z = Q[:, :k] @ y
    return (z, Q[:, k:], k, Q) if full else (z, Q[:, k:], k)


def polish_active_set(K, d, G, lo, hi, y, rank_tol: float = RANK_TOL, active=None, targets=None, rounds: int = 3):
    """Re-solve min ‖K y − d‖ with the QP's active rows as equalities, in residual precision.

    A QP solver's objective ½‖K y − d‖² is accurate to ~1e-13, which leaves the residual
    K y − d accurate only to ~1e-7 (the square root): enough for a lower level to trade a
    higher one visibly. With the active set fixed the problem is an equality-constrained
    least-squares problem, solved here by two QRs.

    The active set starts from ``active`` (the rows with a non-zero multiplier, when the
    solver gives them) or the rows within 1e-9 of a bound, plus the rows the QP solution
    violates; rows that the polished point violates are added and the solve repeated, at
    most ``rounds`` times. ``targets`` (optional, a pair (lo, hi)): the values active rows
    are put on when they differ from the bounds the QP saw (bounds widened by a band: the
    polished point then keeps the band as a margin for the levels below). The polished
    point is kept only if it is feasible and not worse than the QP's (beyond what moving
    active rows onto their targets costs: a wrong active set costs far more).
    """
    Gy = G @ y
    tol = 1e-9 * (1.0 + np.abs(Gy))
    near_lo = np.abs(Gy - lo) <= np.abs(Gy - hi)  # which bound a row would be put on
    if active is None:
        active = (np.abs(Gy - lo) <= tol) | (np.abs(Gy - hi) <= tol)
    active = np.asarray(active, bool) | (lo == hi) | (Gy < lo - tol) | (Gy > hi + tol)
    t_lo, t_hi = targets if targets is not None else (lo, hi)
    r_old = np.linalg.norm(K @ y - d)
    # A QP point that violates rows may have a smaller residual than any feasible point:
    # allow the polished one the residual change that removing that violation can cost.
    v_old = float(max(np.max(lo - Gy, initial=0.0), np.max(Gy - hi, initial=0.0)))
    allowance = r_old * 1e-8 + 1e-8 + 100.0 * v_old * (1.0 + r_old) * (1.0 + np.linalg.norm(K))  # Frobenius ≥ 2-norm
    for _ in range(rounds):
        target = np.where(near_lo, t_lo, t_hi)[active]
        Ga = G[active]
        y_p, N, _ = lstsq_and_null(Ga, target, rank_tol) if Ga.shape[0] else (np.zeros_like(y), np.eye(y.size), 0)
        w, _, _ = lstsq_and_null(K @ N, d - K @ y_p, rank_tol)
        y_new = y_p + N @ w
        Gn = G @ y_new
        slack = 1e-9 * (1.0 + np.abs(Gn))
        violated = (Gn < lo - slack) | (Gn > hi + slack)
        if not violated.any():
            no_worse = np.linalg.norm(K @ y_new - d) <= r_old + allowance
            return y_new if no_worse else y
        if (violated & active).any():
            break  # the active rows themselves cannot be met: give up
        active = active | violated
        near_lo = np.where(violated, Gn < lo, near_lo)
    return y
