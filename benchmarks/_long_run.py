"""Shared by :mod:`benchmarks.soak` and :mod:`benchmarks.stress`: a guarded kinematic loop and its evaluator.

* :class:`GuardedLoop`: one :class:`~wbqp.IKController` ticked in a kinematic loop
  (q ← q_next) through the allocation-free ``step(q, out=...)``; only ``step`` is timed.
  A tick that raises or returns a non-finite command is counted and the configuration held.
* Degraded ticks are found through the controller's own warnings (``wbqp/controller.py``
  logs one on every tick with a failed level, on both the compiled and the Python path):
  :func:`degraded_ticks` installs a handler on logger ``"wbqp"`` that raises a flag (and
  keeps those warnings off the console), and only the flagged ticks pay for
  ``IKController.report()`` (about 0.3 ms) to read their per-level status.
* :class:`LevelCounts`: ticks per failed level, constant size.
* :class:`GcWatch`: Python's garbage collections that ran inside a tick (``step`` builds a
  few small Python objects per tick, so the collector runs now and then within it), their
  count per generation and the longest pause.
* :class:`Evaluator`: the kinematics of each configuration on its own
  :class:`~wbqp.RobotModel` (the controller's model is left alone): the wheels' contact
  points, the rim points' ground-plane speed, the CoM, the joint position limits.

Every figure is kept as a running maximum or count, or in an array allocated before the
loop starts, so that the harness's own memory does not grow with the run.
"""

from __future__ import annotations

import contextlib
import gc
import logging
import os
import time
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

import wbqp

DT = 0.001  # s, the control period
FAILED = "failed"  # a level's status when the cascade broke there (those after it: "not solved")
NOT_SOLVED = "not solved"


def rss_mb() -> float:
    """This process's resident set size [MB, 10⁶ bytes] after a garbage collection (psutil, else /proc)."""
    gc.collect()
    try:
        import psutil
    except ImportError:  # pragma: no cover - psutil is in the benchmark environment
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6
    return psutil.Process().memory_info().rss / 1e6


def touched(n: int, fill: float = np.nan) -> np.ndarray:
    """A float64 array of ``n`` entries with every page written (``np.zeros`` maps pages lazily: RSS would grow)."""
    return np.full(n, fill)


class _Flag(logging.Handler):
    """Raises :attr:`raised` on any record of WARNING or above."""

    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.raised = False

    def emit(self, record: logging.LogRecord) -> None:
        self.raised = True


@contextlib.contextmanager
def degraded_ticks(name: str = "wbqp") -> Iterator[_Flag]:
    """For the duration, logger ``name``'s warnings raise a flag instead of reaching the console."""
    logger = logging.getLogger(name)
    flag = _Flag()
    old_level, old_propagate = logger.level, logger.propagate
    logger.addHandler(flag)
    logger.setLevel(logging.WARNING)
    logger.propagate = False
    try:
        yield flag
    finally:
        logger.removeHandler(flag)
        logger.setLevel(old_level)
        logger.propagate = old_propagate


@dataclass
class LevelCounts:
    """Ticks per failed level of one controller's stack.

    ``failed[k]``: ticks whose level k had status "failed" (the level where the cascade
    broke, or every level when the hard rows were infeasible); ``any_failed``: ticks with at
    least one; ``none_solved``: ticks where no level was solved (level 1 failed or the hard
    rows infeasible: the controller held q̇ = 0); ``hard_infeasible``: ticks where every
    level was "failed" (the hard rows admitted no solution).
    """

    levels: list[int]
    failed: dict[int, int] = field(default_factory=dict)
    any_failed: int = 0
    none_solved: int = 0
    hard_infeasible: int = 0

    def __post_init__(self) -> None:
        self.failed = {k: self.failed.get(k, 0) for k in self.levels}

    def add(self, status: dict[int, str]) -> bool:
        """Count one tick's ``report().status``; whether a level of it failed."""
        bad = [k for k, s in status.items() if s == FAILED]
        if not bad:
            return False
        for k in bad:
            self.failed[k] = self.failed.get(k, 0) + 1
        self.any_failed += 1
        self.none_solved += all(s in (FAILED, NOT_SOLVED) for s in status.values())
        self.hard_infeasible += len(bad) == len(status)
        return True


class GcWatch:
    """The garbage collections that ran while :attr:`inside` was set: count per generation, longest pause [s].

    Installed in ``gc.callbacks`` for the duration of a ``with`` block.
    """

    def __init__(self) -> None:
        self.inside = False
        self.count = [0, 0, 0]
        self.worst = [0.0, 0.0, 0.0]
        self._t0 = 0.0

    def __call__(self, phase: str, info: dict) -> None:
        if not self.inside:
            return
        if phase == "start":
            self._t0 = time.perf_counter()
            return
        g = info["generation"]
        self.count[g] += 1
        self.worst[g] = max(self.worst[g], time.perf_counter() - self._t0)

    def __enter__(self) -> GcWatch:
        gc.callbacks.append(self)
        return self

    def __exit__(self, *exc) -> None:
        gc.callbacks.remove(self)

    def summary(self) -> str:
        """"n0 / n1 / n2, longest pause x ms" for a report."""
        return " / ".join(map(str, self.count)) + f" (longest {max(self.worst) * 1e3:.2f} ms)"


