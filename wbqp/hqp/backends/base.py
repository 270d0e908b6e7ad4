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
    #: Whether the backend applies the singular-value filter (Level.singular_threshold, Level.singular_damping);
    #: one that does not solves those levels without it and says so once (:meth:`warn_filters`).
    filters = True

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

    def warn_filters(self, levels: list[Level]) -> None:
        """For a backend that does not apply the singular-value filter: say once which levels have it.

        :class:`wbqp.Stack` gives every level the filter by default (``wbqp.stack.DEFAULT_DAMPING``),
        so a stack built without thought of it runs on such a backend as before: exactly.
        """
        filtered = [k + 1 for k, lvl in enumerate(levels) if lvl.filtered]
        if filtered and not getattr(self, "_told_filter", False):
            logging.getLogger(type(self).__module__).info(
                "%s: levels %s have the singular-value filter, which this backend does not apply; they are "
                "solved without it", self.name, filtered)
            self._told_filter = True
