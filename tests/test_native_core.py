"""The native core (wbqp._core, wbqp._core_avx2): no allocation in a steady state, determinism, the two
builds, warm starts, bad input."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zlib
from pathlib import Path

import numpy as np
import pytest

from wbqp import InvalidInput, hqp

from .hqp_problems import FAMILIES, lexicographic_ok

REPO = Path(__file__).resolve().parents[1]


def _eigen_include() -> Path | None:
    for p in sys.path:
        d = Path(p) / "cmeel.prefix" / "include" / "eigen3"
        if (d / "Eigen" / "Core").is_file():
            return d
    return None


def test_a_steady_solve_allocates_nothing(tmp_path):
    """A test build (EIGEN_RUNTIME_NO_MALLOC, assertions on, every operator new counted) of the
    solver runs 200 random hierarchies after the first: Eigen aborts on any heap allocation, and
    the program fails on any other."""
    cxx = os.environ.get("CXX") or shutil.which("g++") or shutil.which("c++")
    eigen = _eigen_include()
    assert cxx, "no C++ compiler: the native core could not have been built either"
    assert eigen, "Eigen's headers (cmeel-eigen, in the test extra) are not installed"
    exe = tmp_path / "no_malloc"
    src = REPO / "wbqp" / "cpp"
    subprocess.run([cxx, "-O1", "-std=c++17", "-DEIGEN_RUNTIME_NO_MALLOC", f"-I{src}", "-isystem", str(eigen),
                    str(REPO / "tests" / "native" / "no_malloc.cpp"), str(src / "hqp.cpp"), "-o", str(exe)],
                   check=True, capture_output=True, text=True)
    out = subprocess.run([str(exe)], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "allocations 0" in out.stdout and "with the active set" in out.stdout


def _cases(family, count):
    rng = np.random.default_rng(zlib.crc32(family.encode()) + 99)
    return [FAMILIES[family](rng) for _ in range(count)]


@pytest.mark.parametrize("core", ["auto", "baseline"])
@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_the_same_inputs_give_bitwise_the_same_x(family, core):
    """Two solvers fed the same sequence of hierarchies (each warm-started from its last) agree bit
    for bit, and so does a cold solver on each one's first."""
    a, b = hqp.Solver("native", core=core), hqp.Solver("native", core=core)
    cases = _cases(family, 40)
    first = [hqp.Solver("native", core=core).solve(*cases[0]).x for _ in range(2)]
    assert np.array_equal(*first)
    for levels, hard in cases:
        assert np.array_equal(a.solve(levels, hard).x, b.solve(levels, hard).x)


def test_the_cpu_chooses_the_build():
    """auto: the AVX2 + FMA build where the CPU runs it and the install has it; baseline: wbqp._core."""
    from wbqp import _core
    from wbqp.hqp.backends.native import load_core

    assert load_core("baseline") is _core and _core.build_info["isa"] == "baseline"
    auto = load_core("auto")
    try:
        from wbqp import _core_avx2
    except ImportError:
        _core_avx2 = None
    if _core.cpu_has_avx2_fma() and _core_avx2 is not None:
        assert auto is _core_avx2 and auto.build_info["isa"] == "avx2+fma"
        assert load_core("avx2") is _core_avx2
    else:
        assert auto is _core
        with pytest.raises(InvalidInput, match="avx2"):
            load_core("avx2")
    assert hqp.Solver("native").backend.module is auto  # WBQP_CORE unset in the tests


def test_an_unknown_build_names_the_valid_ones(monkeypatch):
    from wbqp.hqp.backends.native import load_core

    with pytest.raises(InvalidInput, match="core='sse' .*valid: .*'auto', 'baseline', 'avx2'"):
        hqp.Solver("native", core="sse")
    monkeypatch.setenv("WBQP_CORE", "fastest")
    with pytest.raises(InvalidInput, match="WBQP_CORE='fastest'"):
        load_core()
    with pytest.raises(InvalidInput, match="WBQP_CORE='fastest'"):
        hqp.Solver("native")


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_the_two_builds_agree_to_round_off(family):
    """The AVX2 build fuses multiply and add, so it is not bitwise the baseline's; on every family
    the two give the same level costs (1e-9 relative) and the same x (1e-7)."""
    fast, base = hqp.Solver("native", core="auto"), hqp.Solver("native", core="baseline")
    for levels, hard in _cases(family, 40):
        a, b = fast.solve(levels, hard), base.solve(levels, hard)
        assert lexicographic_ok(a.costs, b.costs, 1e-9), (a.costs, b.costs)
        np.testing.assert_allclose(a.x, b.x, atol=1e-7)


