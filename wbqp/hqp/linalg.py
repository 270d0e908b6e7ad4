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



def lexicographic_lstsq(B: np.ndarray, c: np.ndarray, sizes, tol: float = RANK_TOL, damping=None,
                        step_limit=None) -> np.ndarray:
    """The minimum-norm lexicographic least-squares x (n,) of stacked equality levels.

    ``B`` (m, n) stacks the levels' (weighted) rows, level 1 first, ``c`` (m,) their
    right-hand sides and ``sizes`` the number of rows of each level. Level k minimises
    ‖B_k x − c_k‖ over the minimisers of the levels above; of the final set x has the
    minimum norm. ``B`` and ``c`` are not modified.

    One pass of column-pivoted Householder QRs (no products of projectors, no SVD), in the
    spirit of the complete orthogonal decomposition of Escande, Mansard and Wieber (IJRR
    2014). With Z (n × r) an orthonormal basis of the coordinates the levels above left
    free, level k's block in them, M = Bₖ Z, is factorised Mᵀ P = Q R: its rows fix the
    first rank(M) coordinates of Qᵀz, and one ``ormqr`` gives both the step Q₁u and the
    new free basis Z·Q₂. A block with at least as many rows as free coordinates is
    factorised as M P = Q R instead (an ordinary least-squares problem; when it has full
    column rank nothing is left free and the levels below cannot change x). Every step
    lies in the coordinates its level fixes and the free ones stay at zero, so x is the
    minimum-norm point of the final set.

    Levels that together have independent rows are all met exactly, whatever their order,
    so the longest prefix of undamped levels that fits in n rows is first tried as one
    block; if its rows turn out dependent the levels are taken one by one.

    ``damping`` (optional, one λ ≥ 0 per level) and ``step_limit`` (optional, one Δ > 0 per
    level, inf for none): level k minimises ‖B_k x − c_k‖² + λ²‖z‖² over the component z of
    its step in its own row space (the coordinates it fixes), so the levels below keep its
    nullspace; λ is raised above the given one when that is needed for ‖z‖ ≤ Δ (the
    Levenberg–Marquardt trust region, :func:`_damped`).
    """
    n = B.shape[1]
    lams = [0.0] * len(sizes) if damping is None else [float(v) for v in damping]
    radii = [np.inf] * len(sizes) if step_limit is None else [float(v) for v in step_limit]
    blocks = [(int(m), lam, rad) for m, lam, rad in zip(sizes, lams, radii) if m]
    k, total, radius = 0, 0, np.inf
    while k < len(blocks) and blocks[k][1] == 0.0 and total + blocks[k][0] <= n:
        total += blocks[k][0]
        radius = min(radius, blocks[k][2])
        k += 1
    if k > 1:
        # a step limit in the prefix: its level's step is one orthogonal part of the prefix's
        # step, so the merged solve is exact when that whole step is within the limit
        y = _lexicographic(B, c, [(total, 0.0, np.inf), *blocks[k:]], tol, first_exact=True, first_radius=radius)
        if y is not None:
            return y
    return _lexicographic(B, c, blocks, tol)


def _lexicographic(B, c, sizes, tol, first_exact=False, first_radius=np.inf):
    """See :func:`lexicographic_lstsq`; with ``first_exact``, None if block 1 is rank-deficient
    or its step is longer than ``first_radius``."""
    n = B.shape[1]
    x = np.zeros(n)
    Z = None  # orthonormal basis (n, r) of the coordinates still free (None: all, the identity)
    row = 0
    for k, (mk, lam, radius) in enumerate(sizes):
        r = n if Z is None else Z.shape[1]
        if r == 0:
            break
        Bk = B[row : row + mk]
        row += mk
        M = Bk if Z is None else Bk @ Z  # (mk, r): the level in the free coordinates
        rhs = c[row - mk : row] - Bk @ x if k else c[:mk]
        if mk >= r:  # as many rows as free coordinates: an ordinary least-squares problem
            qr, jpvt, tau, _, _ = _geqp3(M)
            if _rank_of(qr, tol) == r:  # full column rank: z unique, nothing left free below
                qtr = _ormqr(b"L", b"T", qr, tau, rhs[:, None], 64)[0][:r, 0]
                u = None if lam else _trtrs(qr[:r, :r], qtr)[0]
                if u is None or u @ u > radius * radius:
                    u = _damped(np.triu(qr[:r, :r]).T, qtr, lam, radius)[0]
                z = np.empty(r)
                z[jpvt - 1] = u
                if first_exact and k == 0 and z @ z > first_radius * first_radius:
                    return None
                x += z if Z is None else Z @ z
                return x
        qr, jpvt, tau, _, _ = _geqp3(M.T)  # Mᵀ P = Q R
        kk = _rank_of(qr, tol)
        if first_exact and k == 0 and kk < mk:
            return None
        if kk == 0:
            continue
        rp = rhs[jpvt - 1]
        if lam:
            u = None
        elif kk == mk:
            u, _ = _trtrs(qr[:kk, :kk], rp, trans=1)
        else:  # dependent rows: min ‖R[:kk]ᵀ u − Pᵀ rhs‖, (mk × kk) of full column rank
            u = np.linalg.lstsq(np.triu(qr[:kk]).T, rp, rcond=None)[0]
        if u is None or u @ u > radius * radius:  # min ‖R[:kk]ᵀ u − Pᵀ rhs‖² + λ²‖u‖², ‖u‖ ≤ Δ
            u = _damped(np.triu(qr[:kk]), rp, lam, radius)[0]
        V, refl, t = np.zeros((r, 1 + r - kk)), qr[:, :kk], tau[:kk]
        V[:kk, 0] = u
        V[kk:, 1:] = _EYE[: r - kk, : r - kk] if r - kk <= _EYE.shape[0] else np.eye(r - kk)
        V = _ormqr(b"L", b"N", refl, t, V, 64 * V.shape[1])[0]  # [Q₁u | Q₂]: the step and the new free basis
        if Z is None:
            x += V[:, 0]
            Z = V[:, 1:]
            if first_exact and k == 0 and x @ x > first_radius * first_radius:
                return None
        else:
            x += Z @ V[:, 0]
            Z = Z @ V[:, 1:]
    return x


