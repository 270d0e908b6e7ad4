"""The benchmark suite's measuring machinery: tick runners, one common evaluator, the round-robin loop.

A *runner* is anything with a ``name`` and ``step(t) -> q``: one control tick at time ``t``
[s] that returns the new configuration (nq,) in wbqp's :class:`~wbqp.RobotModel` order.
wbqp's controllers (:class:`WbqpTick`) and the peers of :mod:`benchmarks.peers` are both
runners. A :class:`Recorder` times ``step`` (only ``step``) and, outside the timed part,
evaluates the returned configuration; :func:`round_robin` advances every recorder one tick
at a time, in a new random order each tick, so that machine drift hits all of them alike.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import sys
import time
from collections import Counter
from collections.abc import Callable, Iterator, Sequence

import numpy as np
import pinocchio as pin

import wbqp

DT = 0.001  # s, the control period of every tick
PELVIS_AMPLITUDE = 0.05  # m, of the pelvis height sine
PELVIS_FREQUENCY = 0.5  # Hz
FAILED = ("failed", "not solved")  # IKController level statuses of a degraded tick
ARMS = ("arm1_8", "arm2_8")  # the reference tick's hands (level 3)


def pelvis_height(z0: float, t: float) -> float:
    """The reference tick's pelvis height target [m] at time ``t`` [s]: z0 + 5 cm·sin(2π·0.5 Hz·t)."""
    return z0 + PELVIS_AMPLITUDE * math.sin(2.0 * math.pi * PELVIS_FREQUENCY * t)


class PelvisSine:
    """Each tick, set a floating-base task's target: the home pose of ``frame``, its height on :func:`pelvis_height`."""

    def __init__(self, robot: wbqp.RobotModel, task: str = "pelvis", frame: str = "pelvis"):
        self.task = task
        self.T0 = robot.frame_placement(frame, robot.home())
        self.z0 = float(self.T0.translation[2])

    def __call__(self, stack: wbqp.Stack, t: float) -> None:
        T = self.T0.copy()
        T.translation[2] = pelvis_height(self.z0, t)
        stack.task(self.task).set_target(T)


class WbqpTick:
    """A wbqp :class:`~wbqp.IKController` as a runner: ``drive(stack, t)`` sets the targets, then one ``step``.

    ``q0`` defaults to the robot's home. :meth:`tick_info` (not timed) reads the last
    tick's report: the backend's path (``report.info["path"]``, None when the backend has
    no such notion) and whether a level failed.
    """

    def __init__(self, name: str, robot: wbqp.RobotModel, stack: wbqp.Stack, backend: str,
                 drive: Callable[[wbqp.Stack, float], None] | None = None, q0: np.ndarray | None = None,
                 dt: float = DT):
        self.name, self.robot, self.stack, self.drive = name, robot, stack, drive
        self.note = ""  # how this runner departs from the problem it stands for (reported)
        self.ctrl = wbqp.IKController(robot, stack, backend=backend, dt=dt)
        self.q = robot.home() if q0 is None else np.array(q0, dtype=float)

    def step(self, t: float) -> np.ndarray:
        """One tick at ``t`` [s]; the new configuration (nq,)."""
        if self.drive is not None:
            self.drive(self.stack, t)
        _, self.q = self.ctrl.step(self.q)
        return self.q

    def tick_info(self) -> tuple[str | None, bool]:
        """(path of the last tick's solve, whether a level of it failed)."""
        report = self.ctrl.report()
        return report.info.get("path"), any(s in FAILED for s in report.status.values())


def reference_stack(robot: wbqp.RobotModel, conflict: bool, undamped: bool = False) -> wbqp.Stack:
    """``tasks/bench_reference[_conflict].yaml`` on ``robot``; ``undamped``: every level exact (no damping)."""
    stack = wbqp.load_stack("bench_reference_conflict" if conflict else "bench_reference", robot)
    if undamped:
        for k in range(1, len(stack.levels) + 1):
            stack.set_damping(k, 0.0)
    return stack


