"""What every backend implements.

A backend sees only matrices (:class:`wbqp.hqp.Level` objects); it returns x and a
per-level status, or raises :class:`~wbqp.hqp.problem.NoSolutionFound`.
"""

from __future__ import annotations

import numpy as np

from ..problem import Level


class Backend:
    """Base class: ``solve(levels, hard, n)`` → (x, status, info)."""

    name = "base"

    def solve(self, levels: list[Level], hard: Level | None, n: int) -> tuple[np.ndarray, list[str], dict]:
        raise NotImplementedError
