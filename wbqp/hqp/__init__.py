"""Strict-priority hierarchies of least-squares levels with inequalities (matrix level only).

See ``docs/hqp.md`` for the problem solved, the freezing rule and each backend's metric.
"""

from .problem import InfeasibleHardConstraints, Level, NoSolutionFound, Solution
from .solver import Solver, backends, solve

__all__ = ["InfeasibleHardConstraints", "Level", "NoSolutionFound", "Solution", "Solver", "backends", "solve"]
