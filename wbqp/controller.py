"""IKController: velocity-level whole-body inverse kinematics over a :class:`wbqp.Stack`.

One tick (:meth:`IKController.step`):

1. ``robot.update(q)`` — one kinematics pass;
2. ``stack.assemble(dt, t)`` — each active term writes its rows; levels and hard rows;
3. ``hqp.Solver.solve`` — the strict-priority cascade (any backend of :mod:`wbqp.hqp`,
   the report's pseudo-inverse ``pinv`` included), its workspace kept between ticks;
4. ``q_next = q ⊕ q̇·dt`` on the configuration manifold.

Failure handling (documented degradation; a command is never non-finite):

* ``on_failure="partial"`` (default): if the backend fails at level k, q̇ is the solution
  through level k − 1 (the hard rows still hold); if the hard rows are infeasible or the
  backend fails at level 1, q̇ = 0 (hold the current configuration). A warning is logged
  and :meth:`report` shows the status per level.
* ``on_failure="raise"``: the :class:`wbqp.hqp.NoSolutionFound` /
  :class:`wbqp.hqp.InfeasibleHardConstraints` propagates.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from .errors import InvalidInput
from .hqp import InfeasibleHardConstraints, Level, NoSolutionFound, Solver
from .stack import Stack
from .terms import finite_float

log = logging.getLogger(__name__)
_FAILED = ("failed", "not solved")  # level statuses of a degraded solve (others describe the backend's metric)


@dataclass
class TermReport:
    """One term after a tick: its level (None: hard), weight, errors [(label, value, unit)], row residual."""

    name: str
    type: str
    level: int | None
    weight: object
    errors: list[tuple[str, float, str]]
    residual: float  # max |A q̇ − b| or inequality violation of its rows, in the rows' units (m/s, rad/s, ...)


@dataclass
class Report:
    """The last tick: time t [s], per-term reports, per-level costs, status, timings [s]."""

    t: float
    backend: str
    terms: list[TermReport]
    level_costs: dict[int, float]
    status: dict[int, str]
    timings: dict[str, float]
    info: dict = field(default_factory=dict)

    def term(self, name: str) -> TermReport:
        for r in self.terms:
            if r.name == name:
                return r
        raise InvalidInput(f"no term {name!r} in the report; terms: {[r.name for r in self.terms]}")

    def __str__(self) -> str:
        rows = [("term", "level", "weight", "error", "residual")]
        for r in self.terms:
            errs = "; ".join(f"{lab + ' ' if lab else ''}{val:.3g} {unit}".strip() for lab, val, unit in r.errors) or "-"
            w = "hard" if r.level is None else (f"{r.weight:g}" if np.ndim(r.weight) == 0 else "per-row")
            rows.append((r.name, "hard" if r.level is None else str(r.level), w, errs, f"{r.residual:.2e}"))
        widths = [max(len(row[i]) for row in rows) for i in range(5)]
        lines = ["  ".join(c.ljust(widths[i]) for i, c in enumerate(row)).rstrip() for row in rows]
        lines.insert(1, "  ".join("-" * w for w in widths))
        costs = ", ".join(f"{k}: {v:.3g} ({self.status.get(k, '?')})" for k, v in self.level_costs.items())
        times = ", ".join(f"{k} {v * 1e6:.0f} µs" for k, v in self.timings.items())
        return "\n".join([f"t = {self.t:.4f} s, backend {self.backend}", *lines, f"level costs: {costs}", f"timings: {times}"])


def _residual(term, x: np.ndarray) -> float:
    r = 0.0
    if term.A is not None and term.A.shape[0]:
        r = max(r, float(np.max(np.abs(term.A @ x - term.b))))
    if term.C is not None and term.C.shape[0]:
        Cx = term.C @ x
        r = max(r, float(np.max(np.maximum(term.lower - Cx, 0.0) + np.maximum(Cx - term.upper, 0.0))))
    return r


class IKController:
    """Whole-body IK of ``robot`` over ``stack``, integrated at ``dt`` [s].

    ``backend`` and ``dt`` default to the stack's (from its stack file), else "default" and
    0.001 s. Extra keyword arguments go to the backend (see :mod:`wbqp.hqp`).
    """

    def __init__(self, robot, stack: Stack, backend: str | None = None, dt: float | None = None,
                 on_failure: str = "partial", **backend_options):
        if not isinstance(stack, Stack):
            raise InvalidInput(f"stack must be a wbqp.Stack, got {type(stack).__name__}")
        if stack.robot is not None and stack.robot is not robot:
            raise InvalidInput("the stack's terms were built for another RobotModel than the controller's")
        if on_failure not in ("partial", "raise"):
            raise InvalidInput(f"on_failure must be 'partial' or 'raise', not {on_failure!r}")
        self.robot = robot
        self.stack = stack
        self.dt = finite_float(dt if dt is not None else (stack.dt or 0.001), "dt", low=1e-6)
        self.backend = backend or stack.backend or "default"
        self.on_failure = on_failure
        self.solver = Solver(self.backend, on_failure=on_failure, **backend_options)
        self.t = 0.0
        self.qdot = np.zeros(robot.nv)
        self._report: Report | None = None
        self._ticked = False

    def step(self, q: np.ndarray, t: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """One tick at configuration ``q`` (nq,) and time ``t`` [s] (default: the last t + dt).

        Returns (q̇ (nv,) [rad/s, m/s; base twist in base axes], q_next = q ⊕ q̇·dt (nq,)).
        """
        t0 = time.perf_counter()
        if self.stack.robot is not None and self.stack.robot is not self.robot:
            raise InvalidInput("a term added to the stack was built for another RobotModel than the controller's")
        t_next = (self.t + self.dt if self._ticked else 0.0) if t is None else finite_float(t, "t")
        self.robot.update(q)  # validates q (shape, finite) before anything changes
        self.t = t_next
        t1 = time.perf_counter()
        levels, hard, numbers = self.stack.assemble(self.dt, self.t)
        t2 = time.perf_counter()
        x, status, info = self._solve(levels, hard, numbers)
        t3 = time.perf_counter()
        q_next = pin.integrate(self.robot.model, self.robot.q, x * self.dt)  # q validated by update(), x finite
        self.qdot = x
        t4 = time.perf_counter()
        self._last = (numbers, x, status, info, {"update": t1 - t0, "assemble": t2 - t1, "solve": t3 - t2,
                                                          "integrate": t4 - t3, "total": t4 - t0})
        self._report = None
        self._ticked = True
        return x, q_next

    def _solve(self, levels, hard, numbers):
        if hard is None and not levels:
            return np.zeros(self.robot.nv), {}, {}
        solve_levels = levels
        if not levels:  # hard rows only: they still need a solve (min-norm x within them)
            solve_levels = [Level(A=np.zeros((1, self.robot.nv)), b=np.zeros(1), name="empty")]
        try:
            sol = self.solver.solve(solve_levels, hard, costs=False, checked=True)
        except (InfeasibleHardConstraints, NoSolutionFound) as exc:
            if self.on_failure == "raise":
                raise
            log.warning("t = %.4f s: %s; holding the configuration (q̇ = 0)", self.t, exc)
            return np.zeros(self.robot.nv), {k: "failed" for k in numbers}, {"error": str(exc)}
        status = dict(zip(numbers, sol.status))
        if any(s in _FAILED for s in sol.status):
            log.warning("t = %.4f s: level status %s", self.t, dict(zip(numbers, sol.status)) or sol.status)
        info = dict(sol.info)
        info["levels"] = levels  # the level costs are computed by report(), when asked
        return sol.x, status, info

    def report(self) -> Report:
        """The last tick's report: per-term errors with units and residuals, level costs, timings [s]."""
        if not self._ticked:
            raise InvalidInput("no tick yet: call step(q) first")
        if self._report is None:
            numbers, x, status, info, timings = self._last
            terms = []
            for term in self.stack.tasks() + self.stack.constraints():
                if not term.active:
                    continue
                terms.append(TermReport(term.name, term.describe(), self.stack.level_of(term.name),
                                        self.stack.weight(term.name), term.errors(), _residual(term, x)))
            levels = info.get("levels")
            costs = ({k: lvl.cost(x) for k, lvl in zip(numbers, levels)} if levels is not None
                     else {k: 0.0 for k in numbers})
            self._report = Report(self.t, self.solver.backend.name, terms, costs, status, timings,
                                  {k: v for k, v in info.items() if k != "levels"})
        return self._report
