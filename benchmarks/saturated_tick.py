"""The reference tick with its velocity limits binding: ticks bounded, every tick solved, repeatable.

    python -m benchmarks.saturated_tick [--ticks 2000] [--backend default] [--out benchmarks/results]

``tasks/bench_reference.yaml`` with the pelvis target 0.25 m below home and the pelvis gain
raised to 50 and 200 1/s, so that the joint velocity limits bind and the hierarchy needs its
active set (issue #9's saturated case). Per gain: median, p99 and worst tick (set_target +
IKController.step, µs), worst / median, the ticks whose levels failed (q̇ held), the share
of ticks per solve path, and whether a second controller built from the same stack file and
fed the same configurations gives bitwise the same q̇ on every tick (run interleaved). The
conflict variant (hands out of reach) is checked for the same repeatability. Written, dated,
to ``--out``.
"""

from __future__ import annotations

import argparse
import datetime
import time
from collections import Counter
from pathlib import Path

import numpy as np

import wbqp

ROOT = Path(__file__).resolve().parents[1]
FAILED = ("failed", "not solved")


def _controller(robot, stack_file: str, backend: str, gain: float | None, drop: float):
    stack = wbqp.load_stack(stack_file, robot)
    pelvis = stack.task("pelvis")
    if gain is not None:
        pelvis.gain = gain
    target = robot.frame_placement("pelvis", robot.home())
    target.translation[2] -= drop
    pelvis.set_target(target)
    return wbqp.IKController(robot, stack, backend=backend), pelvis, target


def run(robot, stack_file: str, backend: str, gain: float | None, drop: float, ticks: int) -> dict:
    """Two controllers alike, interleaved: times of the first, bitwise comparison of both."""
    a, pa, target = _controller(robot, stack_file, backend, gain, drop)
    b, pb, _ = _controller(robot, stack_file, backend, gain, drop)
    q = robot.home()
    times, paths, failed, equal = [], Counter(), 0, True
    for _ in range(ticks):
        t0 = time.perf_counter()
        pa.set_target(target)
        qa, q_next = a.step(q)
        times.append(time.perf_counter() - t0)
        pb.set_target(target)
        qb, _ = b.step(q)
        equal &= bool(np.array_equal(qa, qb))
        report = a.report()
        failed += any(s in FAILED for s in report.status.values())
        paths[report.info.get("path")] += 1
        q = q_next
    t = np.asarray(times) * 1e6
    return {"median": float(np.median(t)), "p99": float(np.percentile(t, 99)), "worst": float(t.max()),
            "failed": failed, "paths": {k: v / ticks for k, v in paths.items()}, "bitwise": equal,
            "pelvis_z_error": float(abs(robot.frame_position("pelvis", q)[2] - target.translation[2]))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ticks", type=int, default=2000)
    parser.add_argument("--backend", default="default")
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results")
    args = parser.parse_args()
    try:
        from threadpoolctl import threadpool_limits
        limits = threadpool_limits(1)
    except ImportError:  # pragma: no cover
        limits = None
    robot = wbqp.load_robot("centauro")
    rows = []
    for label, stack_file, gain, drop in (("saturated, gain 50", "bench_reference", 50.0, 0.25),
                                          ("saturated, gain 200", "bench_reference", 200.0, 0.25),
                                          ("conflict", "bench_reference_conflict", None, 0.0)):
        r = run(robot, stack_file, args.backend, gain, drop, args.ticks)
        rows.append((label, r))
        print(label, r, flush=True)
    if limits is not None:
        limits.unregister()
    date = datetime.date.today().isoformat()
    lines = [f"# saturated_tick — {date}", "",
             f"`python -m benchmarks.saturated_tick --ticks {args.ticks} --backend {args.backend}`: "
             "tasks/bench_reference.yaml with the pelvis 0.25 m below home at the gain shown, and the conflict "
             "variant; times of set_target + IKController.step in µs, one BLAS thread; `bitwise`: a second "
             "controller built alike and fed the same q gave the same q̇ on every tick.", "",
             "| case | median µs | p99 µs | worst µs | worst / median | failed ticks | paths | bitwise | pelvis z error m |",
             "| --- | ---: | ---: | ---: | ---: | ---: | --- | --- | ---: |"]
    for label, r in rows:
        paths = ", ".join(f"{k} {v:.0%}" for k, v in sorted(r["paths"].items(), key=str))
        lines.append(f"| {label} | {r['median']:.0f} | {r['p99']:.0f} | {r['worst']:.0f} | "
                     f"{r['worst'] / r['median']:.1f} | {r['failed']} | {paths} | {r['bitwise']} | {r['pelvis_z_error']:.2e} |")
    text = "\n".join(lines)
    print(text)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / f"saturated_tick_{date}.md").write_text(text + "\n")


if __name__ == "__main__":
    main()
