"""What every backend implements.

A backend sees only matrices (:class:`wbqp.hqp.Level` objects); it returns x and a
per-level status, or raises :class:`~wbqp.hqp.problem.NoSolutionFound`.
"""

from __future__ import annotations

import logging

import numpy as np

from ..problem import Level


class Backend:
    """Base class: ``solve(levels, hard, n)`` → (x, status, info)."""

    name = "base"
    #: Whether the backend can damp a level (Level.damping, Level.step_limit); one that cannot refuses such levels.
    damps = True

    def solve(self, levels: list[Level], hard: Level | None, n: int) -> tuple[np.ndarray, list[str], dict]:
        raise NotImplementedError

    def warn_step_limits(self, levels: list[Level]) -> None:
        """For a backend that applies only the constant damping: say once that step limits are ignored."""
        limited = [k + 1 for k, lvl in enumerate(levels) if lvl.step_limit < np.inf]
        if limited and not getattr(self, "_told_step_limit", False):
            logging.getLogger(type(self).__module__).warning(
                "%s: levels %s have a step_limit, which only the cascade backends apply; "
                "their constant damping is applied", self.name, limited)
            self._told_step_limit = True
