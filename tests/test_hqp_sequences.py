"""Every level at its certified optimum on the hierarchies of saturated controllers (issue 31).

* ``tests/data/hqp_sequences/*.npz``: short windows of saturated runs, every level exact, written by
  ``python -m benchmarks.hqp_capture --all`` (docs/hqp.md, "Captured sequences"). Each window is
  solved again tick after tick by one persistent ``hqp.Solver("default")`` (warm, from the window's
  first tick) and by a new solver per tick (cold), on each build of the native core this CPU runs.
* ``../shared/data/hqp_cases/*.npz``: hierarchies on which the default backend fell short (each
  file's note says what was measured); each is solved at its certified optimum, or refused as its
  note says.

Every level of every answer is certified by ``benchmarks.hqp_certify.certify_tick``: none above its
certified optimum by more than 1e-6 relative + 1e-8 absolute, no failed level, and the hard rows
within the native backend's hard_tol (1e-9·(1 + |bound|) on normalised rows, ``hard_excess``). An
answer with a level the certification leaves without a verdict (its reference QPs fail: rows scaled
1e±8) is compared instead with the reference backends of :data:`REFERENCES`: at least one of them
must hold the hard rows as tightly, and none of those may be lexicographically better by 1e-6.
On the solver of 999a9c9 the windows of S1, S2, S3 and the conflict variant fail on both builds,
and 12 of the 16 shared-case tests; the other windows (hands on separate levels, the wheeled stack,
Talos, Solo12) hold there and guard against regressions. docs/hqp.md gives the figures. The cases
issue 31 has not fixed yet are expected failures (:data:`OPEN`).
"""

from __future__ import annotations

import logging
import warnings

import numpy as np
import pytest
import scipy.linalg

from benchmarks import hqp_capture, hqp_certify
from benchmarks.hqp_degenerate import _no_worse, references
from tests.conftest import REPO
from wbqp import hqp
from wbqp.errors import InvalidInput
from wbqp.hqp import record
from wbqp.hqp.backends.native import load_core

SEQUENCES = sorted((REPO / "tests" / "data" / "hqp_sequences").glob("*.npz"))
CASES = sorted((REPO.parent / "shared" / "data" / "hqp_cases").glob("*.npz"))
#: The shared cases' expected outcome where it is not "solved at the certified optimum" (their notes).
REFUSED = {"fuzz_123": hqp.InfeasibleHardConstraints}  # hard rows contradictory by 1e-3
#: The backends an answer is compared with where the certification gives no verdict.
REFERENCES = ("cascade-quadprog", "nullspace")
#: What still fails on this machine (AMD EPYC) with issue 31 open, marked as an expected failure
#: (not strict: another CPU's rounding may pass one); remove an entry when it passes. The working
#: set's factor on these is ill-conditioned (rows dependent in the free coordinates but for
#: round-off, pivots 1e-8): multipliers of 1e13 with every sign right end the posture level
#: 1e-5 to 4e-4 above its optimum (docs/hqp.md, "Captured sequences").
OPEN = {
    "conflict": "#31 open: posture level above its optimum by up to 4e-4 (ill-conditioned working set)",
    "s2_joints_on_limits": "#31 open: posture level above its optimum (ill-conditioned working set)",
    "s3_hands_out_of_reach": "#31 open: posture level above its optimum (ill-conditioned working set)",
    "fuzz_324": "#31 open: solved now (was refused), but level 1 has no verdict and no reference holds the hard rows",
    "fuzz_457": "#31 open: 154.925 against cascade-quadprog's 154.502 (rows scaled 1e±8)",
    "fuzz_557": "#31 open: 5.8500 on the baseline core against 5.8361 (the AVX2 core reaches it)",
}


def _expect(request, stem: str) -> None:
    """Mark the running test an expected failure when its case is still open (:data:`OPEN`)."""
    if stem in OPEN:
        request.applymarker(pytest.mark.xfail(reason=OPEN[stem], strict=False))


def _cores() -> list[str]:
    """The builds of the native core this machine runs: the baseline, and the AVX2 one where the CPU has it."""
    try:
        load_core("avx2")
    except InvalidInput:
        return ["baseline"]
    return ["baseline", "avx2"]


CORES = _cores()


def _problems(tick: record.RecordedTick, x: np.ndarray, where: str) -> list[str]:
    """What keeps x from being certified on this tick's hierarchy (empty: every level certified)."""
    above, missing = hqp_certify.certify_tick(tick.levels, tick.hard, x)
    out = [f"{where}: level {level} ({kind}) f = {f:.6g}, certified f* = {best:.6g} "
           f"(+{(f - best) / max(abs(best), 1e-300):.2e} relative)" for level, kind, f, best in above]
    if missing:
        reason = _compared(tick, x)
        if reason:
            out.append(f"{where}: no verdict on level(s) {[level for level, _ in missing]} (the reference QPs "
                       f"failed), and {reason}")
    excess = hqp_certify.hard_excess(tick.hard, x)
    if excess > hqp_certify.HARD_TOL:
        out.append(f"{where}: a hard row is {excess:.2e}·(1 + |bound|) past its bound "
                   f"(hard_tol {hqp_certify.HARD_TOL:g})")
    return out


