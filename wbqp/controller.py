"""IKController: velocity-level whole-body inverse kinematics over a :class:`wbqp.Stack`.

One tick (:meth:`IKController.step`):

1. one kinematics pass at q;
2. each active term writes its rows; levels and hard rows;
3. the strict-priority cascade, its workspace kept between ticks;
4. ``q_next = q ⊕ q̇·dt`` on the configuration manifold.

With the native backend (the default) the whole tick is one call into the compiled core
(:class:`wbqp.native.Tick`): the built-in terms' rows, the solve and the integration in
C++, the GIL released. Terms defined in Python (a user's subclass of ``Task`` or
``Constraint``) compute their rows in Python first, and the core merges them into the
same solve. With any other backend (of :mod:`wbqp.hqp`, the report's pseudo-inverse
``pinv`` included) the tick is ``robot.update(q)``, ``stack.assemble(dt, t)`` and
``hqp.Solver.solve`` in Python, the built-in terms' rows still computed by their compiled
twins.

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

from . import native
from .errors import InvalidInput
from .hqp import InfeasibleHardConstraints, Level, NoSolutionFound, Solver
from .hqp.backends.native import NativeBackend
from .hqp.record import Recorder, hierarchy_arrays
from .stack import DEFAULT_DT, Stack, gain_error, refuse_bad_rows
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

    def rows(self) -> list[tuple[str, str, str, str, str]]:
        """The status table's rows as text: (term, level, weight, errors with units, residual)."""
        rows = []
        for r in self.terms:
            errs = "; ".join(f"{lab + ' ' if lab else ''}{val:.3g} {unit}".strip() for lab, val, unit in r.errors) or "-"
            w = "hard" if r.level is None else (f"{r.weight:g}" if np.ndim(r.weight) == 0 else "per-row")
            rows.append((r.name, "hard" if r.level is None else str(r.level), w, errs, f"{r.residual:.2e}"))
        return rows

    def __str__(self) -> str:
        rows = [("term", "level", "weight", "error", "residual"), *self.rows()]
        widths = [max(len(row[i]) for row in rows) for i in range(5)]
        lines = ["  ".join(c.ljust(widths[i]) for i, c in enumerate(row)).rstrip() for row in rows]
        lines.insert(1, "  ".join("-" * w for w in widths))
        costs = ", ".join(f"{k}: {v:.3g} ({self.status.get(k, '?')})" for k, v in self.level_costs.items())
        times = ", ".join(f"{k} {v * 1e6:.0f} µs" for k, v in self.timings.items())
        return "\n".join([f"t = {self.t:.4f} s, backend {self.backend}", *lines, f"level costs: {costs}", f"timings: {times}"])


def _residual(term, x: np.ndarray) -> float:
    r = 0.0
    A, b, C, lower, upper = term._last_rows()
    if A is not None and A.shape[0]:
        r = max(r, float(np.max(np.abs(A @ x - b))))
    if C is not None and C.shape[0]:
        Cx = C @ x
        r = max(r, float(np.max(np.maximum(lower - Cx, 0.0) + np.maximum(Cx - upper, 0.0))))
    return r


class _RecordingScope:
    """``with ctrl.record(path):`` stops the recording (writes the file) on leaving the block."""

    def __init__(self, ctrl: IKController):
        self.ctrl = ctrl

    def __enter__(self) -> IKController:
        return self.ctrl

    def __exit__(self, *exc) -> None:
        self.ctrl.stop_recording()


