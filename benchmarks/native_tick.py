"""The compiled tick against placo, interleaved in one process: issue #10's acceptance figures.

    python -m benchmarks.native_tick [--ticks 3000] [--warmup 300] [--out benchmarks/results]

Runners, each on its own CENTAURO model, ticked round-robin in a new random order every tick
(:func:`benchmarks._ticks.round_robin`), only each runner's own tick timed:

* **placo**: placo's ``KinematicsSolver`` on the reference tick (contacts hard,
  :class:`benchmarks.peers.PlacoTick`); every ratio below is against its median;
* **reference**: ``tasks/bench_reference.yaml``, the pelvis height on its 0.5 Hz sine
  (``set_target`` + ``IKController.step``);
* **conflict**: ``tasks/bench_reference_conflict.yaml`` (the hands out of reach);
* **README example**: ``tasks/centauro_balance.yaml`` with the CoM on the 12 cm circle of
  period 10 s (its trajectory sampled by the controller);
* **joints on limits**: the reference stack with the pelvis target 0.24 m below home, lowered
  until the knees saturate: the knees and hip pitches sit on their position limits, level 1
  misses its height by 5 mm, and every solve takes the active set (the QP path);
* **pelvis 0.25 m down** (no bar): 1 cm further, level 1 far out of reach and undamped, q̇
  alternates between two joints' velocity limits tick to tick and no working set carries
  over: the slow case of the active set, shown as it is;
* **wheeled, driving**: ``tasks/centauro_wheeled.yaml`` with the pelvis driven forward at
  0.3 m/s while turning at 0.2 rad/s (the wheels roll and steer).

Median and p99 of each [µs], their ratios to placo's median, and for the wbqp runners the
share of ticks on the active set and the ticks with a failed level. Written, dated, to ``--out``.
"""

from __future__ import annotations

import argparse
import datetime
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

import wbqp

from ._report import write_report
from ._ticks import DT, PelvisSine, WbqpTick, reference_stack
from .peers import PlacoTick
from .suite import _single_threaded

ROOT = Path(__file__).resolve().parents[1]
FAILED = ("failed", "not solved")


def _com_circle(robot, stack):
    """The README example's CoM target: the 12 cm circle of period 10 s, centred so that it starts at the CoM."""
    R, w = 0.12, 2 * np.pi / 10.0
    centre = robot.com(robot.home()) - [R, 0.0, 0.0]
    stack.task("com").set_trajectory(lambda t: (centre + R * np.array([np.cos(w * t), np.sin(w * t), 0.0]),
                                                R * w * np.array([-np.sin(w * t), np.cos(w * t), 0.0])))


def _driving(robot):
    """The pelvis target of a drive forward at 0.3 m/s while turning at 0.2 rad/s (speed ramped up over 0.5 s)."""
    start = robot.frame_placement("pelvis", robot.home())
    v, w = 0.3, 0.2

    def drive(stack, t):
        ramp = min(1.0, t / 0.5)
        yaw = w * ramp * t / 2 if t < 0.5 else w * (t - 0.25)
        dist = v * ramp * t / 2 if t < 0.5 else v * (t - 0.25)
        target = start.copy()
        target.rotation = start.rotation @ pin.utils.rpyToMatrix(0.0, 0.0, yaw)
        target.translation = start.translation + dist * np.array([np.cos(yaw / 2), np.sin(yaw / 2), 0.0])
        stack.task("pelvis").set_target(target, np.array([v * ramp * np.cos(yaw), v * ramp * np.sin(yaw), 0.0,
                                                          0.0, 0.0, w * ramp]))
    return drive


def _lowered(robot, drop: float):
    target = robot.frame_placement("pelvis", robot.home())
    target.translation[2] -= drop

    def drive(stack, t):
        stack.task("pelvis").set_target(target)
    return drive