_EYE = np.eye(256)


def _damped(Rt: np.ndarray, c: np.ndarray, lam: float, radius: float = np.inf) -> tuple[np.ndarray, float]:
    """(u, λ'): argmin ‖Rtᵀ u − c‖² + λ'²‖u‖² for Rt (k, m) of full row rank, λ' ≥ λ the smallest with ‖u‖ ≤ radius.

    The SPD system (Rt Rtᵀ + α I) u = Rt c, α = λ'², by Cholesky. When λ leaves ‖u‖ > Δ,
    α is found by Newton's method on 1/‖u(α)‖ = 1/Δ (Moré and Sorensen 1983; Nocedal and
    Wright, Algorithm 4.3): α ← α + (‖u‖/‖w‖)²(‖u‖ − Δ)/Δ with L w = u, which approaches
    the root from below, monotonically; stopped at |‖u‖ − Δ| ≤ 1e-6·Δ or 30 steps
    (then ‖u‖ is still within a few percent of Δ).
    """
    G = Rt @ Rt.T
    g = Rt @ c
    diag = G.flat[:: G.shape[0] + 1].copy()
    alpha = lam * lam
    for _ in range(30):
        G.flat[:: G.shape[0] + 1] = diag + alpha
        L, info = _potrf(G, lower=1)
        if info:  # α = 0 on a numerically singular Rt: start the trust-region search from a tiny damping
            alpha = max(alpha * 10.0, 1e-12 * float(diag.max(initial=1.0)))
            continue
        u = _potrs(L, g, lower=1)[0]
        nu = float(np.sqrt(u @ u))
        if nu <= radius * (1.0 + 1e-6):
            return u, float(np.sqrt(alpha))
        w = _trtrs(L, u, lower=1)[0]
        alpha += (nu * nu / float(w @ w)) * (nu - radius) / radius
    return u, float(np.sqrt(alpha))


def damped_step(M: np.ndarray, c: np.ndarray, Q: np.ndarray, k: int, lam: float, radius: float = np.inf,
                offset: np.ndarray | None = None) -> tuple[np.ndarray, float]:
    """(z, λ'): argmin ‖M z − c‖² + λ'²‖s + Q₁ᵀz‖² over z in row(M) = span Q₁, Q₁ = Q[:, :k].

    Q is from :func:`lstsq_and_null` with ``full``. ``offset`` s (k,) is the component the
    point z is added to already has in those directions (default 0), so that the damping
    and the limit ‖s + Q₁ᵀz‖ ≤ ``radius`` apply to the level's component of the whole x,
    whatever point the levels above left. λ' ≥ λ is the smallest damping within the limit.
    """
    if k == 0:
        return np.zeros(M.shape[1]), lam
    Q1 = Q[:, :k]
    B = M @ Q1
    if offset is None:
        u, lam = _damped(B.T, c, lam, radius)
        return Q1 @ u, lam
    u, lam = _damped(B.T, c + B @ offset, lam, radius)  # u = s + Q₁ᵀz
    return Q1 @ (u - offset), lam


def _rank_of(qr: np.ndarray, tol: float) -> int:
    d = np.abs(qr.diagonal())
    return int(np.count_nonzero(d > tol * max(1.0, d[0]))) if d.size else 0


_geqp3 = scipy.linalg.lapack.dgeqp3
_potrf = scipy.linalg.lapack.dpotrf
_potrs = scipy.linalg.lapack.dpotrs
_trtrs = scipy.linalg.lapack.dtrtrs
_ormqr = scipy.linalg.lapack.dormqr
