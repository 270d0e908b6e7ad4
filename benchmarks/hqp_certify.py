"""Certify the native backend's answers on degenerate hierarchies, level by level (a benchmark, not a test).

    python -m benchmarks.hqp_certify [--seeds 12] [--start 0] [--instances 150] [--all] [--against nullspace,...]
    python -m benchmarks.hqp_certify --sequence FILE [--every N]

``benchmarks/hqp_degenerate.py`` compares ``native`` with ``nullspace``. On these hierarchies
that comparison proves little either way: the two backends judge numerical rank, step limits
and violated rows each in their own way, so a lower cost of one at some level may lie outside
the other's optimal set of the levels above. This asks a question of native's x* alone:

    for each level k, is f_k(x*) the minimum of level k over the set that the levels above
    leave, as docs/hqp.md defines it?

That set is read off x*. Each level above keeps its equality residual and the values of the
rows it violates: their span is frozen by the documented rank rule (the rows in the units of
the level's cost, in the free coordinates, taken while the part of the next one outside the
span so far exceeds rank_tol = 1e-9 times the first; on an undamped level without a step limit
whose rows below that lower its least-squares cost by more than 1e-6·max(1, f), on while a row
keeps more than rank_tol of its own norm).
The rows it satisfies, and the hard rows, stay inequalities. Level k's own problem is its cost,
plus ½λ²‖Zᵀx‖² when it is damped. When it has a step limit Δ, λ is raised as the least-squares
pass raises it: the smallest λ' ≥ λ that brings the row-space part of Zᵀx to Δ (ignoring the
inequality rows). Each level is a convex QP in (z, s), solved by Clarabel, PIQP or proxsuite
(``tests/hqp_problems._accurate_qp``), independently of the backends; the inequality rows are
widened by 1e-10·(1 + |bound|), as in the slack reference. A recorded tick (``--sequence``) is
judged on rows widened by 1e-13·(1 + |bound|) only, by the best of four solvers' points pulled back
into that set (``certify_tick``, ``pulled_qp``): on saturated ticks 1e-10 alone buys the reference
1e-5 of a level's cost.

If every level k is within 1e-6·max(1, f_k*) of its minimum, x* is lexicographically optimal
under the documented semantics. The argument is by induction: level 1's set is the hard rows',
and a level's set is the true optimal set of the levels above when each of them is optimal.

Printed per seed: the instances checked (by default those hqp_degenerate lists as worse than
``nullspace``, or than any backend of ``--against``; ``--all``: every instance), how many were
certified at every level, the levels above their minimum by more than 1e-6 relative
(instance, level, kind, relative excess), and the levels whose reference QP failed (no verdict).
"""

from __future__ import annotations

import argparse
import sys
import warnings

import numpy as np

from benchmarks.hqp_degenerate import _no_worse, _scaled_violation, degenerate, parse_against, references
from tests.hqp_problems import _accurate_qp
from wbqp import hqp

RANK_TOL = 1e-9  # the native backend's default rank_tol
VIOLATED_TOL = 1e-9  # and its violated_tol
BAND = 1e-10


def _unit(C: np.ndarray) -> np.ndarray:
    norms = np.linalg.norm(C, axis=1)
    norms[norms == 0.0] = 1.0
    return norms


def _independent(rows: np.ndarray, graded: bool) -> np.ndarray:
    """An orthonormal basis (k, r) of the span of the rows the documented rank rule takes: the row
    with the largest part left outside the span so far, while that part exceeds rank_tol times
    the first one; with ``graded``, then on while some row keeps more than rank_tol of its own
    norm. Gram–Schmidt, twice, here; a Householder QR in the core."""
    own = np.linalg.norm(rows, axis=1)
    left = rows.astype(float).copy()
    basis: list[np.ndarray] = []
    first, past = None, False
    while len(basis) < rows.shape[1]:
        norms = np.linalg.norm(left, axis=1)
        p = int(np.argmax(norms)) if norms.size else 0
        if first is None:
            first = norms[p] if norms.size else 0.0
        if not past and norms.size and norms[p] > RANK_TOL * first and norms[p] > 0.0:
            pass
        elif graded:
            past = True
            eligible = norms > RANK_TOL * own
            if not eligible.any():
                break
            p = int(np.flatnonzero(eligible)[np.argmax(norms[eligible])])
        else:
            break
        q = left[p] / norms[p]
        for b in basis:
            q -= (q @ b) * b
        q /= np.linalg.norm(q)
        basis.append(q)
        for _ in range(2):
            left -= np.outer(left @ q, q)
    return np.array(basis).reshape(len(basis), rows.shape[1])


