"""Cascade in a shrinking nullspace basis (backend ``nullspace``; the core of ``cascade-*`` too).

x = x₀ + Z z with Z an orthonormal basis (n × r). Hard equality rows are eliminated
first (x₀ their minimum-norm solution, Z their nullspace). Level k then solves, in
(z, s) with s the slacks of its inequality rows,

    min ½‖W(A(x₀ + Z z) − b)‖² + ½‖W' s‖²
    s.t. l ≤ C(x₀ + Z z) − s ≤ u,   the inequality set 𝓘 (hard rows, frozen rows),

and freezes its optimum exactly (Kanoun's rule, with elimination as the remedy for
dependent frozen rows):

* the equality residual W(A x − b) is unique at the optimum, so the optimal set is
  {Z z : W A Z z = W A Z z*}: x₀ ← x*, Z ← Z·null(W A Z) (one column-pivoted QR,
  :mod:`wbqp.hqp.linalg`);
* the violations are unique too: a row violated at the optimum (v > 1e-9·(1 + |c x*|))
  keeps c x = c x* at every optimum and is eliminated in the same way; the rows the
  optimum satisfies join 𝓘. The QPs see every row of 𝓘 (hard rows too) widened by
  δ = band·(1 + |bound|) (band 1e-9), while polishing puts active rows on the exact
  bound: the solution of each level keeps δ as a margin, so that round-off cannot make
  𝓘 infeasible for the levels below (at a vertex the free set would otherwise be a
  point, and a 1e-13 error an empty set).

Frozen rows therefore never pile up as dependent equality constraints, however many
levels saturate. The QP shrinks level by level (r falls). A final step picks the
minimum-norm x: min ½‖x₀ + Z z‖² s.t. 𝓘.

Inside a level the QP is written in y = Qᵀz, where the first rank(W A Z) columns of Q
span row(W A Z): that block of the Hessian is positive-definite, the null block enters
no cost (only constraints). A QP solver's objective is accurate to ~1e-13, which leaves
the residual accurate only to ~1e-7 (its square root) — enough for the next level to
trade it visibly — so every QP solution is polished on its active set
(:func:`wbqp.hqp.linalg.polish_active_set`): an equality-constrained least-squares
problem solved by QR, in residual precision.

Fast path (``fast_path=True``): a level without inequality rows is a least-squares
problem; when its minimum-norm solution satisfies 𝓘 it is optimal, and no QP is
solved (the loose case). When no level has inequality rows, the whole hierarchy is
first solved as one lexicographic least-squares problem
(:func:`wbqp.hqp.linalg.lexicographic_lstsq`: one pass of QRs, no nullspace basis);
if that x meets the hard rows it is the answer (x* is feasible for 𝓘 and optimal
without it, so every level's constrained optimum equals its unconstrained one and x*
attains each in turn, the minimum norm included), else the cascade below runs. A damped
or step-limited level (:class:`wbqp.hqp.Level`) damps its component of the whole x, in
the pass (where the levels above leave none) and in the cascade (where a QP's point may
leave some), so both paths solve the same problem.

QP engines (:mod:`wbqp.hqp.engines`): ``qp="daqp"`` (default), ``"proxqp"`` (persistent,
warm-started proxsuite objects per level), or ``"qpsolvers:<solver>"``.

Cost per level: one QR of the (m × r) projected matrix, plus, when the fast path does
not apply, one QP with r + m_in variables and |𝓘| + m_in rows and its polishing (two
QRs of at most that size).
"""

from __future__ import annotations

import logging

import numpy as np

from ...errors import InvalidInput
from ..engines import DaqpEngine, ProxqpEngine, QPEngine, QpsolversEngine, feasible
from ..linalg import (RANK_TOL, damped_step, filter_damping, lexicographic_lstsq, lstsq_and_null, polish_active_set,
                      row_scale)
from ..problem import InfeasibleHardConstraints, Level, NoSolutionFound
from .base import Backend

log = logging.getLogger(__name__)


