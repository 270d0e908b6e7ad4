"""The default backend (``default`` = ``auto``): the fastest exact path for each hierarchy.

1. When no level needs a QP (the loose case), :mod:`.nullspace`'s least-squares fast path
   is the answer — a few QRs, no QP: first the whole hierarchy as one lexicographic
   least-squares problem when no level has inequality rows
   (:meth:`.NullspaceBackend.least_squares`), else level by level.
2. Otherwise two exact paths remain: one native DAQP call (:mod:`.daqp_native`), usable
   when DAQP's hierarchical metric equals the documented one for this hierarchy
   (:func:`.daqp_native.exact_metric`: equality levels, and inequality-only levels with
   w'‖c‖ constant) and accepted only if its x meets the hard rows within ``HARD_CHECK``
   (1e-9; seen at 2.6e-5 on CENTAURO with a joint at its limit); and the :mod:`.nullspace`
   cascade with QPs, always usable.

Which of the two is faster depends on the problem: on random n = 45 hierarchies with 39
saturated bounds DAQP is (``benchmarks/hqp_random.py``), on CENTAURO's pelvis stack with
joints on their limits the cascade is, by about 1.7× (``benchmarks/ik_controller.py``:
DAQP's path equalises a 39-row posture level). So the choice is measured: the backend
keeps each path's last ``WINDOW`` (15) solve times (a DAQP failure counts the time wasted
plus the cascade's) and takes the path with the lower median, trying the other one every
``PROBE_EVERY`` (32) QP calls to keep its figure current. A controller's hierarchies change
little from tick to tick, so the last ticks predict the next one. Every path is exact in
the documented metric; ``info["path"]`` says which one answered.
"""

from __future__ import annotations

import time
from collections import deque

import numpy as np

from ..problem import Level, NoSolutionFound, hard_violation
from .base import Backend
from .daqp_native import DaqpBackend, exact_metric
from .nullspace import NullspaceBackend

HARD_CHECK = 1e-9
PROBE_EVERY = 32
WINDOW = 15  # solve times kept per path; the median of the window is the path's figure


class AutoBackend(Backend):
    name = "auto"

    def __init__(self, **options):
        self.nullspace = NullspaceBackend(**options)
        self.daqp = DaqpBackend()
        self.times = {"daqp": deque(maxlen=WINDOW), "nullspace": deque(maxlen=WINDOW)}  # s, per QP path
        self._qp_calls = 0

    def _record(self, path: str, seconds: float) -> None:
        self.times[path].append(seconds)

    def median_time(self, path: str) -> float | None:
        """The median of the path's recent solve times [s] (None before its first)."""
        return float(np.median(self.times[path])) if self.times[path] else None

    def _choose(self) -> str:
        d, ns = self.median_time("daqp"), self.median_time("nullspace")
        if d is None:
            return "daqp"
        if ns is None:
            return "nullspace"
        self._qp_calls += 1
        faster, slower = ("daqp", "nullspace") if d <= ns else ("nullspace", "daqp")
        return slower if self._qp_calls % PROBE_EVERY == 0 else faster

    def solve(self, levels: list[Level], hard: Level | None, n: int):
        out = self.nullspace.least_squares(levels, hard, n)
        if out is not None:
            return out
        equalities_only = not any(lvl.C is not None and (lvl.w_in > 0).any() for lvl in levels)
        if exact_metric(levels) and self._choose() == "daqp":
            # with equality levels only, the least-squares x just failed: no level-wise fast path either
            out = None if equalities_only else self.nullspace.cascade(levels, hard, n, fast_only=True)
            if out is not None:
                out[2]["path"] = "least-squares"
                return out
            t0 = time.perf_counter()
            try:
                x, status, info = self.daqp.solve(levels, hard, n)
                if hard_violation(hard, x) <= HARD_CHECK:
                    self._record("daqp", time.perf_counter() - t0)
                    info["path"] = "daqp-hierarchical"
                    return x, status, info
            except NoSolutionFound:
                pass
            wasted = time.perf_counter() - t0
            t1 = time.perf_counter()
            x, status, info = self.nullspace.cascade(levels, hard, n)
            self._record("daqp", wasted + time.perf_counter() - t1)
            info["path"] = "nullspace"
            return x, status, info
        t1 = time.perf_counter()  # the cascade tries the least-squares fast path itself, level by level
        x, status, info = self.nullspace.cascade(levels, hard, n)
        self._record("nullspace", time.perf_counter() - t1)
        info["path"] = "nullspace"
        return x, status, info
