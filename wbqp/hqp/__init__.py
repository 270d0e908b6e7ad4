"""Strict-priority hierarchies of least-squares levels with inequalities (matrix level only).

See ``docs/hqp.md`` for the problem solved, the freezing rule and each backend's metric.

Why this is written here: no maintained Python library solves more than two strict levels
with inequalities in the documented metric (pink, mink and placo are weighted; TSID has
two levels; DAQP's native hierarchy uses a row-normalised metric; OpenSoT is C++). The QPs
themselves go to DAQP, proxsuite and the qpsolvers back-ends; only the cascade, its
freezing by elimination and the polishing are ours.
"""

from .problem import InfeasibleHardConstraints, Level, NoSolutionFound, Solution
from .solver import Solver, backends, solve

__all__ = ["InfeasibleHardConstraints", "Level", "NoSolutionFound", "Solution", "Solver", "backends", "solve"]
