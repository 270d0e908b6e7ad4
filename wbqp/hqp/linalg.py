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
                        step_limit=None, singular=None) -> np.ndarray:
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
    Levenberg–Marquardt trust region, :func:`_damped`). ``singular`` (optional, one
    (s, ε, λ_max, Δ₀) per level): the singular-value filter (:func:`filter_damping`) adds its λ_f
    (λ² = λ_given² + λ_f²); a filtered level is not merged into the prefix, which a level damped
    by the filter must not be.
    """
    n = B.shape[1]
    lams = [0.0] * len(sizes) if damping is None else [float(v) for v in damping]
    radii = [np.inf] * len(sizes) if step_limit is None else [float(v) for v in step_limit]
    filt = [(0.0, 0.0, 0.0, 0.0)] * len(sizes) if singular is None else [tuple(map(float, v)) for v in singular]
    blocks = [(int(m), lam, rad, f) for m, lam, rad, f in zip(sizes, lams, radii, filt) if m]
    k, total, radius = 0, 0, np.inf
    while k < len(blocks) and blocks[k][1] == 0.0 and not (blocks[k][3][1] > 0.0 and blocks[k][3][2] > 0.0) \
            and total + blocks[k][0] <= n:
        total += blocks[k][0]
        radius = min(radius, blocks[k][2])
        k += 1
    if k > 1:
        # a step limit in the prefix: its level's step is one orthogonal part of the prefix's
        # step, so the merged solve is exact when that whole step is within the limit
        y = _lexicographic(B, c, [(total, 0.0, np.inf, (0.0, 0.0, 0.0, 0.0)), *blocks[k:]], tol, first_exact=True,
                           first_radius=radius)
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
    for k, (mk, lam, radius, filt) in enumerate(sizes):
        r = n if Z is None else Z.shape[1]
        if r == 0:
            break
        Bk = B[row : row + mk]
        row += mk
        M = Bk if Z is None else Bk @ Z  # (mk, r): the level in the free coordinates
        rhs = c[row - mk : row] - Bk @ x if k else c[:mk]
        # the exact step: x has no part in the free coordinates here, so it is the level's own
        lam_f = filter_damping(M, *filt[:3], plain=lam == 0.0 and radius == np.inf, tol=tol, min_step=filt[3],
                               rhs=rhs)
        lam = float(np.hypot(lam, lam_f)) if lam_f else lam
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


def smallest_singular_value(R: np.ndarray) -> float:
    """σ̂ ≥ σ_min(R) for an upper-triangular R (k, k): the native core's estimate, step for step.

    LINPACK's start (Rᵀa = e, each e_j = ±1 of the sign that grows a_j), then two steps of
    inverse iteration on (RᵀR)⁻¹ (b = R⁻¹a, a = R⁻ᵀb, normalised): five triangular solves,
    O(k²), no SVD. Every ratio ‖R⁻¹a‖/‖a‖ is a lower bound on ‖R⁻¹‖ = 1/σ_min, so σ̂ is an upper
    bound; it is close when σ_min is well below the next singular value, the case the filter is
    for. 0 for a numerically singular R (a solve overflows), inf for k = 0.
    """
    return _estimate(R)[0]


def _estimate(R: np.ndarray):
    """(σ̂, a, b): :func:`smallest_singular_value` and the unit vectors of its last iteration, a ≈ the
    left singular vector of σ_min (R = U Σ Vᵀ: U's column), b ≈ the right one (None when σ̂ is 0 or inf)."""
    k = R.shape[0]
    if k == 0:
        return np.inf, None, None
    with np.errstate(all="ignore"):
        a = np.empty(k)
        for j in range(k):
            t = float(R[:j, j] @ a[:j])
            a[j] = ((-1.0 if t >= 0.0 else 1.0) - t) / R[j, j]
        nrm = float(np.sqrt(a @ a))
        if not (nrm > 0.0 and np.isfinite(nrm)):
            return 0.0, None, None
        a /= nrm
        est = 0.0
        for _ in range(2):
            b = _trtrs(R, a)[0]
            nrm = float(np.sqrt(b @ b))
            if not (nrm > 0.0 and np.isfinite(nrm)):
                return 0.0, None, None
            b /= nrm
            a = _trtrs(R, b, trans=1)[0]
            est = float(np.sqrt(a @ a))
            if not (est > 0.0 and np.isfinite(est)):
                return 0.0, None, None
            a /= est
    return 1.0 / est, a, b


def singular_filter(sigma: float, scale: float, threshold: float, lam_max: float) -> float:
    """λ_f = λ_max·s·√(1 − (σ/(ε s))²) when σ < ε s, else 0 (s = ``scale``, ε = ``threshold``)."""
    if not (threshold > 0.0 and lam_max > 0.0 and scale > 0.0):
        return 0.0
    t = sigma / (threshold * scale)
    return lam_max * scale * float(np.sqrt(1.0 - t * t)) if t < 1.0 else 0.0


def row_scale(W_A: np.ndarray) -> float:
    """s: the largest row norm of a level's weighted equality rows W A (m, n), in the full space."""
    return float(np.max(np.linalg.norm(W_A, axis=1), initial=0.0)) if W_A.size else 0.0


def filter_damping(M: np.ndarray, scale: float, threshold: float, lam_max: float, plain: bool,
                   tol: float = RANK_TOL, min_step: float = 0.0, rhs=None, offset=None) -> float:
    """The singular-value filter's λ_f for a level whose weighted equality rows in the free
    coordinates are M (m, r), s = ``scale`` (:func:`row_scale` of its rows in the full space).

    σ̂ is read off the same triangular factor as in the native core: of M itself (M P = Q R) for a
    level with at least as many rows as free coordinates, of full column rank, and no constant
    damping nor step limit (``plain``: the core's shortcut for such a level); otherwise of the
    row space of M (Mᵀ P = Q R, rank k: R[:k, :k] for independent rows, else the R of a pivoted
    QR of R[:k]ᵀ: the rows the rank rule drops play no part). With ``min_step`` Δ₀ > 0 the
    level's exact step is needed: the minimum-norm least-squares z* of ‖M z − ``rhs``‖ plus
    ``offset`` (r,), the part of the levels above's x in the free coordinates (default 0), as
    for the step limit; λ_f is multiplied by √(1 − (Δ₀/|z_w|)²) when the component z_w of that
    step along the weak direction the estimate found exceeds Δ₀, else 0 (:func:`filter_gate`).
    0 when the filter is off.
    """
    if not (threshold > 0.0 and lam_max > 0.0 and scale > 0.0) or M.size == 0:
        return 0.0
    m, r = M.shape
    weak = None  # the weak direction in the free coordinates, from the estimate's vectors
    step = lambda: _exact_step(M, rhs, offset, tol)  # noqa: E731 (needed only when the gate is reached)
    if m >= r and plain:
        qr, jpvt = _geqp3(M)[:2]
        if _rank_of(qr, tol) == r:
            sigma, _, b = _estimate(np.triu(qr[:r, :r]))
            if b is not None:  # M P = Q R: R maps Pᵀz to the rows, so the weak z is P b
                weak = np.empty(r)
                weak[jpvt - 1] = b
            return _gated(singular_filter(sigma, scale, threshold, lam_max), weak, min_step, step)
    Q, R, piv = scipy.linalg.qr(M.T, pivoting=True, mode="economic", check_finite=False)
    k = _rank_of(R, tol)
    if k == 0:
        return 0.0
    if k == m:  # Mᵀ P = Q R: the row-space coordinates u = Q₁ᵀz, with Rᵀu the rows; weak u = a
        sigma, a, _ = _estimate(np.triu(R[:k, :k]))
        u_weak = a
    else:  # R[:k]ᵀ P₂ = Q₂ R̃ and u = P₂ w: R̃ maps w to the rows, so the weak u is P₂ b
        _, R2, piv2 = scipy.linalg.qr(np.triu(R[:k]).T, pivoting=True, mode="economic", check_finite=False)
        sigma, _, b = _estimate(np.triu(R2[:k, :k]))
        u_weak = None
        if b is not None:
            u_weak = np.empty(k)
            u_weak[piv2] = b
    if u_weak is not None:
        weak = Q[:, :k] @ u_weak
    return _gated(singular_filter(sigma, scale, threshold, lam_max), weak, min_step, step)


def _gated(lam_f, weak, min_step, step):
    if lam_f > 0.0 and min_step > 0.0:
        z_w = abs(float(weak @ step())) if weak is not None else np.inf  # a singular R: its step is unbounded
        lam_f = filter_gate(lam_f, z_w, min_step)
    return lam_f


def _exact_step(M, rhs, offset, tol):
    """The level's exact step in the free coordinates: offset + argmin ‖M z − rhs‖ (minimum norm)."""
    z = lstsq_and_null(M, rhs, tol)[0]
    return z if offset is None else offset + z


def filter_gate(lam_f: float, step: float, min_step: float) -> float:
    """λ_f·√(1 − (Δ₀/|z_w|)²) when the weak part |z_w| = ``step`` of the exact step exceeds Δ₀ = ``min_step``,
    else 0; a ``step`` that is not finite (from an R found singular) opens the gate, as in the core."""
    if not np.isfinite(step):
        return lam_f
    t = min_step / step if step > 0.0 else np.inf
    return lam_f * float(np.sqrt(1.0 - t * t)) if t < 1.0 else 0.0


def _rank_of(qr: np.ndarray, tol: float) -> int:
    d = np.abs(qr.diagonal())
    return int(np.count_nonzero(d > tol * max(1.0, d[0]))) if d.size else 0


_geqp3 = scipy.linalg.lapack.dgeqp3
_potrf = scipy.linalg.lapack.dpotrf
_potrs = scipy.linalg.lapack.dpotrs
_trtrs = scipy.linalg.lapack.dtrtrs
_ormqr = scipy.linalg.lapack.dormqr
