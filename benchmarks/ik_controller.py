"""IKController ticks on CENTAURO, per backend (a benchmark, not a test).

    python benchmarks/ik_controller.py [--ticks 3000] [--out benchmarks/results]

The scenario is the balance stack (``tasks/centauro_balance.yaml``: contacts / CoM +
pelvis orientation / posture, joint position and velocity limits hard), with the CoM on a
12 cm-radius circle of period 10 s, integrated kinematically at 1 kHz. It runs twice:

* *free*: the circle alone (no limit is active: the least-squares fast path answers);
* *limited*: the pelvis-height stack (``tasks/centauro_pelvis.yaml``) driven to 0.40 m,
  where the hip pitches sit on their limits (the QP path).

Every backend runs the same ticks, in one process, one tick at a time in a shuffled
order, so that machine drift hits them alike. Per backend: median and p99 of the whole
tick (``IKController.step``) and of the solve alone (not for the compiled tick of the default
backend, where it is part of one call), in µs, the ratio of the median tick
to the ``pinv`` baseline (the report's pseudo-inverse formulation), and the worst
joint-limit violation and contact drift over the run, and the ticks on which the backend
failed (the controller then holds the configuration, or keeps the levels solved). The table is printed and written,
dated, to ``--out``.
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
from wbqp.constraints import JointPositionLimits  # noqa: E402

BACKENDS = ["default", "nullspace", "daqp", "cascade-proxqp", "weighted", "pinv"]


class Run:
    """One backend's controller on one scenario, advanced one tick at a time."""

    def __init__(self, robot, case: str, backend: str):
        self.robot = robot
        self.stack = wbqp.load_stack("centauro_balance" if case == "free" else "centauro_pelvis", robot)
        self.ctrl = wbqp.IKController(robot, self.stack, backend=backend)
        self.q = robot.home()
        self.p0 = robot.contact_points(self.q)
        self.limits = JointPositionLimits(robot)
        if case == "free":
            com0 = robot.com(self.q)
            centre, R, w = com0 - [0.12, 0.0, 0.0], 0.12, 2 * np.pi / 10.0
            self.stack.task("com").set_trajectory(lambda t: (centre + R * np.array([np.cos(w * t), np.sin(w * t), 0.0]),
                                                             R * w * np.array([-np.sin(w * t), np.cos(w * t), 0.0])))
        else:
            target = robot.frame_placement("pelvis", self.q)
            target.translation[2] = 0.40
            self.stack.task("pelvis").set_target(target)
        self.tick, self.solve, self.viol, self.drift, self.failed = [], [], 0.0, 0.0, 0

    def step(self) -> None:
        t0 = time.perf_counter()
        _, self.q = self.ctrl.step(self.q)
        self.tick.append(time.perf_counter() - t0)
        report = self.ctrl.report()
        self.solve.append(report.timings.get("solve", np.nan))  # the compiled tick has no separate solve
        self.failed += any(s in ("failed", "not solved") for s in report.status.values())
        qj = self.q[self.limits._q]
        self.viol = max(self.viol, float(np.max(self.limits.q_min - qj)), float(np.max(qj - self.limits.q_max)))
        self.drift = max(self.drift, float(np.abs(self.robot.contact_points(self.q) - self.p0).max()))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ticks", type=int, default=3000)
    parser.add_argument("--backends", nargs="*", default=BACKENDS)
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    import logging

    logging.getLogger("wbqp").setLevel(logging.ERROR)  # the pinv/weighted runs warn about their limits
    rng = np.random.default_rng(args.seed)
    lines = [f"# IKController on CENTAURO, {datetime.date.today()}", "",
             f"`python benchmarks/ik_controller.py --ticks {args.ticks}`; times in µs, median / p99 over the ticks.", ""]
    for case in ("free", "limited"):
        # one RobotModel per backend: the runs must not share the kinematics cache
        runs = {b: Run(wbqp.load_robot("centauro"), case, b) for b in args.backends}
        for _ in range(args.ticks):
            for b in rng.permutation(args.backends):
                runs[b].step()
        base = np.median(runs["pinv"].tick) if "pinv" in runs else np.nan
        lines += [f"## {case}", "", "| backend | tick median | tick p99 | solve median | solve p99 | tick / pinv | failed ticks | max limit violation (rad) | max contact drift (m) |",
                  "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
        for b, r in runs.items():
            tick, solve = np.array(r.tick) * 1e6, np.array(r.solve) * 1e6
            cells = ("– (one compiled call)", "–") if np.isnan(solve).all() else (
                f"{np.median(solve):.0f}", f"{np.percentile(solve, 99):.0f}")
            lines.append(f"| {b} | {np.median(tick):.0f} | {np.percentile(tick, 99):.0f} | {cells[0]} | {cells[1]} | "
                         f"{np.median(tick) / (base * 1e6):.2f} | {r.failed} | {max(r.viol, 0.0):.2e} | {r.drift:.2e} |")
        lines.append("")
    write_report(lines, args.out, "ik_controller")


if __name__ == "__main__":
    main()