def test_warm_starts_give_the_cold_answers_on_a_drifting_hierarchy():
    """A controller's hierarchies change slowly: the kept active sets give the answers of cold solves."""
    rng = np.random.default_rng(11)
    levels, hard = FAMILIES["saturated_bounds"](rng)
    warm = hqp.Solver("native")
    iterations = []
    for step in range(60):
        moved = [hqp.Level(A=lvl.A, b=lvl.b + 0.01 * step, C=lvl.C, lower=lvl.lower, upper=lvl.upper) for lvl in levels]
        w = warm.solve(moved, hard)
        cold = hqp.Solver("native").solve(moved, hard)
        assert lexicographic_ok(w.costs, cold.costs, 1e-9)
        np.testing.assert_allclose(w.x, cold.x, atol=1e-9)
        iterations.append((w.info["iterations"], cold.info["iterations"]))
    assert sum(w for w, _ in iterations[1:]) <= sum(c for _, c in iterations[1:])


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_input_is_refused_before_the_core(bad):
    A = np.eye(3)
    A[1, 2] = bad
    with pytest.raises(InvalidInput, match="non-finite"):
        hqp.solve([hqp.Level(A=A, b=np.ones(3))], backend="native")
    with pytest.raises(InvalidInput, match="NaN|non-finite"):
        hqp.solve([hqp.Level(A=np.eye(3), b=np.ones(3))],
                  hqp.Level(C=np.eye(3), lower=[np.nan, 0, 0], upper=np.ones(3)), backend="native")


def test_unknown_option_names_the_valid_ones():
    with pytest.raises(InvalidInput, match="valid: .*rank_tol"):
        hqp.Solver("native", rank_tolerance=1e-6)


def test_infeasible_hard_rows_and_a_scaled_feasible_pair():
    with pytest.raises(hqp.InfeasibleHardConstraints):
        hqp.solve([hqp.Level(A=[[1.0]], b=[0.0])],
                  hqp.Level(C=[[1.0], [1.0]], lower=[1.0, -np.inf], upper=[np.inf, 0.0]), backend="native")
    # the same row scaled by 1e8 and 1e-8, feasible at x = 1: tolerances follow the row scale
    hard = hqp.Level(C=[[1e8], [1e-8]], lower=[1e8, -np.inf], upper=[np.inf, 1e-8])
    sol = hqp.solve([hqp.Level(A=[[1.0]], b=[0.0])], hard, backend="native")
    assert sol.x[0] == pytest.approx(1.0, abs=1e-12)


def _stored(tag, stem="hqp_degenerate"):
    """A hierarchy of benchmarks/hqp_degenerate.py (or another) that once went wrong, from tests/data."""
    d = np.load(REPO / "tests" / "data" / f"{stem}_{tag}.npz" if tag else REPO / "tests" / "data" / f"{stem}.npz")
    keys = ("A", "b", "C", "lower", "upper", "weights")
    levels = [hqp.Level(**{k: d[f"L{i}_{k}"] for k in keys if f"L{i}_{k}" in d},
                        damping=float(d[f"L{i}_damping"]), step_limit=float(d[f"L{i}_step_limit"]))
              for i in range(int(d["p"]))]
    return levels, hqp.Level(C=d["hard_C"], lower=d["hard_lower"], upper=d["hard_upper"], name="bounds")