class _Ineq:
    """The inequality set 𝓘: rows C with bounds lo ≤ C x ≤ hi, in full space."""

    def __init__(self, n: int, band: float):
        self.band = band
        self.C = np.zeros((0, n))
        self.lo = np.zeros(0)  # the bounds the QPs see: widened by the band
        self.hi = np.zeros(0)
        self.lo0 = np.zeros(0)  # the bounds themselves: where polishing puts active rows
        self.hi0 = np.zeros(0)

    def add(self, C, lo, hi) -> None:
        if C.shape[0]:
            self.C = np.vstack([self.C, C])
            self.lo0 = np.concatenate([self.lo0, lo])
            self.hi0 = np.concatenate([self.hi0, hi])
            self.lo = np.concatenate([self.lo, lo - self.band * (1.0 + np.abs(lo))])
            self.hi = np.concatenate([self.hi, hi + self.band * (1.0 + np.abs(hi))])

    def holds(self, x: np.ndarray, tol: float = 1e-10) -> bool:
        return feasible(self.C, self.lo, self.hi, x, tol)

    def reduced(self, x0: np.ndarray, B: np.ndarray, with_targets: bool = False):
        """Rows and bounds in the coordinates y of x = x₀ + B y.

        Rows that B has made constant (‖c B‖ ≤ 1e-12·‖c‖: their direction is eliminated)
        are dropped when x₀ satisfies them within 1e-9: kept, round-off would read as
        0·y ≥ 1e-12, an infeasible row. Rows that x₀ violates are kept, so that
        infeasibility is still reported.
        """
        Cx0 = self.C @ x0
        CB = self.C @ B
        lo, hi = self.lo - Cx0, self.hi - Cx0
        if CB.shape[0] and CB.shape[1]:
            constant = np.linalg.norm(CB, axis=1) <= 1e-12 * np.linalg.norm(self.C, axis=1)
        else:
            constant = np.ones(CB.shape[0], bool)
        tol = 1e-9 * (1.0 + np.abs(Cx0))
        keep = ~(constant & (lo <= tol) & (hi >= -tol))
        if with_targets:
            return CB[keep], lo[keep], hi[keep], (self.lo0 - Cx0)[keep], (self.hi0 - Cx0)[keep]
        return CB[keep], lo[keep], hi[keep]


def eliminate_hard_equalities(hard: Level | None, n: int, rank_tol: float = RANK_TOL):
    """(x₀, Z): the minimum-norm solution of the hard equality rows and their nullspace basis.

    Raises InfeasibleHardConstraints when the rows are inconsistent (least-squares residual
    above 1e-7·(1 + max|b|)).
    """
    if hard is None or hard.A is None:
        return np.zeros(n), np.eye(n)
    x0, Z, _ = lstsq_and_null(hard.A, hard.b, rank_tol)
    res = float(np.max(np.abs(hard.A @ x0 - hard.b), initial=0.0))
    if res > 1e-7 * (1.0 + float(np.max(np.abs(hard.b), initial=0.0))):
        raise InfeasibleHardConstraints(f"the hard equality rows are inconsistent (least-squares residual {res:.3g})")
    return x0, Z


def make_engine(qp: str | QPEngine) -> QPEngine:
    if isinstance(qp, QPEngine):
        return qp
    if qp == "daqp":
        return DaqpEngine()
    if qp == "proxqp":
        return ProxqpEngine()
    if isinstance(qp, str) and qp.startswith("qpsolvers:"):
        return QpsolversEngine(qp.split(":", 1)[1])
    raise InvalidInput(f"qp engine must be 'daqp', 'proxqp' or 'qpsolvers:<solver>', not {qp!r}")