def _compared(tick: record.RecordedTick, x: np.ndarray) -> str | None:
    """None when some backend of :data:`REFERENCES` holds the hard rows within HARD_TOL (hard_excess) and
    none of those is lexicographically better than x by 1e-6 (relative to max(1, f)); else why not."""
    costs = [lvl.cost(x) for lvl in tick.levels]
    held = [(name, sol.costs) for name, sol in references(tick.levels, tick.hard, REFERENCES)
            if hqp_certify.hard_excess(tick.hard, sol.x) <= hqp_certify.HARD_TOL]
    if not held:
        return f"no backend of {REFERENCES} holds the hard rows within hard_tol"
    for name, other in held:
        if not _no_worse(costs, other):
            return f"{name} is better: costs {np.array2string(np.asarray(other), precision=7)} against " \
                   f"{np.array2string(np.asarray(costs), precision=7)}"
    return None


def _report(problems: list[str], answers: int) -> str:
    return (f"{len(problems)} problems in {answers} answers; the first 12:\n" + "\n".join(problems[:12]))


@pytest.fixture(autouse=True)
def _quiet():
    logger = logging.getLogger("wbqp")
    level = logger.level
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the reference solvers' convergence warnings
        logger.setLevel(logging.ERROR)  # the reference backends' partial-solution warnings
        try:
            yield
        finally:
            logger.setLevel(level)


def test_there_is_a_window_of_each_captured_case():
    assert {p.stem for p in SEQUENCES} == set(hqp_capture.CASES)
    assert sum(p.stat().st_size for p in SEQUENCES) < 4e6  # bytes, all of them
    for path in SEQUENCES:
        case, rec = hqp_capture.CASES[path.stem], record.load(path)
        assert len(rec.ticks) == case.window[1] - case.window[0]
        assert rec.note.startswith(f"benchmarks.hqp_capture case {case.name}:"), rec.note


@pytest.mark.parametrize("core", CORES)
@pytest.mark.parametrize("path", SEQUENCES, ids=lambda p: p.stem)
def test_every_level_of_every_captured_tick_is_at_its_certified_optimum(path, core, request):
    _expect(request, path.stem)
    rec = record.load(path)
    warm = hqp.Solver("default", core=core)
    problems, answers = [], 0
    for k, tick in enumerate(rec.ticks):
        cold = hqp.Solver("default", core=core)
        xs = []
        for mode, solver in (("warm", warm), ("cold", cold)):
            where = f"tick {k} {mode}"
            answers += 1
            try:
                x = solver.solve(tick.levels, tick.hard).x
            except (hqp.NoSolutionFound, hqp.InfeasibleHardConstraints) as exc:
                problems.append(f"{where}: {type(exc).__name__}: {exc}")
                continue
            if any(np.array_equal(x, y) for y in xs):  # the same answer: certified once
                continue
            xs.append(x)
            problems += _problems(tick, x, where)
    assert not problems, _report(problems, answers)


@pytest.mark.skipif(not CASES, reason="../shared/data/hqp_cases is absent; CI has it")
@pytest.mark.parametrize("core", CORES)
@pytest.mark.parametrize("path", CASES, ids=lambda p: p.stem)
def test_each_shared_case_is_solved_at_its_certified_optimum_or_refused(path, core, request):
    _expect(request, path.stem)
    (tick,) = record.load(path).ticks
    solver = hqp.Solver("default", core=core)
    refused = REFUSED.get(path.stem)
    if refused is not None:
        with pytest.raises(refused):
            x = solver.solve(tick.levels, tick.hard).x
            pytest.fail(f"solved, not refused: hard rows {hqp_certify.hard_excess(tick.hard, x):.2e}·(1 + |bound|) "
                        f"past their bounds; costs {[lvl.cost(x) for lvl in tick.levels]}")
        return
    try:
        x = solver.solve(tick.levels, tick.hard).x
    except (hqp.NoSolutionFound, hqp.InfeasibleHardConstraints) as exc:
        pytest.fail(f"{type(exc).__name__}: {exc}")
    problems = _problems(tick, x, path.stem)
    assert not problems, _report(problems, 1)


def test_the_certification_tells_an_optimum_from_a_point_above_it():
    """On a small hierarchy whose hard bounds bind, the default solver's answer is certified at every
    level, and a point moved off it inside what levels 1 and 2 leave (their rows' nullspace, the bounds
    kept) is found above its optimum at level 3 only, by the cost it gained."""
    rng = np.random.default_rng(31)
    n = 12
    hard = hqp.Level(C=np.eye(n), lower=-0.5 * np.ones(n), upper=0.5 * np.ones(n))
    levels = [hqp.Level(A=rng.normal(size=(2, n)), b=2.0 * rng.normal(size=2)),
              hqp.Level(A=rng.normal(size=(2, n)), b=rng.normal(size=2)),
              hqp.Level(A=np.eye(n), b=rng.normal(size=n))]
    tick = record.RecordedTick(levels, hard)
    x = hqp.Solver("default").solve(levels, hard).x
    assert np.sum(np.abs(np.abs(x) - 0.5) < 1e-9) >= 2  # bounds bind
    assert _problems(tick, x, "optimum") == []
    free = np.abs(x) < 0.4  # coordinates 0.1 or more off their bounds
    K = np.vstack([levels[0].A, levels[1].A])[:, free]
    null = scipy.linalg.null_space(K)
    assert null.shape[1] >= 1
    d = np.zeros(n)
    d[free] = null[:, 0]  # a direction levels 1 and 2 do not see
    x_above = x + 0.05 / np.abs(d).max() * d  # within the bounds
    problems = _problems(tick, x_above, "moved")
    assert len(problems) == 1 and "level 3" in problems[0], problems
    assert levels[2].cost(x_above) > levels[2].cost(x) + 1e-4
