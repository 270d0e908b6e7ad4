"""Capture the hierarchies of saturated controller runs, every level exact, for certification (issue 31).

    python -m benchmarks.hqp_capture [--case NAME | --all] [--ticks N] [--every K] [--out DIR]
    python -m benchmarks.hqp_capture --list

Each case is a controller's loop written out, on its own robot model: every level exact
(``Stack.set_damping(k, 0.0)`` on each level: no constant damping, no step limit, no
singular-value filter), then per tick the case's targets (``drive``), ``IKController.step``
(``robot.update(q)``, the stack's rows, one persistent default solver warm-started tick after
tick) and q ← q ⊕ q̇·dt. ``IKController.record`` writes the ticks (wbqp.hqp.record's layout;
the wheeled case runs the loop written out instead, :class:`Case`).

By default a case runs to the end of its *window* and records every tick of it: the short
stretch around its hard ticks that ``tests/test_hqp_sequences.py`` certifies (the files of
``tests/data/hqp_sequences/``, the default ``--out``). With ``--ticks N``
it instead records every ``K``-th tick (``--every``, default 10) of the first N ticks, to look
for hard ticks: ``python -m benchmarks.hqp_certify --sequence FILE`` certifies either.

Cases (``--list`` prints them with their windows):

* ``s1_saturated``: ``tasks/bench_reference.yaml``, pelvis gain 50 1/s, its target 0.25 m below
  home (``benchmarks/saturated_tick``'s case);
* ``s2_joints_on_limits``: the same at the file's gain (10 1/s), the target 0.24 m below home
  (``benchmarks/native_tick``'s "joints on limits": knees and hip pitches on their limits);
* ``s3_hands_out_of_reach``: the same stack, the pelvis held at home, the hands' targets 1.2 m
  forward, 1 m outwards (left +y, right −y) and 0.4 m up of their home positions;
* ``conflict``: ``tasks/bench_reference_conflict.yaml`` as it is (both hands 0.40 m forward,
  out of reach; ``saturated_tick``'s and ``native_tick``'s conflict variant), the pelvis at home;
* ``separate_hands``: ``tasks/centauro_reach.yaml`` with the right hand moved to a level of its
  own below the left's, the left target 1.5 m forward of where the hand starts (issue 31's
  chatter case), the right one held;
* ``wheeled_steering``: ``tasks/centauro_wheeled.yaml``, the steering task's gain raised to
  200 1/s and its rate limit to 50 rad/s, and the pelvis asked to crab sideways at 0.3 m/s
  from standstill: the ankle yaws turn a quarter turn on their 20 rad/s velocity limits;
* ``talos_limits``: ``tasks/talos_balance.yaml``, the CoM target 0.35 m below home: the hip
  pitches, the ankle pitches, the torso pitch and the shoulders reach their position limits;
* ``solo12_limits``: ``tasks/solo12_balance.yaml`` with every joint's speed limit at
  :data:`SOLO12_SPEED` (2 rad/s; the URDF's 1000 rad/s never binds), the base target 0.12 m below
  home and pitched 0.5 rad: the legs run on their speed limits.

The windows of S1, S2, S3 and the conflict variant were chosen on the solver of 999a9c9, where
solving them again (warm from the window's first tick, and cold) leaves levels above their certified
optimum (docs/hqp.md, "Captured sequences"); the other four cases showed no such tick in 600 on it.
A run depends on the solver that drives it: captured with another solver, a case gives other
hierarchies.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

import wbqp
from wbqp import hqp
from wbqp.hqp import record

ROOT = Path(__file__).resolve().parents[1]
#: Where the test windows live (tests/test_hqp_sequences.py).
DATA = ROOT / "tests" / "data" / "hqp_sequences"
#: [rad/s] the joint speed limit of the Solo12 case (a test device, not a Solo12 figure: its URDF gives 1000).
SOLO12_SPEED = 2.0

Drive = Callable[[wbqp.Stack, float], None]


def exact(stack: wbqp.Stack) -> wbqp.Stack:
    """Every level of ``stack`` exact: ``set_damping(k, 0.0)`` on each (no damping, step limit or filter)."""
    for k in range(1, len(stack.levels) + 1):
        stack.set_damping(k, 0.0)
    return stack


def _pelvis_lowered(robot, stack, drop: float, gain: float | None) -> Drive:
    """The pelvis target ``drop`` [m] below home (gain [1/s] if given), set every tick (as saturated_tick)."""
    pelvis = stack.task("pelvis")
    if gain is not None:
        pelvis.gain = gain
    target = robot.frame_placement("pelvis", robot.home())
    target.translation[2] -= drop

    def drive(stack, t):
        pelvis.set_target(target)
    return drive


def s1(robot):
    stack = exact(wbqp.load_stack("bench_reference", robot))
    return stack, _pelvis_lowered(robot, stack, 0.25, 50.0)


def s2(robot):
    stack = exact(wbqp.load_stack("bench_reference", robot))
    return stack, _pelvis_lowered(robot, stack, 0.24, None)


def s3(robot):
    stack = exact(wbqp.load_stack("bench_reference", robot))
    home = robot.home()
    targets = {}
    for task, frame, side in (("arm1", "arm1_8", 1.0), ("arm2", "arm2_8", -1.0)):
        T = robot.frame_placement(frame, home).copy()
        T.translation = T.translation + np.array([1.2, side * 1.0, 0.4])
        targets[task] = T
    lowered = _pelvis_lowered(robot, stack, 0.0, None)

    def drive(stack, t):
        lowered(stack, t)
        for task, T in targets.items():
            stack.task(task).set_target(T)
    return stack, drive


def conflict(robot):
    stack = exact(wbqp.load_stack("bench_reference_conflict", robot))
    return stack, _pelvis_lowered(robot, stack, 0.0, None)


def separate_hands(robot):
    stack = wbqp.load_stack("centauro_reach", robot)
    for name in ("right_hand", "posture"):  # each to a new lowest level: left hand / right hand / posture
        stack.move(name, len(stack.levels) + 1)
    exact(stack)
    target = robot.frame_placement("ball1_tip", robot.home()).copy()
    target.translation = target.translation + np.array([1.5, 0.0, 0.0])

    def drive(stack, t):
        stack.task("left_hand").set_target(target)
    return stack, drive


def wheeled_steering(robot, speed: float = 0.3):
    stack = exact(wbqp.load_stack("centauro_wheeled", robot))
    steering = stack.task("steering")
    steering.gain, steering.rate_limit = 200.0, 50.0
    start = robot.frame_placement("pelvis", robot.home())

    def drive(stack, t):
        target = start.copy()
        target.translation = start.translation + np.array([0.0, speed * t, 0.0])
        stack.task("pelvis").set_target(target, np.array([0.0, speed, 0.0, 0.0, 0.0, 0.0]))
    return stack, drive


def talos_limits(robot):
    stack = exact(wbqp.load_stack("talos_balance", robot))
    target = robot.com(robot.home()) - np.array([0.0, 0.0, 0.35])

    def drive(stack, t):
        stack.task("com").set_target(target)
    return stack, drive


def solo12_limits(robot):
    stack = exact(wbqp.load_stack("solo12_balance", robot))
    stack.task("velocity_limits").scale = SOLO12_SPEED / 1000.0  # the URDF's 1000 rad/s never binds
    T = robot.frame_placement("base_link", robot.home()).copy()
    T.translation = T.translation - np.array([0.0, 0.0, 0.12])
    T.rotation = T.rotation @ pin.utils.rpyToMatrix(0.0, 0.5, 0.0)

    def drive(stack, t):
        stack.task("base").set_target(T)
    return stack, drive


@dataclass(frozen=True)
class Case:
    """A captured run: ``build(robot) -> (stack, drive)``, its robot (a name or a stack file's
    robot), the length of its run [ticks] and the window [start, stop) of it kept for the tests.

    ``loop``: ``"controller"``, IKController.step recorded by IKController.record; ``"solver"``, the
    loop written out (robot.update, Stack.assemble once, one persistent ``hqp.Solver("default")``,
    pin.integrate), recorded by :class:`wbqp.hqp.record.Recorder`. The wheeled window was captured
    so when IKController.record computed the terms a second time on a recorded tick, which moved
    the steering command twice; it now records the rows the tick solved
    (``tests/test_hqp_record.py::test_recording_leaves_a_run_with_a_stateful_term_unchanged``), and
    the loop stays so that the committed window is reproduced bitwise.
    """

    name: str
    build: Callable
    robot: str
    ticks: int
    window: tuple[int, int]
    note: str
    loop: str = "controller"


CASES = {c.name: c for c in (
    Case("s1_saturated", s1, "centauro", 600, (484, 504),
         "bench_reference, pelvis gain 50 1/s, target 0.25 m below home"),
    Case("s2_joints_on_limits", s2, "centauro", 600, (151, 171),
         "bench_reference, pelvis gain 10 1/s, target 0.24 m below home (native_tick's joints on limits)"),
    Case("s3_hands_out_of_reach", s3, "centauro", 600, (220, 240),
         "bench_reference, pelvis at home, hand targets 1.2 m forward, 1 m outwards, 0.4 m up"),
    Case("conflict", conflict, "centauro", 600, (328, 348),
         "bench_reference_conflict (hands 0.40 m forward), pelvis at home"),
    Case("separate_hands", separate_hands, "centauro", 600, (450, 470),
         "centauro_reach, right hand on a level below the left's, left target 1.5 m forward"),
    Case("wheeled_steering", wheeled_steering, "centauro", 600, (20, 40),
         "centauro_wheeled, steering gain 200 1/s, rate limit 50 rad/s, crab at 0.3 m/s from standstill", "solver"),
    Case("talos_limits", talos_limits, "talos_balance", 600, (438, 454),
         "talos_balance, CoM target 0.35 m below home"),
    Case("solo12_limits", solo12_limits, "solo12_balance", 600, (20, 40),
         "solo12_balance, base target 0.12 m below home, pitched 0.5 rad"),
)}


def load_robot(case: Case) -> wbqp.RobotModel:
    """The case's robot: a robot name, or the robot of a shipped stack file."""
    if case.robot == "centauro":
        return wbqp.load_robot("centauro")
    return wbqp.load_stack(case.robot).robot


