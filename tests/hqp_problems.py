"""Random hierarchy families and independent reference solvers for the hqp tests and benchmarks."""

from __future__ import annotations

import numpy as np
import qpsolvers

from wbqp.hqp import Level


# ---------------------------------------------------------------------- families
def _lowrank(rng, m, n, rank):
    return rng.normal(size=(m, rank)) @ rng.normal(size=(rank, n))


def eq_rank_deficient(rng):
    n = int(rng.integers(6, 13))
    levels = []
    for _ in range(int(rng.integers(2, 5))):
        m = int(rng.integers(2, 6))
        levels.append(Level(A=_lowrank(rng, m, n, int(rng.integers(1, m))), b=rng.normal(size=m), weights=rng.uniform(0.5, 2, m)))
    return levels, None


def conflicting(rng):
    n = int(rng.integers(5, 9))
    levels = [Level(A=rng.normal(size=(m, n)), b=rng.normal(size=m) * 3) for m in rng.integers(2, 6, size=int(rng.integers(3, 5)))]
    hard = Level(C=np.eye(n), lower=-4 * np.ones(n), upper=4 * np.ones(n), name="bounds")
    return levels, hard


def saturated_bounds(rng):
    n = int(rng.integers(6, 12))
    levels = [Level(A=rng.normal(size=(m, n)), b=rng.normal(size=m) * 10) for m in rng.integers(2, 7, size=int(rng.integers(2, 4)))]
    bound = rng.uniform(0.05, 0.3, n)
    hard = Level(C=np.eye(n), lower=-bound, upper=bound, name="bounds")
    return levels, hard


def ineq_conflict(rng):
    """Unit-norm inequality rows with unit weights that conflict with a higher equality level."""
    n = int(rng.integers(5, 10))
    A1 = rng.normal(size=(2, n))
    x1 = rng.normal(size=n)
    C = rng.normal(size=(4, n))
    C /= np.linalg.norm(C, axis=1, keepdims=True)
    levels = [
        Level(A=A1, b=A1 @ x1, name="eq"),
        Level(C=C, lower=C @ x1 + rng.uniform(0.5, 2, 4), name="ineq"),  # pushes away from the eq solution
        Level(A=rng.normal(size=(3, n)), b=rng.normal(size=3), name="low"),
    ]
    hard = Level(C=np.eye(n), lower=-5 * np.ones(n), upper=5 * np.ones(n))
    return levels, hard


def duplicated_rows(rng):
    n = int(rng.integers(5, 10))
    levels = []
    for _ in range(3):
        A = rng.normal(size=(3, n))
        b = rng.normal(size=3)
        levels.append(Level(A=np.vstack([A, A[:1]]), b=np.concatenate([b, b[:1]])))
    return levels, Level(C=np.eye(n), lower=-2 * np.ones(n), upper=2 * np.ones(n))


def empty_nullspace(rng):
    n = int(rng.integers(4, 8))
    levels = [
        Level(A=rng.normal(size=(2, n)), b=rng.normal(size=2)),
        Level(A=rng.normal(size=(n, n)), b=rng.normal(size=n)),  # full rank: nothing left
        Level(A=rng.normal(size=(3, n)), b=rng.normal(size=3)),
    ]
    return levels, None


FAMILIES = {
    "eq_rank_deficient": eq_rank_deficient,
    "conflicting": conflicting,
    "saturated_bounds": saturated_bounds,
    "ineq_conflict": ineq_conflict,
    "duplicated_rows": duplicated_rows,
    "empty_nullspace": empty_nullspace,
}


# ---------------------------------------------------------------------- references
def nullspace_reference(levels, n):
    """Exact lexicographic minimum-norm solution of an equality-only hierarchy (SVD)."""
    x = np.zeros(n)
    Z = np.eye(n)
    for lvl in levels:
        if Z.shape[1] == 0:
            break
        M = lvl.w_eq[:, None] * lvl.A @ Z
        r = lvl.w_eq * (lvl.b - lvl.A @ x)
        U, s, Vt = np.linalg.svd(M, full_matrices=True)
        tol = max(M.shape) * np.finfo(float).eps * (s[0] if s.size else 0.0) * 10
        rank = int(np.sum(s > tol))
        z = Vt[:rank].T @ ((U[:, :rank].T @ r) / s[:rank])
        x = x + Z @ z
        Z = Z @ Vt[rank:].T
    return x


def _nullspace(M, tol=1e-9):
    """Orthonormal basis of null(M) and its rank, by SVD (the reference may be slow)."""
    if M.shape[0] == 0 or M.shape[1] == 0:
        return np.eye(M.shape[1]), 0
    _, s, Vt = np.linalg.svd(M, full_matrices=True)
    rank = int(np.sum(s > tol * max(1.0, s[0] if s.size else 0.0)))
    return Vt[rank:].T, rank


