"""Per-tick cost of the RobotModel queries a controller makes (a benchmark, not a test).

    python benchmarks/robot_model.py [--ticks 5000]

Prints the median and p99 wall time per tick, in µs, of: one kinematics pass; the pass
plus the four wheel contact Jacobians (vertical and tilted normal); the pass plus the
CoM Jacobian. Each tick uses a new random configuration (cycled from 200), so the cache
never short-cuts the pass. Quote medians and ratios: these machines are noisy.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import wbqp


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ticks", type=int, default=5000)
    args = parser.parse_args()
    robot = wbqp.load_robot("centauro")
    rng = np.random.default_rng(0)
    qs = [robot.random_configuration(rng) for _ in range(200)]
    wheels = robot.wheel_frames
    cases = {
        "update": robot.update,
        "update + 4 contact Jacobians": lambda q: [robot.contact_jacobian(q, w) for w in wheels],
        "update + 4 contact Jacobians, tilted n": lambda q: [robot.contact_jacobian(q, w, (0.1, 0.0, 1.0)) for w in wheels],
        "update + CoM Jacobian": robot.com_jacobian,
    }
    times = {name: [] for name in cases}
    for i in range(args.ticks):  # cases interleaved, tick by tick
        q = qs[i % len(qs)]
        for name, fun in cases.items():
            robot.update(qs[(i + 1) % len(qs)])  # leave the cache on another configuration
            t0 = time.perf_counter()
            fun(q)
            times[name].append(time.perf_counter() - t0)
    base = np.median(times["update"])
    print(f"{'query':<42} {'median µs':>10} {'p99 µs':>8} {'× update':>9}")
    for name, t in times.items():
        t = np.asarray(t)
        print(f"{name:<42} {np.median(t) * 1e6:10.1f} {np.percentile(t, 99) * 1e6:8.1f} {np.median(t) / base:9.2f}")


if __name__ == "__main__":
    main()
