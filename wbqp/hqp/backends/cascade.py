"""Kanoun's cascade with any qpsolvers solver as the per-level QP (backends ``cascade-<solver>``).

The cascade of :mod:`.nullspace` (freezing by elimination, violated rows frozen as
equalities, polishing on the active set), with two differences that make it the
generic baseline: every level is solved as a QP (no least-squares fast path), and each
QP goes through ``qpsolvers.solve_problem`` with the named solver — a new solver object
every call, with accurate settings per solver (:mod:`wbqp.hqp.engines`).

Why not the textbook form, every frozen row kept as a constraint on the full x? Measured
on the random families of ``tests/test_hqp.py`` (200 each), that form failed at 1e-10
accuracy on up to 187 of 200 saturated-bounds instances (quadprog, daqp: the frozen
equality rows become dependent; proxqp, clarabel: no convergence on the thin frozen
bands). Elimination is the sound remedy the problem statement names; with it every
solver below passes.

``cascade-osqp``: OSQP is a first-order method and cannot reach 1e-10; it runs at 1e-8
and its active set is what polishing starts from, so it is the least accurate of them.
"""

from __future__ import annotations

from ..engines import QpsolversEngine
from .nullspace import NullspaceBackend


class CascadeBackend(NullspaceBackend):
    def __init__(self, solver: str, regularization: float = 1e-8, **options):
        super().__init__(qp=QpsolversEngine(solver, regularization=regularization, **options), fast_path=False)
        self.solver = solver
        self.name = f"cascade-{solver}"