def reference_tick(backend: str, conflict: bool, dt: float = DT) -> WbqpTick:
    """wbqp's reference tick on its own CENTAURO model.

    A backend that refuses the stack (``InvalidInput`` on a first tick tried on a separate
    model; e.g. ``daqp``, whose hierarchical mode cannot damp the hands' level) runs the
    same stack with every level exact; the runner's ``note`` says so.
    """
    probe = wbqp.load_robot("centauro")
    try:
        WbqpTick(backend, probe, reference_stack(probe, conflict), backend, PelvisSine(probe), dt=dt).step(0.0)
        note = ""
    except wbqp.InvalidInput as exc:
        note = f"run undamped: {exc}"
    robot = wbqp.load_robot("centauro")
    tick = WbqpTick(backend, robot, reference_stack(robot, conflict, undamped=bool(note)), backend, PelvisSine(robot),
                    dt=dt)
    tick.note = note
    return tick


class ReferenceEvaluator:
    """The errors of a returned configuration on the reference tick, with wbqp's kinematics, for every library.

    Targets from :func:`benchmarks.peers.reference_targets` (home-derived; the hands 0.40 m
    forward in the conflict variant). :meth:`errors` gives one row of :data:`COLUMNS`:

    * ``contact`` [m]: the largest distance of a contact point (``robot.contact_points``,
      wheel centre − r·z) from its home position;
    * level 2: ``dz`` [m] pelvis height − target (signed), ``rx, ry, rz`` [rad] the pelvis
      rotation error log3(R*ᵀR) (world-from-target), ``cx, cy`` [m] CoM x, y − home;
    * level 3: ``arm_pos`` [m], ``arm_rot`` [rad], the larger of the two hands' errors;
    * level 4: ``posture`` [rad], the rms of the actuated joints' offsets from home.

    :meth:`violations` gives the joint-limit violations of one tick [rad, rad/s] (≤ 0 when
    within): position, for the actuated joints with a finite range (``limited_joints``);
    velocity |Δq|/dt − v_max from the previous configuration, for every actuated joint.
    """

    COLUMNS = ("contact", "dz", "rx", "ry", "rz", "cx", "cy", "arm_pos", "arm_rot", "posture")
    LEVEL2 = slice(1, 7)

    def __init__(self, conflict: bool, dt: float = DT):
        from .peers import reference_targets

        self.robot = robot = wbqp.load_robot("centauro")
        self.dt = dt
        self.targets = reference_targets(robot, conflict)
        self.home = robot.home()
        lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
        self.limited_joints = [n for n in robot.actuated_joint_names if robot.q_index(n).stop - robot.q_index(n).start == 1
                               and np.isfinite(lo[robot.q_index(n).start]) and np.isfinite(hi[robot.q_index(n).start])]
        idx = np.array([robot.q_index(n).start for n in self.limited_joints], dtype=int)
        self._q_idx, self._lo, self._hi = idx, lo[idx], hi[idx]
        self.actuated_joints = list(robot.actuated_joint_names)
        self._v_idx = robot.actuated_v_indices
        self._vmax = robot.model.velocityLimit[self._v_idx]

    def errors(self, q: np.ndarray, t: float) -> np.ndarray:
        """One row of :data:`COLUMNS` for configuration ``q`` (nq,) solved for time ``t`` [s]."""
        robot, tg = self.robot, self.targets
        robot.update(q)
        pelvis = robot.frame_placement("pelvis")
        row = np.empty(len(self.COLUMNS))
        row[0] = np.linalg.norm(robot.contact_points() - tg["contacts"], axis=1).max()
        row[1] = pelvis.translation[2] - pelvis_height(tg["pelvis_z0"], t)
        row[2:5] = pin.log3(tg["pelvis"].rotation.T @ pelvis.rotation)
        row[5:7] = robot.com()[:2] - tg["com_xy"]
        arms = [robot.frame_placement(f) for f in ARMS]
        row[7] = max(np.linalg.norm(M.translation - tg[k].translation) for M, k in zip(arms, ("arm1", "arm2")))
        row[8] = max(np.linalg.norm(pin.log3(tg[k].rotation.T @ M.rotation)) for M, k in zip(arms, ("arm1", "arm2")))
        offsets = robot.difference(self.home, q)[self._v_idx]
        row[9] = np.sqrt(np.mean(offsets**2))
        return row

    def violations(self, q_prev: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(position violation per limited joint [rad], speed − limit per actuated joint [rad/s])."""
        qj = q[self._q_idx]
        position = np.maximum(self._lo - qj, qj - self._hi)
        speed = np.abs(self.robot.difference(q_prev, q)[self._v_idx]) / self.dt
        return position, speed - self._vmax


class Recorder:
    """Times one runner's ticks and keeps what the suite reports about it.

    ``times`` [s]: every tick's ``step`` (the first ``warmup`` are left out of
    :meth:`measured`). With an ``evaluator``: per-tick error rows (``errors``, shape
    (ticks, len(COLUMNS))) and the worst violation per joint over the run. For a runner with
    ``tick_info`` (wbqp): the count of ticks per path and of failed ticks. A runner is
    *retired* (it runs no further tick) when its step raises, when its q is not finite, or
    when the median of its first ``probe_ticks`` ticks exceeds ``max_tick_s`` [s];
    ``retired`` then says why.
    """

    def __init__(self, runner, library: str, variant: str, *, evaluator: ReferenceEvaluator | None = None,
                 warmup: int = 0, max_tick_s: float = math.inf, probe_ticks: int = 5, q0: np.ndarray | None = None):
        self.runner, self.library, self.variant, self.evaluator = runner, library, variant, evaluator
        self.warmup, self.max_tick_s, self.probe_ticks = warmup, max_tick_s, probe_ticks
        self.times: list[float] = []
        self.rows: list[np.ndarray] = []
        self.paths: Counter = Counter()
        self.failed = 0
        self.retired: str | None = None
        self._q_prev = q0
        if evaluator is not None:
            self._q_prev = evaluator.home if q0 is None else q0
            self.position_violation = np.full(len(evaluator.limited_joints), -np.inf)
            self.velocity_violation = np.full(len(evaluator.actuated_joints), -np.inf)

    @property
    def errors(self) -> np.ndarray:
        return np.array(self.rows).reshape(-1, len(ReferenceEvaluator.COLUMNS))

    def measured(self) -> np.ndarray:
        """The timed ticks [s] after the warm-up; all of them for a runner retired before its warm-up ended."""
        t = np.asarray(self.times)
        return t[self.warmup:] if len(t) > self.warmup else t

    def tick(self, k: int, dt: float = DT) -> None:
        """Tick ``k`` (at t = k·dt): the timed step, then (untimed) evaluation and bookkeeping."""
        t = k * dt
        t0 = time.perf_counter()
        try:
            q = self.runner.step(t)
        except Exception as exc:  # noqa: BLE001 - one library's error must not lose the others' measurements
            self._retire(f"tick {k} raised {type(exc).__name__}: {exc}")
            return
        self.times.append(time.perf_counter() - t0)
        if not np.all(np.isfinite(q)):
            self._retire(f"non-finite configuration at tick {k}")
            return
        if self.evaluator is not None:
            self.rows.append(self.evaluator.errors(q, t))
            position, velocity = self.evaluator.violations(self._q_prev, q)
            np.maximum(self.position_violation, position, out=self.position_violation)
            np.maximum(self.velocity_violation, velocity, out=self.velocity_violation)
            self._q_prev = q
        if hasattr(self.runner, "tick_info"):
            path, failed = self.runner.tick_info()
            self.paths[path] += 1
            self.failed += failed
        if len(self.times) == self.probe_ticks and np.median(self.times) > self.max_tick_s:
            self._retire(f"stopped after {self.probe_ticks} ticks: median {np.median(self.times) * 1e3:.0f} ms "
                         f"> the {self.max_tick_s * 1e3:.0f} ms budget per tick")

    def _retire(self, reason: str) -> None:
        self.retired = reason
        logging.getLogger(__name__).warning("%s (%s): %s", self.library, self.variant, reason)


def round_robin(recorders: Sequence[Recorder], ticks: int, rng: np.random.Generator, *, dt: float = DT,
                progress: bool = True, desc: str = "ticks") -> None:
    """Tick ``k = 0 .. ticks − 1``: every recorder not retired runs tick k, in a new random order each tick."""
    from tqdm import tqdm

    for k in tqdm(range(ticks), desc=desc, file=sys.stderr, disable=not progress, mininterval=0.5):
        for i in rng.permutation(len(recorders)):
            if recorders[i].retired is None:
                recorders[i].tick(k, dt)


@contextlib.contextmanager
def quiet_native_stdout() -> Iterator[None]:
    """Send file descriptor 1 to /dev/null for the duration (OSQP's C code prints "Polishing not needed" there)."""
    sys.stdout.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


@contextlib.contextmanager
def quiet_logger(name: str = "wbqp", level: int = logging.ERROR) -> Iterator[None]:
    """Raise logger ``name`` to ``level`` for the duration (the degraded ticks are counted, not logged one by one)."""
    logger = logging.getLogger(name)
    old = logger.level
    logger.setLevel(level)
    try:
        yield
    finally:
        logger.setLevel(old)