@pytest.mark.parametrize("tag", ["4_140", "6_12"])
def test_a_level_starts_only_from_inherited_rows_on_their_bound(tag):
    """Two held-out degenerate hierarchies that came back "optimal" with hard rows broken by 2.7 and
    1.7e-2 (scaled by the row norms): a level inherited, from the working set of the level above,
    a row that held there with a nonzero slack; its first step then moved the rows in the working
    set's span, which the ratio test skips, across their bounds. Every row holds now."""
    levels, hard = _stored(tag)
    sol = hqp.solve(levels, hard, backend="native")
    assert sol.status == ["optimal"] * len(levels)
    assert np.max(hard.violation(sol.x) / np.linalg.norm(hard.C, axis=1)) <= 1e-9  # scaled by the row norms


def test_a_skipped_row_is_not_broken_by_the_working_sets_correction():
    """The balance stack after a joint came back inside its limits (issue 13's recovery test): the
    last level's working set was full and ill-conditioned, and the correction that put a row back
    on its bound (2.8e-11 off) moved two rows in its span, which the ratio test skips, across their
    velocity bounds by 4e-7 and then 4.7e-5. The step now leaves the rows within tolerance alone
    when a skipped row would break."""
    levels, hard = _stored(None, "hqp_skipped_row")
    sol = hqp.solve(levels, hard, backend="native")
    assert sol.status == ["optimal"] * len(levels)
    assert np.max(hard.violation(sol.x) / (1.0 + np.abs(np.where(hard.C @ sol.x > 0, hard.upper, hard.lower)))) <= 1e-10


def test_a_warm_started_sequence_keeps_every_hard_row_without_a_cold_retry():
    """306 ticks of the balance stack as issue 13's recovery test ran them (a joint coming back inside
    its limits), solved warm in order. At the last, a hard row that had crept 1.4e-9 past its
    bound joined the last level's working set at alpha 0; its correction through a pivot of
    6.8e-5 broke a skipped row, which joined in turn, up to a wrist velocity bound broken by
    4.8e-3. The step retaken after a skipped row breaks now corrects no row of the working set."""
    d = np.load(REPO / "tests" / "data" / "hqp_creep_sequence.npz")
    solver, worst = hqp.Solver("native"), 0.0
    for t in range(int(d["ticks"])):
        levels = [hqp.Level(A=d[f"t{t}_L{i}_A"], b=d[f"t{t}_L{i}_b"], weights=d[f"t{t}_L{i}_weights"])
                  for i in range(int(d["p"]))]
        hard = hqp.Level(C=d[f"t{t}_hard_C"], lower=d[f"t{t}_hard_lower"], upper=d[f"t{t}_hard_upper"])
        sol = solver.solve(levels, hard)
        assert sol.status == ["optimal"] * len(levels) and not sol.info["cold_retry"], t
        bound = np.where(hard.C @ sol.x > 0, hard.upper, hard.lower)
        worst = max(worst, float(np.max(hard.violation(sol.x) / (1.0 + np.abs(bound)))))
    assert worst <= 1e-9  # the solver's hard_tol, relative


@pytest.mark.parametrize("backend", ["native", "nullspace"])
def test_minimum_norm_step_when_no_level_froze_a_coordinate(backend):
    """Level 1 (x ≥ 0) holds at the point phase 1 finds for the hard row x ≥ 1 and freezes
    nothing: the final minimum-norm step then works in all of x. Its objective ‖x₀ + y‖ had
    the sign of x₀ flipped in that case, and `native` returned x = 2 instead of 1."""
    hard = hqp.Level(C=[[1.0], [1.0]], lower=[1.0, -np.inf], upper=[np.inf, 3.0], name="1 <= x <= 3")
    sol = hqp.solve([hqp.Level(C=[[1.0]], lower=[0.0], upper=[np.inf])], hard, backend=backend)
    np.testing.assert_allclose(sol.x, [1.0], atol=1e-12)
    assert sol.info.get("minimum_norm", True)


