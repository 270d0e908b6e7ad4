"""The native backend (``native``, the default): the hierarchy solved in C++ (``wbqp._core``).

The same problem, metric and guarantees as the exact Python backends (docs/hqp.md): strict
priorities, levels with equality and inequality rows and weights, hard rows, damping, step
limits and the singular-value filter per level, the minimum-norm x of the last optimal set. The method, in
``wbqp/cpp/hqp.hpp``:

* a cascade in a shrinking orthonormal basis x = x₀ + Z y, each level's block factored by
  column-pivoted Householder QR only in the coordinates the levels above left free (no
  SVD, no products of projectors); the first equality levels that fit in the free
  coordinates are taken as one block;
* a level whose least-squares point keeps every inequality is done with that QR;
* any other level is a QP in (y, s), s the slacks of its inequality rows, solved exactly by
  a primal active-set method in the nullspace of its working set, warm-started from the
  working set the same level ended with on the previous call (a controller's hierarchies
  change little from tick to tick);
* inequality rows are normalised to unit norm, so the tolerances scale with the rows.

Deterministic: the same input gives bitwise the same x; no path is chosen by time (the one
choice, made when the backend is built, of the AVX2 build or the baseline one depends on the
CPU: see :func:`load_core`). The workspace is allocated on the first call and when sizes
grow, never in a steady state.
Non-finite input is refused in Python (:class:`wbqp.hqp.Level`) before it reaches C++.
"""

from __future__ import annotations

import os

import numpy as np

from ...errors import InvalidInput
from ..problem import InfeasibleHardConstraints, Level, NoSolutionFound
from .base import Backend

CORE_CHOICES = ("auto", "baseline", "avx2")

try:
    from ... import _core
except ImportError as exc:  # pragma: no cover - a broken install
    _core = None
    _IMPORT_ERROR = exc


def load_core(choice: str | None = None):
    """The compiled core to use: ``wbqp._core_avx2`` (AVX2 + FMA) on a CPU that has them, else
    ``wbqp._core`` (any x86-64). ``choice`` (default: the environment variable ``WBQP_CORE``, else
    ``"auto"``): ``"baseline"`` forces ``_core``, ``"avx2"`` requires ``_core_avx2``.

    The choice depends on the CPU only, never on time, so a machine always runs the same code:
    bitwise the same x for the same input. The two builds agree to round-off (FMA rounds once
    where SSE2 rounds twice), not bitwise.
    """
    source = "the option core" if choice is not None else "WBQP_CORE"
    choice = os.environ.get("WBQP_CORE", "auto") if choice is None else choice
    if choice not in CORE_CHOICES:
        raise InvalidInput(f"{source}={choice!r} is not a build of the native core; valid: {list(CORE_CHOICES)}")
    if _core is None:  # pragma: no cover
        raise InvalidInput(f"the native core wbqp._core is not built in this install ({_IMPORT_ERROR}); "
                           "reinstall with `pip install -e .` (it needs a C++ compiler)")
    if choice == "baseline" or (choice == "auto" and not _core.cpu_has_avx2_fma()):
        return _core
    try:
        from ... import _core_avx2
    except ImportError as exc:
        if choice == "avx2":
            raise InvalidInput(f"{source}='avx2', but wbqp._core_avx2 is not in this install ({exc}); "
                               "it is built on x86-64 with a compiler that takes -mavx2 -mfma") from None
        return _core
    if not _core.cpu_has_avx2_fma():
        raise InvalidInput(f"{source}='avx2', but this CPU lacks AVX2 or FMA; use 'auto' or 'baseline'")
    return _core_avx2


def _c(a):
    return None if a is None else np.ascontiguousarray(a, dtype=float)


def _view(lvl: Level):
    """The level's arrays as they are (a Level holds float64 arrays, nearly always C-contiguous)."""
    return (lvl.A, lvl.b, lvl.C, lvl.lower, lvl.upper, lvl.weights, lvl.damping, lvl.step_limit,
            lvl.singular_threshold, lvl.singular_damping, lvl.singular_step)


def _pack(lvl: Level):
    """The level's arrays as float64 C-contiguous copies where they are not."""
    return (_c(lvl.A), _c(lvl.b), _c(lvl.C), _c(lvl.lower), _c(lvl.upper), _c(lvl.weights),
            float(lvl.damping), float(lvl.step_limit), float(lvl.singular_threshold), float(lvl.singular_damping),
            float(lvl.singular_step))


class NativeBackend(Backend):
    """Backend ``native``: the compiled core's hierarchy solver, kept between calls.

    Options (tolerances on unit-norm rows): ``rank_tol`` (1e-9, relative to the level's
    largest pivot), ``feas_tol`` (1e-10·(1 + |bound|)), ``violated_tol`` (1e-9: a level row
    violated by more than that at its optimum keeps its value), ``hard_tol`` (1e-9: hard rows
    violated beyond it are infeasible), ``max_iter_factor`` (6: active-set iterations per
    level at most 6·(variables + rows) + 20; beyond, the level fails with NoSolutionFound).
    ``core``: which build, as for :func:`load_core` (default: the environment's ``WBQP_CORE``,
    else ``"auto"``); ``self.module`` is the one in use.
    """

    name = "native"

    def __init__(self, core: str | None = None, **options):
        self.module = load_core(core)
        settings = self.module.Settings()
        for key, value in options.items():
            if not hasattr(settings, key):
                valid = ["core", "rank_tol", "feas_tol", "violated_tol", "hard_tol", "max_iter_factor"]
                raise InvalidInput(f"unknown option {key!r} for backend 'native'; valid: {valid}")
            setattr(settings, key, value)
        self.core = self.module.HierarchySolver(settings)

    def reset(self) -> None:
        """Forget the kept active sets: the next solve starts cold."""
        self.core.reset()

    def solve(self, levels: list[Level], hard: Level | None, n: int):
        """(x, status, info); ``info`` from the core: ``iterations``, ``qp_levels``, ``minimum_norm``,
        ``path``, ``costs`` (p,) f_k(x), ``hard_violation`` and ``checked`` (x is finite and keeps
        the hard rows on their scaled tolerance: :class:`Solver` checks nothing again)."""
        try:
            try:  # the arrays as they are; the core reads them in place (~0.1 µs each)
                out = self.core.solve(n, None if hard is None else _view(hard), [_view(lvl) for lvl in levels])
            except TypeError:  # an array that is not float64 C-contiguous (a strided view): copies
                out = self.core.solve(n, None if hard is None else _pack(hard), [_pack(lvl) for lvl in levels])
        except (RuntimeError, ValueError, TypeError) as exc:  # a contract the Python side missed
            raise NoSolutionFound(1, self.name, f"the native core refused the data: {exc}") from None
        code, x, info, failed, partial, message = out
        if code:
            if code == self.module.INFEASIBLE_HARD:
                raise InfeasibleHardConstraints(f"the hard rows admit no solution (native: {message})")
            if code == self.module.LEVEL_FAILED:
                raise NoSolutionFound(failed, self.name, message, partial=partial)
            # NON_FINITE: a numerical breakdown the core caught, at no level it can name (partial: x = 0)
            raise NoSolutionFound(1, self.name, message)
        return x, ["optimal"] * len(levels), info