def _shrink(Z: np.ndarray, rows: np.ndarray, graded: bool = False) -> np.ndarray:
    """Z times the nullspace of rows·Z, by the documented rank rule."""
    if rows.shape[0] == 0 or Z.shape[1] == 0:
        return Z
    B = _independent(rows @ Z, graded)
    if B.shape[0] == 0:
        return Z
    Q, _ = np.linalg.qr(B.T, mode="complete")
    return Z @ Q[:, B.shape[0]:]


def _graded(lvl: hqp.Level, Z: np.ndarray, x: np.ndarray) -> bool:
    """Whether an undamped level without a step limit takes the rows below its largest pivot: when
    they lower its least-squares cost (at x's part outside Z) by more than 1e-6·max(1, f)."""
    if lvl.A is None or lvl.damping > 0 or np.isfinite(lvl.step_limit) or Z.shape[1] == 0:
        return False
    M = lvl.w_eq[:, None] * lvl.A @ Z
    c = lvl.w_eq * (lvl.b - lvl.A @ (x - Z @ (Z.T @ x)))
    B0, B1 = _independent(M, False), _independent(M, True)
    if B1.shape[0] == B0.shape[0]:
        return False
    cost = lambda B: 0.5 * float(np.sum((M @ B.T @ np.linalg.lstsq(M @ B.T, c, rcond=None)[0] - c) ** 2))  # noqa: E731
    f0, f1 = cost(B0), cost(B1)
    return f0 - f1 > 1e-6 * max(1.0, f1)


def _limited_damping(lvl: hqp.Level, Z: np.ndarray, x: np.ndarray) -> float:
    """The λ of a step-limited level: the smallest λ' ≥ λ with ‖t(λ')‖ ≤ Δ, t the damped
    least-squares point of its equality rows in the row-space part of Zᵀx."""
    lam = lvl.damping
    if lvl.A is None or Z.shape[1] == 0:
        return lam
    M = lvl.w_eq[:, None] * lvl.A @ Z
    rhs = lvl.w_eq * (lvl.b - lvl.A @ (x - Z @ (Z.T @ x)))  # the part of x the levels above fixed
    U, s, _ = np.linalg.svd(M, full_matrices=False)
    keep = s > RANK_TOL * s[0] if s.size and s[0] > 0 else np.zeros(0, bool)
    s, beta = s[keep], U[:, keep].T @ rhs
    norm = lambda lam_: float(np.linalg.norm(s * beta / (s**2 + lam_**2)))  # noqa: E731
    if norm(lam) <= lvl.step_limit:
        return lam
    lo, hi = lam, max(1.0, 2.0 * lam)
    while norm(hi) > lvl.step_limit:
        hi *= 10.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if norm(mid) > lvl.step_limit else (lo, mid)
    return hi