def capture(case: Case, path: Path, ticks: int | None = None, every: int = 1) -> Path:
    """Run ``case`` and record it to ``path``: its window (every tick), or with ``ticks`` every
    ``every``-th tick of the first ``ticks``. Returns ``path``."""
    robot = load_robot(case)
    stack, drive = case.build(robot)
    start, stop = (0, ticks) if ticks is not None else case.window
    note = (f"benchmarks.hqp_capture case {case.name}: {case.note}; every level exact; {case.loop} loop; "
            f"ticks {start}..{stop - 1} of the run, every {every}")
    q = robot.home()
    if case.loop == "controller":
        ctrl = wbqp.IKController(robot, stack)
        for k in range(stop):
            if k == start:
                ctrl.record(path, every=every, note=note)
            drive(stack, k * ctrl.dt)
            _, q = ctrl.step(q)
        return ctrl.stop_recording()
    dt = stack.dt or 0.001
    solver = hqp.Solver("default", on_failure="partial")
    meta = {"robot": robot.name, "stack": stack.name, "backend": solver.backend.name, "dt": dt}
    recorder = record.Recorder(path, every, None, note, meta)
    for k in range(stop):
        t = k * dt
        drive(stack, t)
        robot.update(q)
        levels, hard, numbers = stack.assemble(dt, t)
        keep = k >= start and recorder.wants()
        hierarchy = record.hierarchy_arrays(levels, hard) if keep else None  # copies, before the solve
        sol = solver.solve(levels, hard, checked=True)
        if keep:
            recorder.add(k - start, hierarchy, numbers, sol.x, sol.costs, sol.status, t, robot.q)
        q = pin.integrate(robot.model, robot.q, sol.x * dt)
    return recorder.close()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--case", choices=sorted(CASES), action="append", help="a case (repeatable)")
    parser.add_argument("--all", action="store_true", help="every case")
    parser.add_argument("--list", action="store_true", help="list the cases and their windows")
    parser.add_argument("--ticks", type=int, help="record every --every-th tick of the first N (default: the window)")
    parser.add_argument("--every", type=int, default=None, help="with --ticks: every K-th tick (default 10)")
    parser.add_argument("--out", type=Path, default=DATA, help=f"the folder written to (default {DATA})")
    args = parser.parse_args(argv)
    if args.list:
        for c in CASES.values():
            print(f"{c.name}: ticks {c.window[0]}..{c.window[1] - 1} of {c.ticks}; {c.note}")
        return 0
    names = sorted(CASES) if args.all else (args.case or [])
    if not names:
        parser.error("give --case NAME or --all")
    if args.ticks is not None and args.ticks < 1:
        parser.error(f"--ticks must be ≥ 1, got {args.ticks}")
    every = 1 if args.ticks is None else (10 if args.every is None else args.every)
    if every < 1:
        parser.error(f"--every must be ≥ 1, got {every}")
    if args.every is not None and args.ticks is None:
        parser.error("--every goes with --ticks (a window is recorded at every tick)")
    args.out.mkdir(parents=True, exist_ok=True)
    for name in names:
        suffix = "" if args.ticks is None else f"_{args.ticks}x{every}"
        path = capture(CASES[name], args.out / f"{name}{suffix}.npz", args.ticks, every)
        print(f"{name}: {path} ({path.stat().st_size / 1e3:.0f} kB)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
