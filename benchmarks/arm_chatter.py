"""Arms reaching out of reach: chatter of q̇ with each damping (a study, not a test; docs/hqp.md, "Damped levels").

    python -m benchmarks.arm_chatter [--ticks 3000] [--out benchmarks/results]

example-robot-data's Panda and UR5 (fixed base), each from a configuration away from its
singularities; the stack of an arm: a Frame task on the hand (position and orientation, gain
``--gain`` 1/s), the posture below, hard joint position and velocity limits; dt = 1 ms. The
hand's target is its start pose moved along a direction by a distance: 1 m (far out of reach),
and 5 mm and 5 cm beyond the reach along that direction (the reach found by a run damped by
λ = 0.1, which stops at it). Per damping of the Frame level:

* ``exact``: no damping (``set_default_damping()``: every level exact, as before the filter);
* ``default``: wbqp's default, the singular-value filter (``wbqp.stack.DEFAULT_DAMPING``);
* ``λ = 0.1``: a constant damping; ``Δ = 1.5``: a step limit of 1.5 rad/s.

Figures: the tick-to-tick RMS change of q̇ over the last 500 ticks, √(mean ‖q̇ₖ₊₁ − q̇ₖ‖²)
[rad/s] (its per-joint RMS is this over √nv), and the hand's final distance to the target [m].
A reachable target (5 cm from the start, gain 10 1/s) is also run with ``default`` and ``exact``:
the error at the end [m] and whether the commands are bitwise the same. Written, dated, to ``--out``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import wbqp  # noqa: E402
from wbqp.constraints import JointPositionLimits, JointVelocityLimits  # noqa: E402
from wbqp.tasks import Frame, Posture  # noqa: E402

from benchmarks._report import markdown_table, write_report  # noqa: E402

ERD = "package://example-robot-data/robots/"
ARMS = {  # URDF, hand frame, a configuration away from the arm's singularities
    "Panda": (ERD + "panda_description/urdf/panda.urdf", "panda_hand",
              [0, -0.785, 0, -2.356, 0, 1.571, 0.785, 0.02, 0.02]),
    "UR5": (ERD + "ur_description/urdf/ur5_robot.urdf", "tool0", [0, -1.57, 1.57, -1.57, -1.57, 0.0]),
}
DIRECTIONS = {"+x": [1.0, 0.0, 0.0], "+z": [0.0, 0.0, 1.0], "diagonal": [0.6, 0.6, 0.3]}
DAMPINGS = {"exact": "exact", "default": None, "λ = 0.1": {"damping": 0.1}, "Δ = 1.5": {"step_limit": 1.5}}
DT = 1e-3


def run(robot, hand, q0, offset, damping, ticks: int, gain: float):
    """Drive ``hand`` from ``q0`` to its start pose moved by ``offset`` [m, world] (``damping``: "exact",
    None for the default, or ``Stack.set_damping``'s arguments for level 1): (q̇ per tick (ticks, nv),
    final distance to the target [m], the controller's last report)."""
    task = Frame(robot, hand, gain=gain)
    stack = wbqp.Stack([task, Posture(robot)], [JointPositionLimits(robot), JointVelocityLimits(robot)])
    if damping == "exact":
        stack.set_default_damping()
    elif damping is not None:
        stack.set_damping(1, **damping)
    ctrl = wbqp.IKController(robot, stack, dt=DT)
    q = np.array(q0, dtype=float)
    target = robot.frame_placement(hand, q).copy()
    target.translation = target.translation + np.asarray(offset)
    task.set_target(target)
    qdots = np.empty((ticks, robot.nv))
    for k in range(ticks):
        qdots[k], q = ctrl.step(q)
    return qdots, float(np.linalg.norm(robot.frame_placement(hand, q).translation - target.translation)), ctrl.report()


def chatter(qdots, last: int = 500) -> float:
    """√(mean ‖q̇ₖ₊₁ − q̇ₖ‖²) over the last ``last`` ticks [rad/s]."""
    d = np.diff(qdots[-last - 1 :], axis=0)
    return float(np.sqrt(np.mean(np.sum(d**2, axis=1))))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ticks", type=int, default=3000)
    parser.add_argument("--gain", type=float, default=1.0)
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results")
    args = parser.parse_args()
    rows, reach_rows = [], []
    for name, (path, hand, q0) in ARMS.items():
        robot = wbqp.load_robot(path, floating=False)
        for label, direction in DIRECTIONS.items():
            d = np.asarray(direction) / np.linalg.norm(direction)
            _, short, _ = run(robot, hand, q0, 2.0 * d, {"damping": 0.1}, args.ticks, args.gain)
            reach = 2.0 - short  # how far the hand gets along d
            for beyond, offset in (("1 m", 1.0 * d), ("reach + 5 cm", (reach + 0.05) * d),
                                   ("reach + 5 mm", (reach + 0.005) * d)):
                cells = [name, label, beyond]
                for damping in DAMPINGS.values():
                    qdots, err, _ = run(robot, hand, q0, offset, damping, args.ticks, args.gain)
                    cells.append(f"{chatter(qdots):.2g} ({err:.3f})")
                rows.append(cells)
        offset = np.array([0.05, 0.02, -0.03])
        qd_default, err_default, _ = run(robot, hand, q0, offset, None, args.ticks, 10.0)
        qd_exact, err_exact, _ = run(robot, hand, q0, offset, "exact", args.ticks, 10.0)
        same = bool(np.array_equal(qd_default, qd_exact))
        reach_rows.append([name, f"{err_default:.2g}", f"{err_exact:.2g}", str(same)])
    lines = [f"# arm_chatter — `python -m benchmarks.arm_chatter --ticks {args.ticks} --gain {args.gain:g}`", "",
             "Tick-to-tick RMS change of q̇ over the last 500 ticks [rad/s] and, in brackets, the hand's final "
             f"distance to the target [m], after {args.ticks} ticks of 1 ms; Frame gain {args.gain:g} 1/s.", "",
             *markdown_table(["arm", "direction", "target", *DAMPINGS], rows, "lll" + "r" * len(DAMPINGS)), "",
             "A reachable target (5 cm from the start, gain 10 1/s): error at the end [m] with the default and "
             "exact, and whether every command was bitwise the same.", "",
             *markdown_table(["arm", "default", "exact", "same commands"], reach_rows)]
    write_report(lines, args.out, "arm_chatter")


if __name__ == "__main__":
    main()