def _bounded_least_squares(lvl, lam, Z, x, G, lo, hi) -> float:
    """min ½‖W(A(x + Z z) − b)‖² + ½λ²‖Zᵀx + z‖² when every row of G is ±(a unit vector): a bounded
    least-squares problem, which scipy's trust-region reflective method solves on the rows
    themselves (the interior-point QPs, on their normal equations, fail at row scales of 1e±8)."""
    from scipy.optimize import lsq_linear

    r = Z.shape[1]
    lower, upper = np.full(r, -np.inf), np.full(r, np.inf)
    for g, l, u in zip(G, lo, hi):
        nz = np.flatnonzero(np.abs(g) > 1e-12)
        if len(nz) != 1 or abs(abs(g[nz[0]]) - 1.0) > 1e-12:
            return np.nan
        j, sign = nz[0], np.sign(g[nz[0]])
        l, u = (l, u) if sign > 0 else (-u, -l)
        lower[j], upper[j] = max(lower[j], l), min(upper[j], u)
    if np.any(lower > upper):
        return np.nan
    A = lvl.w_eq[:, None] * lvl.A @ Z
    b = lvl.w_eq * (lvl.b - lvl.A @ x)
    if lam > 0:
        A, b = np.vstack([A, lam * np.eye(r)]), np.concatenate([b, -lam * (Z.T @ x)])
    sol = lsq_linear(A, b, bounds=(lower, upper), method="trf", tol=1e-15, max_iter=10000)
    return lvl.cost(x + Z @ sol.x)


def certify(levels: list[hqp.Level], hard: hqp.Level, x: np.ndarray, *, band: float | None = None,
            qp=None) -> list[tuple[int, str, float, float]]:
    """Per level: (level, kind, f_k(x), the minimum over the set the levels above leave at x, f_k(x)
    itself when they leave no free coordinate, nan when its QP failed). kind: exact, damped or limited.

    ``band`` (default :data:`BAND`) widens the inequality rows by band·(1 + |bound|); ``qp(P, q, G, h)``
    (default ``tests.hqp_problems._accurate_qp``) solves each level's QP, RuntimeError when it cannot;
    it may return (z, lower) instead (:func:`pulled_qp`): z a point of the set, lower (or None) a bound
    from below on the QP's minimum; then a level whose z does not beat x by the sequences' tolerance
    (REL_TOL, ABS_TOL) is judged by the bound, and gets nan when it is None or short of the tolerance.
    :func:`certify_tick` passes :data:`TIGHT_BAND` and :func:`pulled_qp`."""
    band = BAND if band is None else band
    qp = _accurate_qp if qp is None else qp
    n = x.size
    Z = np.eye(n)
    if hard.A is not None:
        Z = _shrink(Z, hard.A / _unit(hard.A)[:, None])
    ineq = []  # (C, lower, upper), unit rows
    if hard.C is not None:
        norms = _unit(hard.C)
        ineq.append((hard.C / norms[:, None], hard.lower / norms, hard.upper / norms))
    out = []
    for k, lvl in enumerate(levels):
        r = Z.shape[1]
        keep = lvl.w_in > 0 if lvl.C is not None else np.zeros(0, bool)
        m = int(keep.sum())
        if m:  # the level's own inequality rows, at unit norm
            own_norms = _unit(lvl.C[keep])
            own_C = lvl.C[keep] / own_norms[:, None]
            own_lower, own_upper = lvl.lower[keep] / own_norms, lvl.upper[keep] / own_norms
        lam = _limited_damping(lvl, Z, x) if np.isfinite(lvl.step_limit) else lvl.damping
        graded = _graded(lvl, Z, x)
        kind = "limited" if np.isfinite(lvl.step_limit) else ("damped" if lam > 0 else "exact")
        best = lvl.cost(x) if r == 0 else np.nan  # no free coordinate: nothing to choose
        if r:
            P, q = np.zeros((r + m, r + m)), np.zeros(r + m)
            if lvl.A is not None:
                WAZ = lvl.w_eq[:, None] * lvl.A @ Z
                P[:r, :r] = WAZ.T @ WAZ
                q[:r] = -WAZ.T @ (lvl.w_eq * (lvl.b - lvl.A @ x))
            if lam > 0:  # ½λ²‖Zᵀx + z‖²
                P[:r, :r] += lam**2 * np.eye(r)
                q[:r] += lam**2 * (Z.T @ x)
            rows, lo, hi = [], [], []
            for C, l, u in ineq:
                rows.append(np.hstack([C @ Z, np.zeros((C.shape[0], m))]))
                lo.append(l - band * (1 + np.abs(l)) - C @ x)
                hi.append(u + band * (1 + np.abs(u)) - C @ x)
            if m:  # l ≤ C x − s ≤ u, unit rows, slacks at their weights; s = s₀ + s', s₀ x's own violation
                P[r:, r:] = np.diag((lvl.w_in[keep] * own_norms) ** 2)
                cx = own_C @ x
                s0 = cx - np.clip(cx, own_lower, own_upper)  # so that (z, s') = 0 is x itself
                q[r:] += np.diag(P[r:, r:]) * s0
                rows.append(np.hstack([own_C @ Z, -np.eye(m)]))
                lo.append(own_lower - cx + s0)
                hi.append(own_upper - cx + s0)
            P += 1e-14 * np.eye(r + m)
            G = np.vstack(rows) if rows else np.zeros((0, r + m))
            lo = np.concatenate(lo) if lo else np.zeros(0)
            hi = np.concatenate(hi) if hi else np.zeros(0)
            up, dn = np.isfinite(hi), np.isfinite(lo)
            try:
                z = qp(P, q, np.vstack([G[up], -G[dn]]), np.concatenate([hi[up], -lo[dn]]))
                bracket = isinstance(z, tuple)
                z, lower = z if bracket else (z, None)
                best = lvl.cost(x + Z @ z[:r])
                tol = REL_TOL * abs(best) + ABS_TOL
                if bracket and not lvl.cost(x) - best > tol and (lower is None or -lower > tol):
                    best = np.nan  # no point that shows x is above the minimum, nor a bound that shows it is not
            except RuntimeError:
                if m == 0 and lvl.A is not None:  # bounds only? then bounded least squares, on the rows themselves
                    best = _bounded_least_squares(lvl, lam, Z, x, G[:, :r], lo, hi)
        out.append((k + 1, kind, lvl.cost(x), best))
        # the level's optimal set, read off x: its residual and its violated rows keep their values
        frozen = []
        if lvl.A is not None and np.any(lvl.w_eq > 0):
            frozen.append((lvl.w_eq[:, None] * lvl.A)[lvl.w_eq > 0])
        if m:
            g = lvl.C[keep] @ x
            tol = VIOLATED_TOL * (1 + np.abs(g))
            violated = (g < lvl.lower[keep] - tol) | (g > lvl.upper[keep] + tol)
            if violated.any():
                frozen.append(own_C[violated] * (lvl.w_in[keep][violated] * own_norms[violated])[:, None])  # cost units
            held = ~violated
            if held.any():
                ineq.append((own_C[held], own_lower[held], own_upper[held]))
        if frozen:
            Z = _shrink(Z, np.vstack(frozen), graded)
    return out


