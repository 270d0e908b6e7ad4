"""hqp backends on random hierarchies of the reference-tick size (a benchmark, not a test).

    python benchmarks/hqp_random.py [--instances 200] [--out benchmarks/results]

n = 45 variables; 4 equality levels of 12, 6, 12 and 39 rows (the sizes of the CENTAURO
reference tick: contacts, pelvis + CoM, arms, posture); hard bounds on every x.
Three cases: *loose* (bounds ±10 around targets of order 1: no bound active), *bounded*
(±0.5: some active) and *saturated* (±0.05: many active). Every backend solves every instance; the
backends are interleaved instance by instance in one run so that machine drift hits
them alike. Per backend and case: median and p99 solve time (µs), the worst optimality
gap against the reference (max over levels of |f_k − f_k*| / max(1, f_k*), reference:
the independent slack cascade of ``tests/hqp_problems.py``) and the worst hard-row
violation. ``bare DAQP`` is one ``daqp.solve`` hierarchical call on data stacked
beforehand (no equalisation, its own metric): the floor any wrapper is measured against.
It is shuffled with the backends, whose order is drawn anew for every instance, so that
each of them, the bare call included, runs in every position and after every other.
(Until 2026-12-17 the bare call always ran first, right after the reference.)
The table is printed and written, dated, to ``--out``.

``--pair`` measures only the default backend against the bare DAQP call on the bounded case,
the two alternating in a random order on each instance: the median of each one's best of 5
calls (warm caches) and of single calls (each right after the other's), three repeats. It is
printed and written, dated, to ``--out`` (``hqp_pair_<date>.md``). This is the protocol of issue
#9's speed bar: the default backend and one bare DAQP call, on the same data, in the same run.
"""

from __future__ import annotations

import argparse
import datetime
import sys
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.hqp_problems import reference  # noqa: E402
from wbqp import hqp  # noqa: E402

SIZES = (12, 6, 12, 39)
N = 45
BACKENDS = ["default", "native", "nullspace", "daqp", "nullspace-proxqp", "cascade-proxqp", "cascade-daqp", "cascade-quadprog", "weighted"]


def instance(rng, case: str):
    levels = [hqp.Level(A=rng.normal(size=(m, N)), b=rng.normal(size=m), name=f"L{k + 1}") for k, m in enumerate(SIZES)]
    bound = {"loose": 10.0, "bounded": 0.5, "saturated": 0.05}[case]
    hard = hqp.Level(C=np.eye(N), lower=-bound * np.ones(N), upper=bound * np.ones(N), name="bounds")
    return levels, hard


def bare_daqp(levels, hard):
    """The data of one DAQP hierarchical call, stacked; returns a zero-argument callable."""
    import daqp

    A = np.vstack([hard.C] + [lvl.A for lvl in levels])
    bu = np.concatenate([hard.upper] + [lvl.b for lvl in levels])
    bl = np.concatenate([hard.lower] + [lvl.b for lvl in levels])
    sense = np.concatenate([np.zeros(N, np.int32)] + [np.full(lvl.m_eq, 5, np.int32) for lvl in levels])
    bp = np.cumsum([N] + [lvl.m_eq for lvl in levels]).astype(np.int32)
    return lambda: daqp.solve(None, None, A, bu, bl, sense, break_points=bp)


def _core_name() -> str:
    return hqp.Solver("native").backend.module.__name__


