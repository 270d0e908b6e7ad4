"""The native backend on degenerate hierarchies (a benchmark, not yet a test: issue #9's fuzz kinds).

    python -m benchmarks.hqp_degenerate [--seeds 4] [--start 0] [--instances 150] [--against nullspace,...]

Rank-deficient and duplicated rows, row scales from 1e-8 to 1e8, nearly contradictory hard
rows, damping and step limits. Prints, per seed, the solves that failed (NoSolutionFound or
InfeasibleHardConstraints: every instance is feasible), those lexicographically worse than each
reference backend of ``--against`` (``nullspace`` by default) where its point keeps the hard
rows (scaled by their norms, within 1e-9), how many more only lose to a point of it outside
them, the worst hard-row violation (scaled by the row norms) and the active-set iterations
(median, max). With several references also the instances worse than any of them, and how
many of those by more than 1e-3, 1e-1 and 1 relative (at the first level that differs).

Each instance is feasible by construction. The native answer is checked against the Python
cascade (``nullspace``, where it answers; the independent reference's QPs do not converge on
these): it may never be lexicographically worse by more than 1e-6 relative. The hard rows hold
(scaled by the row norms), feasible hard rows are never called infeasible, and no solve takes
more than 10× the median of its run, counted in active-set iterations, not seconds, so that
the test does not depend on the machine's load.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from wbqp import hqp


def degenerate(rng):
    n = int(rng.integers(6, 16))
    levels = []
    for _ in range(int(rng.integers(2, 5))):
        m = int(rng.integers(1, n + 2))
        rank = int(rng.integers(1, m + 1))
        A = rng.normal(size=(m, rank)) @ rng.normal(size=(rank, n))
        if m > 1 and rng.random() < 0.3:
            A[-1] = A[0]  # a duplicated row
        scale = 10.0 ** rng.uniform(-8, 8, size=(m, 1)) if rng.random() < 0.3 else np.ones((m, 1))
        b = rng.normal(size=m) * 3
        kw = {}
        if rng.random() < 0.4:
            mi = int(rng.integers(1, 4))
            C = rng.normal(size=(mi, n)) * (10.0 ** rng.uniform(-8, 8, size=(mi, 1)) if rng.random() < 0.3 else 1.0)
            kw = dict(C=C, lower=C @ rng.normal(size=n) + rng.uniform(0, 1, mi))
        damping = float(rng.choice([0.0, 0.0, 0.1, 1.0]))
        limit = float(rng.choice([np.inf, np.inf, 1.0, 0.3]))
        levels.append(hqp.Level(A=scale * A, b=scale[:, 0] * b, damping=damping, step_limit=limit, **kw))
    bound = float(rng.choice([0.05, 0.5, 5.0]))
    C = np.eye(n)
    lower, upper = -bound * np.ones(n), bound * np.ones(n)
    if rng.random() < 0.3:  # a nearly contradictory pair: x0 ≥ c and x0 ≤ c + 1e-9, scaled
        s = 10.0 ** rng.uniform(-8, 8)
        c = rng.uniform(-bound / 2, bound / 2)
        C = np.vstack([C, s * np.eye(n)[:1], -s * np.eye(n)[:1]])
        lower = np.concatenate([lower, [s * c], [-s * (c + 1e-9)]])
        upper = np.concatenate([upper, [np.inf, np.inf]])
    return levels, hqp.Level(C=C, lower=lower, upper=upper, name="bounds")


def _no_worse(costs, other, rtol=1e-6):
    """costs is not lexicographically worse than other beyond rtol (better is fine)."""
    for f, g in zip(costs, other):
        if f > g + rtol * max(1.0, g):
            return False
        if f < g - rtol * max(1.0, g):
            return True
    return True


def _scaled_violation(hard, x) -> float:
    """The largest violation of the hard rows at x, each row scaled by its norm (both sides)."""
    return float(np.max(hard.violation(x) / np.linalg.norm(hard.C, axis=1)))


def _excess(costs, other, rtol=1e-6) -> float:
    """How far costs is above other, relative, at the first level where they differ beyond rtol
    (0 when costs is not lexicographically worse)."""
    for f, g in zip(costs, other):
        if f > g + rtol * max(1.0, g):
            return (f - g) / max(1.0, g)
        if f < g - rtol * max(1.0, g):
            return 0.0
    return 0.0


def references(levels, hard, against):
    """(name, solution) for each backend of ``against`` that answers."""
    for name in against:
        try:
            yield name, hqp.Solver(name).solve(levels, hard)
        except (hqp.NoSolutionFound, hqp.InfeasibleHardConstraints):
            continue


def parse_against(parser: argparse.ArgumentParser, text: str) -> tuple[str, ...]:
    """The backends of a comma-separated ``--against``; an unknown one is a usage error naming the valid ones."""
    against = tuple(b.strip() for b in text.split(",") if b.strip())
    unknown = [b for b in against if b not in hqp.backends()]
    if unknown:
        parser.error(f"unknown backend(s) {unknown}; valid: {sorted(hqp.backends())}")
    return against


def run(count: int, seed: int, against: tuple[str, ...] = ("nullspace",)) -> dict:
    rng = np.random.default_rng(seed)
    solver = hqp.Solver("native")
    failed, viol, iterations = [], 0.0, []
    worse = {b: [] for b in against}
    other_outside = {b: 0 for b in against}
    excess = {}  # instance: the largest excess over the references that keep the hard rows
    for i in range(count):
        levels, hard = degenerate(rng)
        try:
            sol = solver.solve(levels, hard)
        except (hqp.NoSolutionFound, hqp.InfeasibleHardConstraints) as exc:
            failed.append((i, type(exc).__name__))
            continue
        iterations.append(sol.info["iterations"])
        viol = max(viol, _scaled_violation(hard, sol.x))
        for name, other in references(levels, hard, against):
            # the Python backends' tolerance on the hard rows is absolute: on a row scaled by 1e-8
            # their point may lie far outside in x, and a lower cost there proves nothing
            if _no_worse(sol.costs, other.costs):
                continue
            if _scaled_violation(hard, other.x) <= 1e-9:
                worse[name].append(i)
                excess[i] = max(excess.get(i, 0.0), _excess(sol.costs, other.costs))
            else:
                other_outside[name] += 1
    it = np.asarray(iterations)
    e = np.asarray(list(excess.values()))
    out = {"seed": seed, "instances": count, "failed": failed}
    for name in against:
        out[f"worse_than_{name}"] = worse[name]
        out[f"{name}_lower_but_outside_the_hard_rows"] = other_outside[name]
    if len(against) > 1:
        out["worse_than_any"] = sorted(excess)
        out["worse_than_any_by"] = {f">{t:g}": int(np.sum(e > t)) for t in (1e-3, 1e-1, 1.0)}
    out.update({"worst_scaled_hard_violation": viol, "iterations_median": float(np.median(it)),
                "iterations_max": int(it.max())})
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=4)
    parser.add_argument("--start", type=int, default=0, help="the first seed")
    parser.add_argument("--instances", type=int, default=150)
    parser.add_argument("--against", default="nullspace",
                        help="comma-separated reference backends (e.g. nullspace,cascade-daqp,cascade-quadprog,cascade-clarabel)")
    args = parser.parse_args()
    against = parse_against(parser, args.against)
    for seed in range(args.start, args.start + args.seeds):
        print(run(args.instances, seed, against), flush=True)


if __name__ == "__main__":
    main()
