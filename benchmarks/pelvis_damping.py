"""The pelvis level's damping on the IK alone (a study, not a test; docs/hqp.md, "Damped levels").

    python benchmarks/pelvis_damping.py [--dampings 0 1e-3 3e-3 1e-2] [--steps 0.50 0.45 0.40] [--hold 4]

``tasks/centauro_pelvis.yaml`` at the pelvis-height scenario's gain (2 1/s), integrated from
home with no simulation (q ← the controller's q_next): per pelvis damping λ (0: the exact
level) and per height step held ``--hold`` s, the pelvis height (m) and tilt (degrees) at the
end of the step, and the largest ‖q̇‖ (rad/s) of its last second. Near 0.47 m the exact level
drives a near-singular leg at its velocity limits and stalls; the stack file's λ = 1e-3 does
not. Printed, not written.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import wbqp  # noqa: E402


def run(robot, damping: float, steps: list[float], hold: float) -> list[tuple[float, float, float]]:
    """(height m, tilt deg, max ‖q̇‖ rad/s over the last second) at the end of each step."""
    stack = wbqp.load_stack("centauro_pelvis", robot)
    stack.task("pelvis").gain = 2.0  # 1/s, the scenario's
    stack.set_damping(2, damping)
    ctrl = wbqp.IKController(robot, stack)
    pelvis = stack.task("pelvis")
    q, out = robot.home(), []
    ticks, last = round(hold / ctrl.dt), round(1.0 / ctrl.dt)
    for z in steps:
        target = robot.frame_placement("pelvis", robot.home())
        target.translation[2] = z
        pelvis.set_target(target)
        speeds = []
        for _ in range(ticks):
            qdot, q = ctrl.step(q)
            speeds.append(float(np.linalg.norm(qdot)))
        R = robot.frame_placement("pelvis", q).rotation
        out.append((float(q[2]), float(np.degrees(np.arccos(np.clip(R[2, 2], -1.0, 1.0)))), max(speeds[-last:])))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dampings", type=float, nargs="*", default=[0.0, 1e-3, 3e-3, 1e-2])
    parser.add_argument("--steps", type=float, nargs="*", default=[0.50, 0.45, 0.40])
    parser.add_argument("--hold", type=float, default=4.0)
    args = parser.parse_args()
    robot = wbqp.load_robot("centauro")
    print("| pelvis λ | " + " | ".join(f"{z:.2f} m: height, tilt, max ‖q̇‖" for z in args.steps) + " |")
    print("| ---: |" + " --- |" * len(args.steps))
    for lam in args.dampings:
        cells = [f"{h:.4f} m, {t:.2f}°, {v:.3g} rad/s" for h, t, v in run(robot, lam, args.steps, args.hold)]
        print(f"| {lam:g} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