def test_light_slacks_beside_a_heavy_one():
    """A well-scaled level whose three inequality rows have norms 5.7e-6, 1.3e6 and 1.7e-3, so that
    their slacks were weighted alike (held out, seed 4 #89). As entries of the objective those
    weights made the working set's step judge the two light slacks dependent on the heavy one
    (its rank test is relative to the largest pivot): the active set stopped with the gradient
    2.8e-4 off zero on its nullspace, level 1 at 9.53324 against the 9.53312 that the Python
    cascades find. The slacks are now in the units of their cost (weight × violation)."""
    levels, hard = _stored("4_89")
    sol = hqp.solve(levels, hard, backend="native")
    for other in ("nullspace", "cascade-daqp"):
        ref = hqp.solve(levels, hard, backend=other)
        assert lexicographic_ok(sol.costs, ref.costs, 1e-6), (other, sol.costs, ref.costs)
    assert sol.hard_violation <= 1e-9


@pytest.mark.parametrize("tag", ["2_131", "3_77"])
def test_a_heavily_weighted_slack_does_not_hide_the_other_multipliers(tag):
    """A level whose inequality rows have norms of 1e7 (their slacks weighted alike): one round-off
    bound for all the multipliers made the active set stop early, 3 % and 5 % above the optimum of
    its first level; a bound per multiplier, and steepest descent off a row the minimum-norm step
    would cross back, reach the optimum that the Python cascades and clarabel agree on."""
    levels, hard = _stored(tag)
    sol = hqp.solve(levels, hard, backend="native")
    for other in ("nullspace", "cascade-clarabel"):
        ref = hqp.solve(levels, hard, backend=other)
        assert lexicographic_ok(sol.costs, ref.costs, 1e-6), (other, sol.costs, ref.costs)
    assert sol.hard_violation <= 1e-9


def test_a_warm_start_keeps_no_row_this_problem_does_not_hold():
    """Held out: seed 1 #7, solved right after #6 by the same solver. Level 1 is damped and its rows
    have norms up to 6e7, so the multipliers' round-off bound is in the hundreds. Rows the warm start
    put in the working set then stayed on multipliers of the wrong sign below that bound, and
    level 1 came back 1.5e-5 (relative) above the cold solve's 1925.88460. A row from the warm start
    that no step of this problem has reached now leaves on a wrong sign of any size, once."""
    solver = hqp.Solver("native")
    solver.solve(*_stored("1_6"))
    levels, hard = _stored("1_7")
    warm, cold = solver.solve(levels, hard), hqp.Solver("native").solve(levels, hard)
    assert warm.costs[0] == pytest.approx(1925.8846, rel=1e-6)
    assert lexicographic_ok(warm.costs[:1], cold.costs[:1], 1e-6), (warm.costs, cold.costs)
    assert warm.hard_violation <= 1e-9


def _no_worse(costs, ref_costs, rtol=1e-6):
    """costs is not lexicographically worse than ref_costs: at the first level where they differ by
    more than rtol·max(1, f*), costs is the lower."""
    for c, r in zip(costs, ref_costs):
        if abs(c - r) > rtol * max(1.0, r):
            return c < r
    return True


def _box(hard):
    """Per-coordinate bounds of hard rows that each bound one coordinate."""
    n = hard.C.shape[1]
    lo, hi = np.full(n, -np.inf), np.full(n, np.inf)
    for row, a, b in zip(hard.C, hard.lower, hard.upper):
        (j,) = np.flatnonzero(row)
        s = row[j]
        l, u = (a / s, b / s) if s > 0 else (b / s, a / s)
        lo[j], hi[j] = max(lo[j], l), min(hi[j], u)
    return lo, hi


def test_a_graded_level_takes_the_rows_below_its_largest_pivot():
    """Held out: seed 9 #107. Level 1 is undamped, with row norms from 5e-8 to 5e8 and singular
    values down to 0.128, the direction that carries 15 of the 83.12 that every Python backend
    returns: their normal equations, and native's rank rule relative to the largest pivot, take
    it as dependent. Judged row by row (each against its own norm) it is not, and taking it lowers
    the level's cost by far more than 1e-6 of it, so native takes it. The reference is scipy's
    bounded least squares on the rows themselves."""
    from scipy.optimize import lsq_linear

    levels, hard = _stored("9_107")
    sol = hqp.solve(levels, hard, backend="native")
    l1 = levels[0]
    lo, hi = _box(hard)
    ref = lsq_linear(l1.w_eq[:, None] * l1.A, l1.w_eq * l1.b, bounds=(lo, hi), method="trf", tol=1e-15, max_iter=10000)
    assert np.max(hard.violation(ref.x)) <= 1e-9
    assert sol.costs[0] <= l1.cost(ref.x) * (1 + 1e-6), (sol.costs[0], l1.cost(ref.x))
    assert sol.costs[0] < 0.9 * hqp.solve(levels, hard, backend="nullspace").costs[0]
    assert np.max(hard.violation(sol.x) / np.linalg.norm(hard.C, axis=1)) <= 1e-9