def _accurate_qp(P, q, G, h):
    """min ½zᵀPz + qᵀz s.t. Gz ≤ h, as accurately as the interior-point solvers get.

    Clarabel at 1e-12, then at 1e-10 (on thin feasible sets it stops at "almost solved"),
    then PIQP at 1e-11, then proxsuite's dense solver at 1e-10 with its infeasibility test
    off, with and without its preconditioner (it calls thin feasible sets infeasible).
    """
    import proxsuite

    G_, h_ = (G, h) if len(h) else (None, None)
    for tol in (1e-12, 1e-10):
        z = qpsolvers.solve_qp(P, q, G_, h_, solver="clarabel", tol_gap_abs=tol, tol_gap_rel=tol, tol_feas=tol, max_iter=500)
        if z is not None:
            return z
    z = qpsolvers.solve_qp(P, q, G_, h_, solver="piqp", eps_abs=1e-11, eps_rel=0.0)
    if z is not None:
        return z
    for precondition in (True, False):
        qp = proxsuite.proxqp.dense.QP(P.shape[0], 0, len(h))
        qp.settings.eps_abs = 1e-10
        qp.settings.eps_rel = 0.0
        qp.settings.eps_primal_inf = 1e-20
        qp.settings.max_iter = 5000
        qp.init(P, q, None, None, G_, np.full(len(h), -1e30) if len(h) else None, h_, compute_preconditioner=precondition)
        qp.solve()
        if qp.results.info.status == proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED:
            return qp.results.x
    raise RuntimeError(f"reference QP failed: {qp.results.info.status}")


def slack_reference(levels, hard, n, band=1e-10):
    """High-accuracy slack cascade, independent of the package's backends.

    Equality rows (hard, and the frozen residuals of solved levels) are eliminated exactly:
    x = x0 + Z z with Z an orthonormal nullspace basis (SVD). A solved level's violated
    inequality rows keep their violation at every optimum: they are eliminated too; the
    rows it satisfies stay inequalities. Each QP (z, s) goes to Clarabel at 1e-12
    (proxsuite as a fallback). An interior-point solution ends on the boundary of the set
    it was given, so at step j every inequality row (hard or frozen) is widened by
    (j + 1)·band·(1 + |bound|): each step keeps a margin of one band above the last, and
    round-off cannot empty the thin sets left at degenerate vertices (at most p + 1 bands
    in all; band 1e-10: 1e-9 visibly shifts the lower levels of saturated cases, 1e-11
    makes the interior-point solves fail on them).
    """
    x0 = np.zeros(n)
    Z = np.eye(n)
    if hard is not None and hard.A is not None:
        x0 = np.linalg.lstsq(hard.A, hard.b, rcond=None)[0]
        Z, _ = _nullspace(hard.A)
    ineq_C, ineq_lo, ineq_hi = [], [], []
    if hard is not None and hard.C is not None:
        ineq_C.append(hard.C), ineq_lo.append(hard.lower), ineq_hi.append(hard.upper)
    for step, lvl in enumerate(list(levels) + [None]):
        keep_in = lvl.w_in > 0 if lvl is not None and lvl.C is not None else np.zeros(0, bool)
        r, m = Z.shape[1], int(keep_in.sum())
        P = np.zeros((r + m, r + m))
        q = np.zeros(r + m)
        if lvl is None:  # minimum norm of x = x0 + Z z
            P[:r, :r] = Z.T @ Z
            q[:r] = Z.T @ x0
        elif lvl.A is not None:
            WAZ = lvl.w_eq[:, None] * lvl.A @ Z
            P[:r, :r] = WAZ.T @ WAZ
            q[:r] = -WAZ.T @ (lvl.w_eq * (lvl.b - lvl.A @ x0))
        if m:
            P[r:, r:] = np.diag(lvl.w_in[keep_in] ** 2)
        P += 1e-13 * np.eye(r + m)
        widen = (step + 1) * band
        rows, lo, hi = [], [], []
        for C, l, u in zip(ineq_C, ineq_lo, ineq_hi):
            rows.append(np.hstack([C @ Z, np.zeros((C.shape[0], m))]))
            lo.append(l - widen * (1 + np.abs(l)) - C @ x0), hi.append(u + widen * (1 + np.abs(u)) - C @ x0)
        if m:
            Ck = lvl.C[keep_in]
            rows.append(np.hstack([Ck @ Z, -np.eye(m)]))
            lo.append(lvl.lower[keep_in] - Ck @ x0), hi.append(lvl.upper[keep_in] - Ck @ x0)
        G = np.vstack(rows) if rows else np.zeros((0, r + m))
        lo = np.concatenate(lo) if lo else np.zeros(0)
        hi = np.concatenate(hi) if hi else np.zeros(0)
        up, dn = np.isfinite(hi), np.isfinite(lo)
        Gq, hq = np.vstack([G[up], -G[dn]]), np.concatenate([hi[up], -lo[dn]])
        z = _accurate_qp(P, q, Gq, hq) if r + m else np.zeros(0)
        x = x0 + Z @ z[:r]
        if lvl is None:
            return x
        frozen = [lvl.A[lvl.w_eq > 0]] if lvl.A is not None else []
        if m:
            C, lo_, hi_ = lvl.C[keep_in], lvl.lower[keep_in], lvl.upper[keep_in]
            Cx = C @ x
            tol = 1e-9 * (1.0 + np.abs(Cx))
            violated = (Cx < lo_ - tol) | (Cx > hi_ + tol)
            frozen.append(C[violated])
            ineq_C.append(C[~violated]), ineq_lo.append(lo_[~violated]), ineq_hi.append(hi_[~violated])
        if frozen:
            Z_new, _ = _nullspace(np.vstack(frozen) @ Z)
            Z = Z @ Z_new
        x0 = x


def reference(levels, hard, n):
    eq_only = hard is None and all(lvl.C is None for lvl in levels)
    return nullspace_reference(levels, n) if eq_only else slack_reference(levels, hard, n)


def lexicographic_ok(costs, ref_costs, rtol=1e-6):
    """Each f_k within rtol·max(1, f_k*) of the reference, level by level."""
    return all(abs(c - r) <= rtol * max(1.0, r) for c, r in zip(costs, ref_costs))
