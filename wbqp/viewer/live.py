"""The live loop of ``wbqp view STACK``: an :class:`wbqp.IKController` ticking in real time, shown in a viewer.

Each tick: ``q̇, q ← controller.step(q)`` (the IK integrates its own output, as the report's
does), then :meth:`wbqp.viewer.Viewer.update` (the page's queued changes applied, the state
handed to the drawing thread). The loop keeps the stack's dt in wall time: tick k starts at
``t₀ + k·dt``; it sleeps to within 0.2 ms of that instant, then waits out the rest without
sleeping (``time.sleep`` overshoots by up to a few hundred µs). A loop that falls more than
0.1 s behind (a paused process) starts its schedule again and counts it in ``resyncs``.

The controller's outputs do not depend on the wall clock: it sees q and its own time
``k·dt``; only the instant a change from the page lands depends on when it was made.

While the loop runs, the interpreter's thread switch interval is 0.1 ms instead of 5 ms, so
that the loop gets the GIL back within 0.1 ms of the drawing or server threads holding it
(the compiled tick itself runs without the GIL).
"""

from __future__ import annotations

import logging
import sys
import threading
import time
from dataclasses import dataclass

import numpy as np

from ..errors import InvalidInput

log = logging.getLogger(__name__)

SWITCH_INTERVAL = 1e-4  # s: sys.setswitchinterval while the loop runs
_SPIN = 2e-4  # s: the last stretch before a tick waited without sleeping
_RESYNC = 0.1  # s behind schedule: start it again


@dataclass
class LoopStats:
    """A run of the loop: ticks, wall time [s], each tick's work [s] (step + update), late ticks, resyncs."""

    ticks: int
    wall: float
    work: np.ndarray  # (ticks,) s
    late: int  # ticks that started more than one dt after their instant
    resyncs: int
    dt: float

    @property
    def rate_hz(self) -> float:
        """Ticks per second of wall time."""
        return self.ticks / self.wall if self.wall > 0 else 0.0

    def summary(self) -> str:
        if not self.ticks:
            return "no tick"
        med, p99 = np.percentile(self.work, [50, 99]) * 1e6
        return (f"{self.ticks} ticks in {self.wall:.2f} s: {self.rate_hz:.1f} Hz (target {1.0 / self.dt:g} Hz); "
                f"work per tick median {med:.0f} µs, p99 {p99:.0f} µs; {self.late} late, {self.resyncs} resyncs")


class LiveLoop:
    """Tick ``controller`` from ``q0`` (default: the robot's home) at its dt, in real time or as fast as it goes.

    ``viewer``: a :class:`wbqp.viewer.Viewer` attached to the controller (or None: the loop alone,
    to measure it).
    """

    def __init__(self, controller, q0: np.ndarray | None = None, viewer=None, *, realtime: bool = True):
        self.controller, self.viewer, self.realtime = controller, viewer, bool(realtime)
        self.q = controller.robot.home() if q0 is None else controller.robot._check_q(q0).copy()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.stats: LoopStats | None = None

    def run(self, duration: float | None = None) -> LoopStats:
        """Tick until :meth:`stop` (or for ``duration`` [s] of controller time); returns the run's figures."""
        if duration is not None and not (isinstance(duration, (int, float)) and duration > 0 and np.isfinite(duration)):
            raise InvalidInput(f"duration must be a positive number of seconds, got {duration!r}")
        ctrl, dt = self.controller, self.controller.dt
        n_max = None if duration is None else max(1, round(duration / dt))
        work = np.zeros(n_max if n_max is not None else 1 << 16)
        qdot, q_next = np.zeros(ctrl.robot.nv), np.zeros(ctrl.robot.nq)
        late = resyncs = k = 0
        switch = sys.getswitchinterval()
        sys.setswitchinterval(SWITCH_INTERVAL)
        start = time.perf_counter()
        origin, slot = start, 0
        try:
            while not self._stop.is_set() and (n_max is None or k < n_max):
                if self.realtime:
                    due = origin + slot * dt
                    now = time.perf_counter()
                    if now - due > _RESYNC:
                        origin, slot, resyncs = now, 0, resyncs + 1
                        due = now
                    elif now - due > dt:
                        late += 1
                    elif due - now > _SPIN:
                        time.sleep(due - now - _SPIN)
                    while time.perf_counter() < due:
                        pass
                t0 = time.perf_counter()
                ctrl.step(self.q, out=(qdot, q_next))
                self.q, q_next = q_next, self.q
                if self.viewer is not None:
                    self.viewer.update(self.q)
                if k == len(work):
                    work = np.concatenate([work, np.zeros(len(work))])  # only without a duration
                work[k] = time.perf_counter() - t0
                k += 1
                slot += 1
        except KeyboardInterrupt:  # Ctrl-C in `wbqp view`: the figures of the run so far
            log.info("live loop stopped after %d ticks", k)
        finally:
            sys.setswitchinterval(switch)
        self.stats = LoopStats(k, time.perf_counter() - start, work[:k].copy(), late, resyncs, dt)
        return self.stats

    def start(self, duration: float | None = None) -> None:
        """Run in a background thread (``stop()`` ends it)."""
        if self._thread is not None:
            raise InvalidInput("the loop is already running")
        self._thread = threading.Thread(target=self.run, args=(duration,), name="wbqp-live", daemon=True)
        self._thread.start()

    def stop(self) -> LoopStats | None:
        """End the loop and wait for it; returns its figures."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
            self._thread = None
        return self.stats


def serve(stack_target, *, host: str = "127.0.0.1", port: int | None = None, duration: float | None = None,
          realtime: bool = True, ready=None):
    """``wbqp view STACK``: load the stack, attach a viewer, run the loop until Ctrl-C or ``duration`` [s].

    ``ready``: called with the viewer once it serves (the CLI prints its address). Returns (viewer, stats);
    the viewer is closed.
    """
    from ..controller import IKController
    from ..stackfile import load_stack, resolve_stack_path
    from .viewer import Viewer

    stack = load_stack(resolve_stack_path(stack_target))
    robot = stack.robot
    ctrl = IKController(robot, stack)
    viewer = Viewer(robot, host=host, port=port, label=f"wbqp: {stack.name}")
    try:
        viewer.attach(ctrl)
        loop = LiveLoop(ctrl, viewer=viewer, realtime=realtime)
        if ready is not None:
            ready(viewer)
        return viewer, loop.run(duration)
    finally:
        viewer.close()