@pytest.mark.parametrize("tag", ["0_34", "8_57", "8_89"])
def test_rows_of_very_different_norms_in_one_level(tag):
    """Held out, each once far from the Python cascades:
    * seed 0 #34: level 1 damped, rows of norm 2e-7 to 1.7e9. Its active set's steps judged the
      damping's rows (norm 1) dependent next to the largest pivot and stopped at 64.02 against
      0.1504; the steps of such a level now go row by row, with its residuals summed in long double;
    * seed 8 #57: a posture's QR of M read level 2's rank as 8 where its rows read 7, filled every
      free coordinate for 2.5e-7 of level 2, and left level 3 at 175.4 against 145.0;
    * seed 8 #89: the violated rows of level 1 (norms 5e-5 to 3e-2 beside equality rows of 1e6)
      were frozen at unit norm; in the units of the level's cost they are below its rank rule,
      and freezing them left level 2 at 5.4e11 against 3.9e10."""
    levels, hard = _stored(tag)
    sol = hqp.solve(levels, hard, backend="native")
    checked = 0
    for other in ("nullspace", "cascade-daqp", "cascade-quadprog"):
        try:
            ref = hqp.solve(levels, hard, backend=other)
        except hqp.NoSolutionFound:  # daqp and quadprog each refuse one of these
            continue
        checked += 1
        assert _no_worse(sol.costs, ref.costs), (other, sol.costs, ref.costs)
    assert checked >= 2
    assert np.max(hard.violation(sol.x) / np.linalg.norm(hard.C, axis=1)) <= 1e-9


@pytest.mark.parametrize("tag", ["8_104", "5_137"])
def test_a_damped_level_takes_its_least_squares_point_only_where_its_minimiser_keeps_the_rows(tag):
    """Held out: a step-limited level (seed 8 #104, level 3; seed 5 #137, level 4) minimises
    ½λ²‖Zᵀx‖² over every free coordinate, so its minimiser also puts the part of Zᵀx outside its
    row space at zero. The least-squares point leaves that part where it was, and was taken as
    the optimum because it kept the rows; at the minimiser a bound binds, and the QP there is
    lower: 11.1127 against 11.1061 (5.9e-4), and 3.2115e15 against 3.2080e15 (1.1e-3), the
    values nullspace and the certification agree on."""
    from benchmarks.hqp_certify import certify

    levels, hard = _stored(tag)
    sol = hqp.solve(levels, hard, backend="native")
    ref = hqp.solve(levels, hard, backend="nullspace")
    assert _no_worse(sol.costs, ref.costs), (sol.costs, ref.costs)
    for level, kind, f, best in certify(levels, hard, sol.x):
        assert np.isnan(best) or f <= best + 1e-6 * max(1.0, abs(best)), (level, kind, f, best)


def test_a_level_larger_than_any_before_grows_the_workspace():
    """Levels of 5, 12 and 39 equality rows, then of 5 and 51 (the same total): the second solve
    equals a fresh solver's bitwise. Before, the workspace grew only with the total and the
    51-row level overran buffers sized for 39 (an online change of the stack found it)."""
    rng = np.random.default_rng(402)
    n = 45

    def problem(sizes):
        return [hqp.Level(A=rng.normal(size=(m, n)), b=rng.normal(size=m)) for m in sizes]

    first, second = problem([5, 12, 39]), problem([5, 51])
    warm = hqp.Solver("native")
    warm.solve(first)
    x = warm.solve(second).x
    assert np.array_equal(x, hqp.Solver("native").solve(second).x)