class NullspaceBackend(Backend):
    name = "nullspace"

    def __init__(self, qp: str | QPEngine = "daqp", fast_path: bool = True, band: float = 1e-9,
                 rank_tol: float = RANK_TOL, violated_tol: float = 1e-9):
        self.engine = make_engine(qp)
        self.fast_path = fast_path
        self.band = band
        self.rank_tol = rank_tol
        self.violated_tol = violated_tol

    def least_squares(self, levels: list[Level], hard: Level | None, n: int):
        """(x, status, info) when the hierarchy is answered without a QP, else None.

        Applies when no level has (weighted) inequality rows: the lexicographic
        least-squares x of the hard equality rows and the levels, accepted if it meets the
        hard rows (equalities within 1e-7·(1 + max|b|), inequalities within 1e-10·(1 + max|Cx|)).
        ``info["hard_violation"]`` is the violation found, so the Solver need not recompute it.
        """
        blocks, rhs, sizes, damping, limits, singular = [], [], [], [], [], []
        if hard is not None and hard.A is not None:
            blocks.append(hard.A)
            rhs.append(hard.b)
            sizes.append(hard.A.shape[0])
            damping.append(0.0)
            limits.append(np.inf)
            singular.append((0.0, 0.0, 0.0, 0.0))
        for lvl in levels:
            w = lvl.weights
            if lvl.C is not None and (w[lvl.A.shape[0] if lvl.A is not None else 0 :] > 0).any():
                return None
            if lvl.A is None:
                continue
            if (w == 1.0).all():
                blocks.append(lvl.A)
                rhs.append(lvl.b)
            else:
                w = w[: lvl.A.shape[0]]
                keep = w > 0
                blocks.append(w[keep, None] * lvl.A[keep])
                rhs.append(w[keep] * lvl.b[keep])
            sizes.append(blocks[-1].shape[0])
            damping.append(lvl.damping)
            limits.append(lvl.step_limit)
            singular.append((row_scale(blocks[-1]), lvl.singular_threshold, lvl.singular_damping, lvl.singular_step))
        if not blocks:
            return None
        x = lexicographic_lstsq(np.vstack(blocks), np.concatenate(rhs), sizes, self.rank_tol, damping, limits,
                                singular)
        violation = 0.0
        if hard is not None:
            if hard.A is not None:
                violation = float(np.abs(hard.A @ x - hard.b).max())
                if violation > 1e-7 * (1.0 + np.abs(hard.b).max()):
                    return None
            if hard.C is not None:
                Cx = hard.C @ x
                v = max(float((hard.lower - Cx).max()), float((Cx - hard.upper).max()))
                if v > 1e-10 * (1.0 + float(np.abs(Cx).max())):
                    return None
                violation = max(violation, v)
        return x, ["optimal"] * len(levels), {"qp_count": 0, "path": "least-squares", "hard_violation": violation}

    def solve(self, levels: list[Level], hard: Level | None, n: int):
        """The least-squares answer when it applies (``fast_path``), else the cascade."""
        if self.fast_path:
            out = self.least_squares(levels, hard, n)
            if out is not None:
                return out
        return self.cascade(levels, hard, n)

    def cascade(self, levels: list[Level], hard: Level | None, n: int, fast_only: bool = False):
        """The cascade; with ``fast_only`` it returns None as soon as a level needs a QP."""
        x0, Z = eliminate_hard_equalities(hard, n, self.rank_tol)
        ineq = _Ineq(n, self.band)
        if hard is not None and hard.C is not None:
            ineq.add(hard.C, hard.lower, hard.upper)
        status: list[str] = []
        qp_count = 0
        for k, lvl in enumerate(levels, start=1):
            r = Z.shape[1]
            keep_in = lvl.w_in > 0
            m = int(keep_in.sum())
            M = c = None
            if lvl.A is not None and r:
                keep = lvl.w_eq > 0
                M = (lvl.w_eq[keep][:, None] * lvl.A[keep]) @ Z
                c = lvl.w_eq[keep] * (lvl.b[keep] - lvl.A[keep] @ x0)
            if M is None and m == 0:
                status.append("optimal")  # nothing this level can still change
                continue
            Q, k_rank, lam = np.eye(r), 0, lvl.damping
            if M is not None:
                z, N, k_rank, Q = lstsq_and_null(M, c, self.rank_tol, full=True)
                if lvl.filtered:  # the singular-value filter's λ_f adds to the constant damping
                    scale = row_scale(lvl.w_eq[keep][:, None] * lvl.A[keep])
                    lam_f = filter_damping(M, scale, lvl.singular_threshold, lvl.singular_damping,
                                           plain=not lvl.damping and lvl.step_limit == np.inf, tol=self.rank_tol,
                                           min_step=lvl.singular_step, rhs=c, offset=Z.T @ x0)
                    lam = float(np.hypot(lam, lam_f))
                if lam or lvl.step_limit < np.inf:
                    # damping and limit act on the level's component of the whole x (x₀ included),
                    # as in the least-squares pass, where x₀ has none: the answer is the same on both paths
                    s = (Z @ Q[:, :k_rank]).T @ x0
                    u0 = s + Q[:, :k_rank].T @ z
                    if lam or u0 @ u0 > lvl.step_limit**2:
                        z, lam = damped_step(M, c, Q, k_rank, lam, lvl.step_limit, offset=s)
                if m == 0 and self.fast_path and ineq.holds(x0 + Z @ z):
                    x0, Z = x0 + Z @ z, Z @ N
                    status.append("optimal")
                    continue
            if fast_only:
                return None
            y = self._level_qp(k, lvl, keep_in, M, c, Q, k_rank, x0, Z, ineq, lam)
            qp_count += 1
            if y is None:
                self._raise_failure(k, ineq, x0, Z)
            ZQ = Z @ Q
            x0 = x0 + ZQ @ y[:r]
            frozen = [] if M is None else [M @ Q]  # in y coordinates
            if m:
                C, lo, hi = lvl.C[keep_in], lvl.lower[keep_in], lvl.upper[keep_in]
                Cx = C @ x0
                tol = self.violated_tol * (1.0 + np.abs(Cx))
                violated = (Cx < lo - tol) | (Cx > hi + tol)
                frozen.append(C[violated] @ ZQ)
                ineq.add(C[~violated], lo[~violated], hi[~violated])
            F = np.vstack(frozen) if frozen else np.zeros((0, r))
            if F.shape[0] == (0 if M is None else M.shape[0]) and M is not None:
                Z = ZQ[:, k_rank:]  # only the equality rows: the QR above already holds null(M)
            elif F.shape[0]:
                _, N, _ = lstsq_and_null(F, None, self.rank_tol)
                Z = ZQ @ N
            status.append("optimal")
        if fast_only and Z.shape[1] and not ineq.holds(x0 - Z @ (Z.T @ x0)):
            return None
        x, final_qp = self._minimum_norm(x0, Z, ineq)
        info = {"qp_count": qp_count + final_qp, "nullspace_dim": Z.shape[1], "minimum_norm": x is not None}
        if x is None:  # x0 is optimal for every level; only the regularisation is missing
            log.warning("%s: the minimum-norm step failed; returning the last level's solution", self.name)
            x = x0
        return x, status, info

    def _level_qp(self, k, lvl, keep_in, M, c, Q, k_rank, x0, Z, ineq, lam=0.0):
        """Solve level k's QP in (y, s) with z = Q y, then polish it; y (and s) or None."""
        r = Z.shape[1]
        C = lvl.C[keep_in] if lvl.C is not None else np.zeros((0, x0.size))
        m = C.shape[0]
        ZQ = Z @ Q
        H = np.zeros((r + m, r + m))
        g = np.zeros(r + m)
        me = 0 if M is None else M.shape[0]
        lam = lam if M is not None else 0.0  # the level's damping, raised by its step limit if needed
        # damping rows λ·(y + (Z Q)ᵀx₀) on every free coordinate (docs/hqp.md, "Damped levels"): with no
        # binding row only the row-space block differs from the least-squares path, and the levels
        # below re-decide the rest; where a bound binds, the motion it forces is priced too
        md = r if lam > 0 and k_rank else 0
        K = np.zeros((me + m + md, r + m))  # the level's residual is ‖K y − d‖
        d = np.zeros(me + m + md)
        if M is not None:
            MQ = M @ Q[:, :k_rank]
            H[:k_rank, :k_rank] = MQ.T @ MQ
            g[:k_rank] = -MQ.T @ c
            K[:me, :k_rank], d[:me] = MQ, c
            if md:  # ½λ²‖(Z Q)ᵀx₀ + y‖²: the free part of the whole x, x₀'s included
                s_all = ZQ.T @ x0
                H[np.arange(md), np.arange(md)] += lam**2
                K[me + m + np.arange(md), np.arange(md)] = lam
                g[:md] += lam**2 * s_all
                d[me + m :] = -lam * s_all
        if m:
            w = lvl.w_in[keep_in]
            H[r + np.arange(m), r + np.arange(m)] = w**2
            K[me + np.arange(m), r + np.arange(m)] = w
        Gi, loi, hii, tlo, thi = ineq.reduced(x0, ZQ, with_targets=True)
        G = np.vstack([np.hstack([Gi, np.zeros((Gi.shape[0], m))]), np.hstack([C @ ZQ, -np.eye(m)])])
        if m:
            lo_m, hi_m = lvl.lower[keep_in] - C @ x0, lvl.upper[keep_in] - C @ x0
        else:
            lo_m = hi_m = np.zeros(0)
        lo, hi = np.concatenate([loi, lo_m]), np.concatenate([hii, hi_m])
        targets = (np.concatenate([tlo, lo_m]), np.concatenate([thi, hi_m]))
        out = self.engine.solve(k, H, g, G, lo, hi, singular=k_rank < r and not md)
        if out is None:
            return None
        y, active = out
        return polish_active_set(K, d, G, lo, hi, y, self.rank_tol, active, targets)

    def _minimum_norm(self, x0, Z, ineq):
        """min ½‖x₀ + Z z‖² s.t. 𝓘: closed form when it satisfies 𝓘, else a QP; None if that fails."""
        r = Z.shape[1]
        if r == 0:
            return x0, 0
        x = x0 - Z @ (Z.T @ x0)
        if ineq.holds(x):
            return x, 0
        G, lo, hi, tlo, thi = ineq.reduced(x0, Z, with_targets=True)
        out = self.engine.solve(0, np.eye(r), Z.T @ x0, G, lo, hi)
        if out is None:
            return None, 1
        y = polish_active_set(np.eye(r), -Z.T @ x0, G, lo, hi, out[0], self.rank_tol, out[1], (tlo, thi))
        return x0 + Z @ y, 1

    def _raise_failure(self, k, ineq, x0, Z):
        """Tell infeasible hard rows (nothing satisfies 𝓘 at level 1) from a solver failure."""
        if k == 1:
            r = Z.shape[1]
            G, lo, hi = ineq.reduced(x0, Z)
            if self.engine.solve(-1, np.eye(r), np.zeros(r), G, lo, hi) is None:
                raise InfeasibleHardConstraints(f"the hard rows admit no solution ({self.engine.name}: infeasible)")
        raise NoSolutionFound(k, self.name, f"the {self.engine.name} QP found no solution", partial=x0 if k > 1 else None)
