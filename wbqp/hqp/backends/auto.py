"""The default backend (``default`` = ``auto``): the fastest exact path for each hierarchy.

1. When no level needs a QP (every level's minimum-norm least-squares solution satisfies
   the inequality set: the loose case), :mod:`.nullspace`'s least-squares fast path is the
   answer — a few QRs, no QP.
2. Otherwise, when DAQP's native hierarchical metric equals the documented one for this
   hierarchy (:func:`.daqp_native.exact_metric`: equality levels, and inequality-only
   levels with w'‖c‖ constant), one native DAQP call (:mod:`.daqp_native`) solves it.
3. Otherwise — or if DAQP fails, or its x violates a hard row by more than
   ``HARD_CHECK`` (1e-9; seen at 2.6e-5 on CENTAURO with a joint at its limit) — the
   :mod:`.nullspace` cascade with QPs.

Every path is exact in the documented metric; the choice is made per call, from the data.
``info["path"]`` says which one answered. When DAQP fails or is rejected, the next
``SKIP_AFTER_DAQP_FAILURE`` calls (50) go straight to step 3: a controller's hierarchies
change little from tick to tick, and on CENTAURO with joints on their limits DAQP failed
on every tick, costing ~0.7 ms each time (``benchmarks/ik_controller.py``).
"""

from __future__ import annotations

from ..problem import Level, NoSolutionFound, hard_violation
from .base import Backend
from .daqp_native import DaqpBackend, exact_metric
from .nullspace import NullspaceBackend

HARD_CHECK = 1e-9
SKIP_AFTER_DAQP_FAILURE = 50


class AutoBackend(Backend):
    name = "auto"

    def __init__(self, **options):
        self.nullspace = NullspaceBackend(**options)
        self.daqp = DaqpBackend()
        self._skip_daqp = 0

    def solve(self, levels: list[Level], hard: Level | None, n: int):
        out = self.nullspace.solve(levels, hard, n, fast_only=True)
        if out is not None:
            out[2]["path"] = "least-squares"
            return out
        if self._skip_daqp > 0:
            self._skip_daqp -= 1
        elif exact_metric(levels):
            try:
                x, status, info = self.daqp.solve(levels, hard, n)
                if hard_violation(hard, x) <= HARD_CHECK:
                    info["path"] = "daqp-hierarchical"
                    return x, status, info
            except NoSolutionFound:
                pass
            self._skip_daqp = SKIP_AFTER_DAQP_FAILURE
        x, status, info = self.nullspace.solve(levels, hard, n)
        info["path"] = "nullspace"
        return x, status, info