class GuardedLoop:
    """One controller in a kinematic loop: ``tick(t)`` runs ``step(q, t, out=...)`` and sets q ← q_next.

    A tick that raises (counted in :attr:`exceptions`, the first message kept) or whose q̇ or
    q_next is not finite (:attr:`nonfinite`) leaves q where it was. :attr:`qdot` [rad/s, m/s]
    and :attr:`q_prev` are the last tick's command and the configuration it was computed at;
    :attr:`last_cpu` [s] its thread CPU time (``time.thread_time``: what the tick cost
    without the time the shared machine took the core away; its resolution is about 1 µs).
    """

    def __init__(self, robot: wbqp.RobotModel, stack: wbqp.Stack, flag: _Flag, q0: np.ndarray | None = None,
                 gc_watch: GcWatch | None = None):
        self.robot, self.stack, self.flag = robot, stack, flag
        self.gc_watch = gc_watch if gc_watch is not None else GcWatch()  # (not installed: counts nothing)
        self.ctrl = wbqp.IKController(robot, stack)
        self.q = robot.home() if q0 is None else np.array(q0, dtype=float)
        self.q_prev = self.q.copy()
        self.qdot = np.zeros(robot.nv)
        self._q_next = np.zeros(robot.nq)
        self._out = (self.qdot, self._q_next)
        self.counts = LevelCounts(list(range(1, len(stack.levels) + 1)))
        self.exceptions = 0
        self.nonfinite = 0
        self.first_error: str | None = None
        self.last_status: dict[int, str] | None = None  # the last degraded tick's status
        self.last_cpu = 0.0

    def tick(self, t: float) -> float:
        """One tick at time ``t`` [s]; its duration [s] (``step`` only). Updates the counts."""
        self.q_prev[:] = self.q
        self.flag.raised = False
        self.gc_watch.inside = True
        c0 = time.thread_time()
        t0 = time.perf_counter()
        try:
            self.ctrl.step(self.q, t, out=self._out)
        except Exception as exc:  # noqa: BLE001 - counted and reported, the run goes on
            elapsed = time.perf_counter() - t0
            self.last_cpu = time.thread_time() - c0
            self.gc_watch.inside = False
            self.exceptions += 1
            self.first_error = self.first_error or f"t = {t:.3f} s: {type(exc).__name__}: {exc}"
            self.qdot[:] = 0.0
            return elapsed
        elapsed = time.perf_counter() - t0
        self.last_cpu = time.thread_time() - c0
        self.gc_watch.inside = False
        if not (np.isfinite(self.qdot).all() and np.isfinite(self._q_next).all()):
            self.nonfinite += 1
            self.first_error = self.first_error or f"t = {t:.3f} s: non-finite command"
            self.qdot[:] = 0.0
            return elapsed
        self.q[:] = self._q_next
        self.last_status = None
        if self.flag.raised:
            status = self.ctrl.report().status
            if self.counts.add(status):
                self.last_status = status
        return elapsed


class Evaluator:
    """The kinematics of the loop's configurations, on a CENTAURO model of its own.

    ``at(q)`` runs one kinematics pass; then, at that configuration:

    * :meth:`contact_points`: the wheels' contact points (n, 3) [m, world] (centre − r·z);
    * :meth:`rim_speed`: per wheel, the ground-plane (x, y) speed of the rim's material point
      at the contact under a command q̇ (n,) [m/s]: the slip (zero when rolling or held);
    * :meth:`limit_violation`: the largest joint position-limit violation [rad] over the
      actuated joints with a finite range (negative: the smallest margin);
    * :meth:`com` [m, world].
    """

    def __init__(self, robot_name: str = "centauro"):
        self.robot = robot = wbqp.load_robot(robot_name)
        lo, hi = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
        idx = [robot.q_index(n).start for n in robot.actuated_joint_names
               if robot.q_index(n).stop - robot.q_index(n).start == 1
               and np.isfinite(lo[robot.q_index(n).start]) and np.isfinite(hi[robot.q_index(n).start])]
        self._q_idx = np.array(idx, dtype=int)
        self._lo, self._hi = lo[self._q_idx].copy(), hi[self._q_idx].copy()
        self._wheels = [w.wheel for w in robot.wheels]

    def at(self, q: np.ndarray) -> None:
        self.robot.update(q)

    def contact_points(self) -> np.ndarray:
        return self.robot.contact_points()

    def rim_speed(self, qdot: np.ndarray) -> np.ndarray:
        return np.array([np.hypot(*(self.robot.contact_jacobian(None, w)[:2] @ qdot)) for w in self._wheels])

    def limit_violation(self) -> float:
        qj = self.robot.q[self._q_idx]
        return float(np.max(np.maximum(self._lo - qj, qj - self._hi)))

    def com(self) -> np.ndarray:
        return self.robot.com()


DESCHEDULED_S = 0.5e-3  # s: a tick whose wall time exceeds its CPU time by more lost the core meanwhile


def percentiles_us(times_s: np.ndarray) -> tuple[float, float, float]:
    """(median, p99, worst) of tick durations ``times_s`` [s], in µs (NaN for no ticks)."""
    t = times_s[np.isfinite(times_s)]
    if not len(t):
        return (float("nan"),) * 3
    return float(np.median(t) * 1e6), float(np.percentile(t, 99) * 1e6), float(t.max() * 1e6)


@contextlib.contextmanager
def one_blas_thread() -> Iterator[dict[str, str]]:
    """The suite's one-thread BLAS / OpenMP context (``benchmarks.suite._single_threaded``); yields its info."""
    from .suite import _single_threaded

    info: dict[str, str] = {}
    with _single_threaded(info):
        yield info