def _beaten(levels, hard, costs, against) -> bool:
    """Whether some backend of ``against`` finds a point that keeps the scaled hard rows and is
    lexicographically better than ``costs`` by more than 1e-6 (as hqp_degenerate counts)."""
    return any(not _no_worse(costs, other.costs) and _scaled_violation(hard, other.x) <= 1e-9
               for _, other in references(levels, hard, against))


def run(count: int, seed: int, every: bool, against: tuple[str, ...] = ("nullspace",)) -> dict:
    rng = np.random.default_rng(seed)
    solver = hqp.Solver("native")  # warm-started from instance to instance, as in hqp_degenerate
    checked, certified, above, no_verdict = 0, 0, [], []
    for i in range(count):
        levels, hard = degenerate(rng)
        try:
            sol = solver.solve(levels, hard)
        except (hqp.NoSolutionFound, hqp.InfeasibleHardConstraints):
            continue
        if not every and not _beaten(levels, hard, sol.costs, against):
            continue
        checked += 1
        ok = True
        for level, kind, f, best in certify(levels, hard, sol.x):
            if np.isnan(best):
                no_verdict.append((i, level, kind))
                continue
            excess = (f - best) / max(1.0, abs(best))
            if excess > 1e-6:
                above.append((i, level, kind, float(f"{excess:.2e}")))
                ok = False
        certified += ok
    return {"seed": seed, "checked": checked, "no_level_above_its_minimum": certified,
            "above_minimum": above, "no_verdict": no_verdict}


