"""Gravity compensation per call on CENTAURO with 4 wheel contacts (a benchmark, not a test).

    python benchmarks/gravity.py [--calls 2000] [--out benchmarks/results]

Configurations near home (joint offsets of 0.05 rad, so every call runs the kinematics
pass). Per method: median and p99 time per call in µs (``wbqp.control.gravity_compensation``,
kinematics, g(q) and the contact Jacobians included), and the ratio to the baseline in the
same run: ``RobotModel.update`` + ``RobotModel.gravity`` alone (one kinematics pass and
pinocchio's RNEA for g, the floor any gravity compensation pays). The methods are
interleaved call by call. The table is printed and written, dated, to ``--out``.
"""

from __future__ import annotations

import argparse
import datetime
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import wbqp  # noqa: E402
from benchmarks._report import write_report  # noqa: E402
from wbqp.control import gravity_compensation  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--calls", type=int, default=2000)
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results")
    args = parser.parse_args()
    robot = wbqp.load_robot("centauro")
    rng = np.random.default_rng(0)
    home = robot.home()
    configs = [robot.integrate(home, np.r_[np.zeros(6), rng.normal(scale=0.05, size=robot.nv - 6)])
               for _ in range(args.calls)]
    cases = {
        "baseline: update + g(q)": lambda q: (robot.update(q), robot.gravity(q)),
        "qr (eq. 9-12)": lambda q: gravity_compensation(robot, q, robot.wheel_frames),
        "force-distribution (QP)": lambda q: gravity_compensation(robot, q, robot.wheel_frames, method="force-distribution"),
    }
    times = {k: [] for k in cases}
    for i, q in enumerate(configs):
        for name in np.random.default_rng(i).permutation(list(cases)):
            robot.update(configs[i - 1])  # the cache must not hold q
            t0 = time.perf_counter()
            cases[name](q)
            times[name].append(time.perf_counter() - t0)
    base = np.median(times["baseline: update + g(q)"])
    lines = [f"# gravity compensation on CENTAURO, 4 wheel contacts, {datetime.date.today()}", "",
             f"`python benchmarks/gravity.py --calls {args.calls}`; µs per call.", "",
             "| method | median | p99 | × baseline |", "| --- | ---: | ---: | ---: |"]
    for name, t in times.items():
        t = np.array(t) * 1e6
        lines.append(f"| {name} | {np.median(t):.0f} | {np.percentile(t, 99):.0f} | {np.median(t) / (base * 1e6):.1f} |")
    write_report(lines, args.out, "gravity")


if __name__ == "__main__":
    main()