def pair(instances: int, out: Path) -> None:
    """The default backend against the bare DAQP call alone, alternating (see the module docstring)."""
    lines = [f"# hqp_random --pair — {datetime.date.today().isoformat()}", "",
             f"`python benchmarks/hqp_random.py --pair --instances {instances}` (core {_core_name()}): the bounded "
             "case, `default` and the bare DAQP call alternating in a random order on each instance; median µs "
             "per solve over the instances, three repeats.", "",
             "| repeat | calls | default µs | bare DAQP µs | ratio |", "| ---: | --- | ---: | ---: | ---: |"]
    rng = np.random.default_rng(2019)
    cases = [instance(rng, "bounded") for _ in range(instances)]
    calls = [bare_daqp(levels, hard) for levels, hard in cases]
    solver, order = hqp.Solver(), np.random.default_rng(1)
    for repeat in range(3):
        for label, reps in (("best of 5", 5), ("single calls", 1)):
            best = {"bare DAQP": [], "default": []}
            for (levels, hard), call in zip(cases, calls):
                t = {"bare DAQP": np.inf, "default": np.inf}
                for _ in range(reps):
                    for name in (("bare DAQP", "default") if order.random() < 0.5 else ("default", "bare DAQP")):
                        t0 = time.perf_counter()
                        if name == "bare DAQP":
                            call()
                        else:
                            solver.solve(levels, hard)
                        t[name] = min(t[name], time.perf_counter() - t0)
                for name in best:
                    best[name].append(t[name])
            d, n = (np.median(best[k]) * 1e6 for k in ("bare DAQP", "default"))
            print(f"bounded, {label:12s}: default {n:6.1f} µs, bare DAQP {d:6.1f} µs, ratio {n / d:.2f}")
            lines.append(f"| {repeat + 1} | {label} | {n:.1f} | {d:.1f} | {n / d:.2f} |")
    out.mkdir(parents=True, exist_ok=True)
    (out / f"hqp_pair_{datetime.date.today().isoformat()}.md").write_text("\n".join(lines) + "\n")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--instances", type=int, default=200)
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results")
    parser.add_argument("--pair", action="store_true", help="the default backend against bare DAQP alone (printed)")
    args = parser.parse_args()
    warnings.simplefilter("ignore")
    if args.pair:
        return pair(args.instances, args.out)
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover
        def tqdm(x, **_):
            return x

    solvers = {}
    for name in BACKENDS:
        if name == "nullspace-proxqp":
            solvers[name] = hqp.Solver("nullspace", qp="proxqp")
        else:
            solvers[name] = hqp.Solver(name)
    rows = []
    for case in ("loose", "bounded", "saturated"):
        rng = np.random.default_rng({"loose": 2017, "bounded": 2019, "saturated": 2018}[case])
        rng_order = np.random.default_rng(0)
        times = {name: [] for name in [*BACKENDS, "bare DAQP"]}
        gaps = {name: 0.0 for name in BACKENDS}
        hard_v = {name: 0.0 for name in BACKENDS}
        fails = {name: 0 for name in BACKENDS}
        active = []
        for _ in tqdm(range(args.instances), desc=f"{case:9s}", unit="inst"):
            levels, hard = instance(rng, case)
            x_ref = reference(levels, hard, N)
            f_ref = np.array([lvl.cost(x_ref) for lvl in levels])
            active.append(int(np.sum(np.abs(np.abs(x_ref) - hard.upper) < 1e-7)))
            call = bare_daqp(levels, hard)
            order = [("bare DAQP", None), *solvers.items()]
            rng_order.shuffle(order)  # a new order every instance: nothing always runs first
            for name, solver in order:
                if solver is None:
                    t0 = time.perf_counter()
                    call()
                    times[name].append(time.perf_counter() - t0)
                    continue
                t0 = time.perf_counter()
                try:
                    sol = solver.solve(levels, hard)
                except hqp.NoSolutionFound:
                    fails[name] += 1
                    continue
                times[name].append(time.perf_counter() - t0)
                gap = np.max(np.abs(sol.costs - f_ref) / np.maximum(1.0, f_ref))
                gaps[name] = max(gaps[name], float(gap))
                hard_v[name] = max(hard_v[name], sol.hard_violation)
        base = np.median(times["bare DAQP"])
        for name in [*BACKENDS, "bare DAQP"]:
            t = np.asarray(times[name]) * 1e6
            rows.append((case, name, np.median(t), np.percentile(t, 99), np.median(t) / (base * 1e6),
                         gaps.get(name), hard_v.get(name), fails.get(name, 0), float(np.mean(active))))
    date = datetime.date.today().isoformat()
    lines = [
        f"# hqp_random — {date}",
        "",
        f"`python benchmarks/hqp_random.py --instances {args.instances}` (core {_core_name()}); n = {N}, levels {SIZES} (equality), "
        "hard bounds on x. Times per solve in µs; ratio = median / median of the bare DAQP call in the same run "
        "(shuffled with the backends, a new order per instance); "
        "gap = worst max_k |f_k − f_k*| / max(1, f_k*) against the reference; hard = worst hard-row violation.",
        "",
        "| case | backend | median µs | p99 µs | × bare DAQP | worst gap | worst hard | failures | mean active bounds |",
        "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for case, name, med, p99, ratio, gap, hv, nf, act in rows:
        g = "—" if gap is None else f"{gap:.1e}"
        h = "—" if hv is None else f"{hv:.1e}"
        lines.append(f"| {case} | {name} | {med:.0f} | {p99:.0f} | {ratio:.2f} | {g} | {h} | {nf} | {act:.1f} |")
    lines.append("")
    lines.append("The bare DAQP call minimises DAQP's own, row-normalised metric; its gap is not shown.")
    text = "\n".join(lines)
    print(text)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / f"hqp_random_{date}.md").write_text(text + "\n")


if __name__ == "__main__":
    main()