class IKController:
    """Whole-body IK of ``robot`` over ``stack``, integrated at ``dt`` [s].

    ``backend`` and ``dt`` default to the stack's (from its stack file), else "default" and
    0.001 s. Extra keyword arguments go to the backend (see :mod:`wbqp.hqp`).
    """

    def __init__(self, robot, stack: Stack, backend: str | None = None, dt: float | None = None,
                 on_failure: str = "partial", **backend_options):
        from .robot import RobotModel

        if not isinstance(robot, RobotModel):
            raise InvalidInput(f"robot must be a wbqp.RobotModel (wbqp.load_robot(...)), got {type(robot).__name__}")
        if not isinstance(stack, Stack):
            raise InvalidInput(f"stack must be a wbqp.Stack, got {type(stack).__name__}")
        if stack.robot is not None and stack.robot is not robot:
            raise InvalidInput("the stack's terms were built for another RobotModel than the controller's")
        if on_failure not in ("partial", "raise"):
            raise InvalidInput(f"on_failure must be 'partial' or 'raise', not {on_failure!r}")
        self.robot = robot
        self.stack = stack
        self.dt = finite_float(dt if dt is not None else (stack.dt or DEFAULT_DT), "dt", low=1e-6)
        self.backend = backend or stack.backend or "default"
        self.on_failure = on_failure
        self.solver = Solver(self.backend, on_failure=on_failure, **backend_options)
        self.t = 0.0
        self.qdot = np.zeros(robot.nv)
        self._report: Report | None = None  # the last tick's report, made when asked (with residuals)
        self._light: Report | None = None  # the same without residuals
        self._ticked = False
        backend = self.solver.backend
        compiled = isinstance(backend, NativeBackend) and backend.module is native.module()
        options = {k: v for k, v in backend_options.items() if k != "core"}
        #: the compiled tick (None: this backend ticks in Python)
        self._tick = native.Tick(robot, stack, options) if compiled else None
        self._x, self._q_next = np.zeros(robot.nv), np.zeros(robot.nq)
        self._recorder: Recorder | None = None  # record(): the ticks kept for the file

    def step(self, q: np.ndarray, t: float | None = None, out: tuple[np.ndarray, np.ndarray] | None = None):
        """One tick at configuration ``q`` (nq,) and time ``t`` [s] (default: the last t + dt).

        Returns (q̇ (nv,) [rad/s, m/s; base twist in base axes], q_next = q ⊕ q̇·dt (nq,)), new
        arrays; or, with ``out=(qdot, q_next)`` (float64 arrays of those sizes), writes them and
        returns ``out``: a tick that builds no arrays.
        """
        t0 = time.perf_counter()
        if self.stack.robot is not None and self.stack.robot is not self.robot:
            raise InvalidInput("a term added to the stack was built for another RobotModel than the controller's")
        t_next = self._next_time(t)
        if self._tick is not None:
            return self._compiled(self._tick, q, t_next, t0, out)
        if out is not None and not self._out_ok(out):
            raise self._bad_out()
        self.robot.update(q)  # validates q (shape, finite) before anything changes
        self.t = t_next
        t1 = time.perf_counter()
        levels, hard, numbers = self.stack.assemble(self.dt, self.t)
        self._solved = (levels, hard)  # for a recording (views on the stack's buffers until the next tick)
        t2 = time.perf_counter()
        x, status, info = self._solve(levels, hard, numbers)
        t3 = time.perf_counter()
        q_next = pin.integrate(self.robot.model, self.robot.q, x * self.dt)  # q validated by update(), x finite
        self.qdot = x
        t4 = time.perf_counter()
        self._last = (numbers, x, status, info, {"update": t1 - t0, "assemble": t2 - t1, "solve": t3 - t2,
                                                          "integrate": t4 - t3, "total": t4 - t0})
        self._report = self._light = None
        self._ticked = True
        if out is not None:
            out[0][:] = x
            out[1][:] = q_next
            return out
        return x, q_next

    def _next_time(self, t: float | None) -> float:
        """The time [s] of the next tick: ``t`` (checked), or the last t + dt (0 for the first tick)."""
        return (self.t + self.dt if self._ticked else 0.0) if t is None else finite_float(t, "t")

    def record(self, path, every: int = 1, ticks: int | None = None, note: str = "") -> _RecordingScope:
        """Record the hierarchies this controller solves to the ``.npz`` file ``path``.

        Every ``every``-th tick from the next one on (at most ``ticks`` of them; None: no limit), the
        levels and hard rows of ``Stack.assemble`` at that tick's q and t (before the solve), and the
        tick's result: q̇ [rad/s, m/s], level costs, status, t [s] and q. The file is written by
        :meth:`stop_recording` (or when ``ticks`` are recorded, or on leaving ``with ctrl.record(...)``);
        its layout: :mod:`wbqp.hqp.record`. Certify it with
        ``python -m benchmarks.hqp_certify --sequence FILE``. Off by default: while not recording,
        :meth:`step` is the class's own (recording replaces it on this instance only). A recorded
        tick computes the stack's terms once more in Python (a Python term with state of its own
        in ``compute`` is computed twice on that tick).
        """
        if self._recorder is not None:
            raise InvalidInput(f"already recording to {str(self._recorder.path)!r}: call stop_recording() first")
        meta = {"robot": self.robot.name, "stack": getattr(self.stack, "name", "") or "",
                "backend": self.solver.backend.name, "dt": self.dt}
        self._recorder = Recorder(path, every, ticks, note, meta)
        self.step = self._recording_step  # an instance attribute: the class's step, the hot path, is untouched
        return _RecordingScope(self)

    def stop_recording(self):
        """Write the recorded ticks (see :meth:`record`) and stop recording; the file's path (None if not recording)."""
        rec, self._recorder = self._recorder, None
        self.__dict__.pop("step", None)
        return None if rec is None else rec.close()

    def _recording_step(self, q: np.ndarray, t: float | None = None, out=None):
        """:meth:`step` with the hierarchy and the result of the tick kept (when the recorder wants it).

        The hierarchy is the one the tick solved, read back after it (:meth:`_solved_hierarchy`):
        assembling it a second time would advance the terms that keep a state (Steering's
        rate-limited command) twice per recorded tick."""
        rec = self._recorder
        if not rec.wants():
            return IKController.step(self, q, t, out)
        t_next = self._next_time(t)
        q_at = np.array(self.robot._check_q(q))  # a copy before the tick (out may alias q)
        result = IKController.step(self, q, t_next, out)
        levels, hard = self._solved_hierarchy()
        hierarchy = hierarchy_arrays(levels, hard)  # copies: the buffers are refilled next tick
        numbers = list(self._last[0])
        report = self.report(residuals=False)
        rec.add(rec.seen - 1, hierarchy, numbers, result[0], [report.level_costs.get(k, np.nan) for k in numbers],
                [report.status.get(k, "?") for k in numbers], t_next, q_at)
        if rec.full:
            self.stop_recording()
        return result

    def _solved_hierarchy(self) -> tuple[list[Level], Level | None]:
        """The levels and hard rows the last tick solved: the compiled tick's own copies, or the stack's."""
        if self._tick is None:
            return self._solved
        hard, levels = self._tick.core.hierarchy()
        return [Level(**d) for d in levels], None if hard is None else Level(**hard, name="hard")

    def _compiled(self, tick, q, t: float, t0: float, out):
        """The tick in compiled code (wbqp.native.Tick); the failures as in the Python path."""
        if out is None:
            x, q_next = self._x, self._q_next
        elif isinstance(out, (tuple, list)) and len(out) == 2:
            x, q_next = out
        else:
            raise self._bad_out()
        try:
            code = tick.step(q, t, self.dt, x, q_next)
        except TypeError:  # not an array at all (None, a string): the binding's own error, unhelpful
            code = -1
        if code < 0:  # an array that is not float64 C-contiguous of its size
            q = self.robot._check_q(q)
            if out is not None and not self._out_ok(out):
                raise self._bad_out()
            code = tick.step(np.ascontiguousarray(q), t, self.dt, x, q_next)
        codes = tick.module.TICK
        if code >= codes["BAD_GAIN"]:
            self._refuse(tick, code, q)
        self.t = t
        numbers = list(tick.core.level_numbers)
        status, info = {k: "optimal" for k in numbers}, {}
        if code != codes["OK"]:
            info = tick.core.info()
            exc = self._failure(code, codes, info)
            if self.on_failure == "raise":
                raise exc
            level = min(info["failed_level"], len(numbers)) if code == codes["LEVEL_FAILED"] else 1
            if code == codes["INFEASIBLE_HARD"]:
                log.warning("t = %.4f s: %s; holding the configuration (q̇ = 0)", self.t, exc)
                status = {k: "failed" for k in numbers}
            else:
                log.warning("%s; returning the solution through level %d", exc, level - 1)
                status = {k: ("optimal" if i < level - 1 else "failed" if i == level - 1 else "not solved")
                          for i, k in enumerate(numbers)}
                log.warning("t = %.4f s: level status %s", self.t, status)
            info["error"] = str(exc)
        self.robot._moved_to(q)
        self._last = (numbers, None, status, info, {"tick": time.perf_counter() - t0, "total": time.perf_counter() - t0})
        self._report = self._light = None
        self._ticked = True
        self.qdot = x.copy() if out is None else x
        if out is not None:
            return out
        return self.qdot, q_next.copy()

    def _out_ok(self, out) -> bool:
        """Whether ``out`` is (qdot, q_next): float64 C-contiguous arrays of shapes (nv,) and (nq,)."""
        return isinstance(out, (tuple, list)) and len(out) == 2 and all(
            isinstance(a, np.ndarray) and a.dtype == float and a.flags.c_contiguous and a.flags.writeable
            and a.shape == (n,) for a, n in zip(out, (self.robot.nv, self.robot.nq)))

    def _bad_out(self) -> InvalidInput:
        return InvalidInput(f"out must be a tuple (qdot, q_next) of writeable float64 arrays of shapes "
                            f"({self.robot.nv},) and ({self.robot.nq},)")

    @staticmethod
    def _failure(code: int, codes: dict, info: dict):
        if code == codes["INFEASIBLE_HARD"]:
            return InfeasibleHardConstraints(f"the hard rows admit no solution (native: {info['message']})")
        if code == codes["LEVEL_FAILED"]:
            return NoSolutionFound(info["failed_level"], "native", info["message"])
        return NoSolutionFound(1, "native", info["message"])  # a breakdown the core caught

    def _refuse(self, tick, code: int, q) -> None:
        """The tick refused its input (nothing changed): the error names the term or the joint vector."""
        codes = tick.module.TICK
        if code == codes["BAD_Q"]:
            self.robot._check_q(q)  # raises, naming the entries
        term = tick.plan_terms[tick.core.bad_term]
        if code == codes["TERM_FAILED"]:
            raise InvalidInput(term._failure_message(term._native.failure))
        if code == codes["BAD_GAIN"]:
            raise gain_error(term, self.dt)
        refuse_bad_rows(term, *term._last_rows())
        raise InvalidInput(f"{term.name}: its rows were refused this tick")  # pragma: no cover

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

    def report(self, residuals: bool = True) -> Report:
        """The last tick's report: per-term errors with units and residuals, level costs, timings [s].

        ``residuals=False`` leaves each term's residual NaN: about half the cost of a report (each
        term's rows are read back for it), for a caller that shows only the errors (the viewer's table,
        trajectory.npz). A report with residuals, once made for a tick, serves both.
        """
        if not self._ticked:
            raise InvalidInput("no tick yet: call step(q) first")
        if not residuals and self._report is None:
            if self._light is None:
                self._light = self._make_report(residuals=False)
            return self._light
        if self._report is None:
            self._report = self._make_report(residuals=True)
        return self._report

    def _make_report(self, residuals: bool) -> Report:
        """A new report of the last tick (``residuals``: each term's, else NaN)."""
        numbers, x, status, info, timings = self._last
        if x is None:  # the compiled tick: its command, and the core's figures and costs (a failed tick: none)
            x = self.qdot
            core = self._tick.core.info()
            c = core.pop("costs")
            info = {**core, **info}
            ok = "error" not in info and len(c) == len(numbers)
            costs = {k: float(v) if ok else 0.0 for k, v in zip(numbers, c if ok else numbers)}
        else:
            levels = info.get("levels")
            costs = ({k: lvl.cost(x) for k, lvl in zip(numbers, levels)} if levels is not None
                     else {k: 0.0 for k in numbers})
        terms = []
        for term in self.stack.tasks() + self.stack.constraints():
            if not term.active:
                continue
            terms.append(TermReport(term.name, term.describe(), self.stack.level_of(term.name),
                                    self.stack.weight(term.name), term.errors(),
                                    _residual(term, x) if residuals else float("nan")))
        return Report(self.t, self.solver.backend.name, terms, costs, status, timings,
                      {k: v for k, v in info.items() if k != "levels"})