def runners() -> dict:
    """Every runner of the module docstring, each on its own robot model."""
    out = {"placo": PlacoTick(wbqp.load_robot("centauro"), False)}
    r = wbqp.load_robot("centauro")
    out["reference"] = WbqpTick("reference", r, reference_stack(r, False), "default", PelvisSine(r))
    r = wbqp.load_robot("centauro")
    out["conflict"] = WbqpTick("conflict", r, reference_stack(r, True), "default", PelvisSine(r))
    r = wbqp.load_robot("centauro")
    balance = wbqp.load_stack("centauro_balance", r)
    _com_circle(r, balance)
    out["README example"] = WbqpTick("README example", r, balance, "default")
    r = wbqp.load_robot("centauro")
    out["joints on limits"] = WbqpTick("joints on limits", r, reference_stack(r, False), "default", _lowered(r, 0.24))
    r = wbqp.load_robot("centauro")
    out["pelvis 0.25 m down"] = WbqpTick("pelvis 0.25 m down", r, reference_stack(r, False), "default",
                                         _lowered(r, 0.25))
    r = wbqp.load_robot("centauro")
    out["wheeled, driving"] = WbqpTick("wheeled, driving", r, wbqp.load_stack("centauro_wheeled", r), "default",
                                       _driving(r))
    return out


def run(ticks: int, warmup: int, seed: int = 0) -> dict:
    """{name: {median, p99 [µs], qp (share), failed (ticks)}}, interleaved (random order every tick)."""
    rs = runners()
    names = list(rs)
    times = {n: [] for n in names}
    qp = {n: 0 for n in names}
    failed = {n: 0 for n in names}
    rng = np.random.default_rng(seed)
    for k in range(warmup + ticks):
        t = k * DT
        for name in rng.permutation(names):
            runner = rs[name]
            t0 = time.perf_counter()
            runner.step(t)
            dt = time.perf_counter() - t0
            if k < warmup:
                continue
            times[name].append(dt)
            if isinstance(runner, WbqpTick):
                path, bad = runner.tick_info()
                qp[name] += path == "active-set"
                failed[name] += bad
    out = {}
    for n in names:
        t = np.asarray(times[n]) * 1e6
        out[n] = {"median": float(np.median(t)), "p99": float(np.percentile(t, 99)), "qp": qp[n] / ticks,
                  "failed": failed[n]}
    return out


# the bars of issue #10, as a ratio to placo's reference tick median
BARS = {"reference": 1.0, "conflict": 1.2, "README example": 1.0, "joints on limits": 2.0, "wheeled, driving": 1.5}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ticks", type=int, default=3000)
    parser.add_argument("--warmup", type=int, default=300)
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results")
    args = parser.parse_args()
    with _single_threaded({}):
        res = run(args.ticks, args.warmup)
    base = res["placo"]["median"]
    date = datetime.date.today().isoformat()
    lines = [f"# native_tick — {date}", "",
             f"`python -m benchmarks.native_tick --ticks {args.ticks} --warmup {args.warmup}`: every runner on its own "
             "CENTAURO model, interleaved in one process in a new random order every tick, one BLAS thread; only each "
             "runner's own tick timed (wbqp: its targets' set_target and IKController.step). Ratios are to placo's "
             "median reference tick (KinematicsSolver, contacts hard). Bars: issue #10.", "",
             "| runner | median µs | p99 µs | p99 / median | median / placo | bar | active set | failed ticks |",
             "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for name, r in res.items():
        bar = "" if name not in BARS else f"≤ {BARS[name]:g}"
        qp, failed = ("", "") if name == "placo" else (f"{r['qp']:.0%}", str(r["failed"]))
        lines.append(f"| {name} | {r['median']:.0f} | {r['p99']:.0f} | {r['p99'] / r['median']:.2f} | "
                     f"{r['median'] / base:.2f} | {bar} | {qp} | {failed} |")
    write_report(lines, args.out, "native_tick")


if __name__ == "__main__":
    main()