REL_TOL, ABS_TOL = 1e-6, 1e-8  # a recorded level fails when f_k(x) − f_k* > REL_TOL·|f_k*| + ABS_TOL
#: How far a recorded tick's reference may move a row past its bound, ×(1 + |bound|). On saturated
#: ticks the band itself buys the reference cost (2.5e8 of it per unit of band here): on
#: tick 150 of the conflict variant (``benchmarks.hqp_capture --case conflict --ticks 600``), the
#: posture level's recorded cost exceeds the reference by 0.251, 0.0251 and 0.00251 at bands 1e-9,
#: 1e-10 (:data:`BAND`) and 1e-11, and by 2.5e-6 (3e-9 relative) at this one.
TIGHT_BAND = 1e-14
#: The bands :func:`certify_tick` tries, in turn, for a level the tighter one left without a verdict.
TIGHT_BANDS = (TIGHT_BAND, 1e-13)
#: How far past h⁺ a pulled-back point may be [the rows' units]: the round-off of G·z, no more.
ROUND_OFF = 1e-15
#: The solvers of :func:`pulled_qp`, with their options: two active-set methods first, which end on
#: the vertex itself, then two interior-point methods.
PULLED_SOLVERS = (("quadprog", {}), ("daqp", {"primal_tol": 1e-13}),
                  ("clarabel", {"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12, "max_iter": 500}),
                  ("piqp", {"eps_abs": 1e-11, "eps_rel": 0.0}))


def _proximal_quadprog(P, q, G, h, iterations: int = 100) -> tuple[np.ndarray, bool]:
    """Proximal-point iterations z ← argmin ½zᵀPz + qᵀz + ½ε‖z − z_k‖² s.t. Gz ≤ h, each a strictly
    convex QP for quadprog (P alone is often only semidefinite: a level's rows have less rank than its
    free coordinates), ε = 1e-5·max(1, max|P|). (z, converged): converged when a step moves z by at most
    1e-12·(1 + ‖z‖), where z is a fixed point of the map and so a minimiser of the QP itself."""
    import quadprog

    eps = 1e-5 * max(1.0, float(np.abs(P).max()))
    Pe = P + eps * np.eye(q.size)
    z = np.zeros(q.size)
    for _ in range(iterations):
        try:
            z_next = quadprog.solve_qp(Pe, -(q - eps * z), -G.T, -h, 0)[0]
        except ValueError:  # quadprog: inconsistent constraints, or a matrix it cannot factor
            return z, False
        step, z = float(np.linalg.norm(z_next - z)), z_next
        if step <= 1e-12 * (1.0 + float(np.linalg.norm(z))):
            return z, True
    return z, False


def _polished(G: np.ndarray, h: np.ndarray, z: np.ndarray) -> np.ndarray:
    """z moved onto the rows it has at their bounds (within 1e-10), by the least-norm correction, twice:
    a solver's answer on a degenerate vertex misses them by its own tolerance (~1e-13)."""
    for _ in range(2):
        active = G @ z >= h - 1e-10
        if not active.any():
            break
        z = z + np.linalg.lstsq(G[active], h[active] - G[active] @ z, rcond=None)[0]
    return z


def pulled_qp(P: np.ndarray, q: np.ndarray, G: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, float | None]:
    """min ½zᵀPz + qᵀz s.t. Gz ≤ h⁺ = max(h, 0), a set that holds z = 0 (the x being certified; a row
    x violates keeps its value): the lowest objective among the answers of :func:`_proximal_quadprog`
    and :data:`PULLED_SOLVERS`, each as it is and :func:`_polished`, first pulled back into the set
    along the ray from 0 (t·z, the largest t ≤ 1 that keeps every row within :data:`ROUND_OFF`). So
    the point returned is in the set whatever a solver's own tolerance: a level whose cost it beats
    fails for certain. Returns (z, lower): lower the least objective among the answers their solvers
    called solved (each the minimum over the set as that solver's tolerance widens it, so no more than
    the minimum over the set itself), None when no solver did. ``certify`` passes a level when
    −lower is within the tolerance, fails it when z beats x by more, and else gives no verdict."""
    import qpsolvers

    h = np.maximum(h, 0.0)
    f = lambda z: 0.5 * z @ P @ z + q @ z  # noqa: E731
    answers = [_proximal_quadprog(P, q, G, h)]
    for name, options in PULLED_SOLVERS:
        try:
            sol = qpsolvers.solve_problem(qpsolvers.Problem(P, q, G if h.size else None, h if h.size else None),
                                          solver=name, **options)
        except Exception:  # noqa: BLE001 - a solver that refuses the problem (not positive definite) gives no candidate
            continue
        answers.append((sol.x, bool(sol.found)))
    best, z_best, lower = 0.0, np.zeros(q.size), None
    for answer, found in answers:
        if answer is None or not np.all(np.isfinite(answer)):
            continue
        if found:  # a minimum over the set as the solver's tolerance widened it: a bound from below
            lower = min(f(answer), 0.0 if lower is None else lower)
        for z in (answer, _polished(G, h, answer)):
            g = G @ z
            over = g > h + ROUND_OFF
            t = 1.0 if not over.any() else float(min(1.0, np.min((h[over] + ROUND_OFF) / g[over])))
            if f(t * z) < best:
                best, z_best = f(t * z), t * z
    return z_best, lower


#: The native backend's default hard_tol: a hard row holds within hard_tol·(1 + |bound|), normalised.
HARD_TOL = 1e-9


def hard_excess(hard: hqp.Level | None, x: np.ndarray) -> float:
    """The hard rows' largest violation at x in the native backend's measure: per row, its violation
    over ‖row‖ + |bound| (≤ :data:`HARD_TOL` is within hard_tol·(1 + |bound|) on the normalised row)."""
    worst = 0.0
    if hard is None:
        return worst
    if hard.A is not None and hard.A.shape[0]:
        scale = np.linalg.norm(hard.A, axis=1) + np.abs(hard.b)
        worst = max(worst, float(np.max(np.abs(hard.A @ x - hard.b) / np.where(scale > 0, scale, 1.0))))
    if hard.C is not None and hard.C.shape[0]:
        norms, cx = np.linalg.norm(hard.C, axis=1), hard.C @ x
        for bound, over in ((hard.lower, hard.lower - cx), (hard.upper, cx - hard.upper)):
            finite = np.isfinite(bound)
            if finite.any():
                scale = norms[finite] + np.abs(bound[finite])
                worst = max(worst, float(np.max(over[finite] / np.where(scale > 0, scale, 1.0))))
    return worst


def certify_tick(levels: list[hqp.Level], hard: hqp.Level | None, x: np.ndarray):
    """One recorded tick's verdict at x: (the levels above their optimum, as (level, kind, f_k(x), f_k*),
    the levels without a verdict, as (level, kind)). Each QP by :func:`pulled_qp`, the rows widened by
    :data:`TIGHT_BAND`, or by 1e-13 for a level still without a verdict. Not wider: what the band buys
    grows with it, and at 1e-12 it fails Talos' hands level (``--case talos_limits --ticks 600``,
    ticks 126, 138, 155) by 1e-6 to 5e-6 where 1e-13 and 1e-14 find nothing better. A level fails when
    f_k(x) − f_k* > REL_TOL·|f_k*| + ABS_TOL."""
    hard = hard if hard is not None else hqp.Level()
    results = certify(levels, hard, x, band=TIGHT_BANDS[0], qp=pulled_qp)
    for band in TIGHT_BANDS[1:]:  # the levels without a verdict, on a wider band (each level's set is read off x)
        if not any(np.isnan(best) for *_, best in results):
            break
        wider = certify(levels, hard, x, band=band, qp=pulled_qp)
        results = [w if np.isnan(r[3]) else r for r, w in zip(results, wider)]
    above, no_verdict = [], []
    for level, kind, f, best in results:
        if np.isnan(best):
            no_verdict.append((level, kind))
        elif f - best > REL_TOL * abs(best) + ABS_TOL:
            above.append((level, kind, f, best))
    return above, no_verdict


def certify_sequence(path, every: int = 1) -> tuple[dict, list[str]]:
    """Certify each ``every``-th tick of a recording (:mod:`wbqp.hqp.record`) at its recorded x, level by
    level; a single-hierarchy file (``shared/data/hqp_cases``) at the default solver's answer on it.

    Returns the summary {ticks, ticks_certified, ticks_failed, failed_ticks (the first 20),
    reference_failures, solver_failures} and the lines to print: per tick the levels above their
    optimum (f_k − f_k*, relative to max(|f_k*|, 1e-300)). A level fails when f_k − f_k* > 1e-6·|f_k*|
    + 1e-8. A tick is certified when no level fails and every level's reference QP gave a verdict;
    a level whose reference QP failed is counted in reference_failures (not a failure of the tick).
    The singular-value filter is not modelled by ``certify``: a level it damped is judged against
    its exact optimum. Each tick goes through :func:`certify_tick` (rows widened by :data:`TIGHT_BAND`,
    the QPs by :func:`pulled_qp`), not through the degenerate family's chain.
    """
    from wbqp.hqp import record

    rec = record.load(path)
    lines, certified, failed, no_verdict, unsolved = [], 0, [], [], []
    for k, tick in enumerate(rec.ticks[::every]):
        x = tick.x
        if x is None:  # one hierarchy: the default solver's answer, cold
            try:
                x = hqp.Solver("default").solve(tick.levels, tick.hard).x
            except (hqp.NoSolutionFound, hqp.InfeasibleHardConstraints) as exc:
                unsolved.append(k)
                lines.append(f"tick {tick.index}: the default solver failed ({exc})")
                continue
        verdicts = len(no_verdict)
        worse, missing = certify_tick(tick.levels, tick.hard, x)
        for level, kind in missing:
            no_verdict.append((tick.index, level))
            lines.append(f"tick {tick.index} level {level} ({kind}): reference QP failed, no verdict")
        above = [f"level {level} ({kind}) f = {f:.6g}, f* = {best:.6g}, "
                 f"relative excess {(f - best) / max(abs(best), 1e-300):.2e}" for level, kind, f, best in worse]
        t = "" if tick.t is None else f" (t = {tick.t:.4f} s)"
        if above:
            failed.append(tick.index)
            lines.append(f"tick {tick.index}{t}: above the optimum: " + "; ".join(above))
        elif len(no_verdict) == verdicts:
            certified += 1
    summary = {"file": str(path), "ticks": len(rec.ticks[::every]), "ticks_certified": certified,
               "ticks_failed": len(failed), "failed_ticks": failed[:20], "reference_failures": len(no_verdict),
               "solver_failures": len(unsolved)}
    return summary, lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sequence", metavar="FILE",
                        help="certify a recorded run (IKController.record) or one hierarchy of shared/data/hqp_cases")
    parser.add_argument("--every", type=int, default=1, help="with --sequence: every N-th recorded tick")
    parser.add_argument("--seeds", type=int, default=12)
    parser.add_argument("--start", type=int, default=0, help="the first seed")
    parser.add_argument("--instances", type=int, default=150)
    parser.add_argument("--all", action="store_true", help="every instance, not only those a reference beats")
    parser.add_argument("--against", default="nullspace",
                        help="comma-separated reference backends whose better points select the instances checked")
    args = parser.parse_args(argv)
    warnings.simplefilter("ignore")
    if args.sequence is not None:
        if args.every < 1:
            parser.error(f"--every must be ≥ 1, got {args.every}")
        from wbqp.errors import WbqpError

        try:
            summary, lines = certify_sequence(args.sequence, args.every)
        except WbqpError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        for line in lines:
            print(line)
        print(summary, flush=True)
        return 1 if summary["ticks_failed"] or summary["solver_failures"] else 0
    against = parse_against(parser, args.against)
    for seed in range(args.start, args.start + args.seeds):
        print(run(args.instances, seed, args.all, against), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
