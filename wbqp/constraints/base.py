"""Constraint: a term whose rows are inequalities on a quantity g(q) (or on q̇ itself).

An inequality constraint keeps ``g(q)`` within bounds by the velocity-level rows

    K·(g_min − g) ≤ C q̇ ≤ K·(g_max − g),     C = ∂g/∂q (ġ = C q̇),

with K in 1/s: approaching a bound, the allowed rate shrinks in proportion to the distance,
so g(t) reaches the bound at most exponentially (time constant 1/K) and, integrated with
a step dt, never crosses it while K·dt ≤ 1 (the controller checks this). Subclasses write
``compute_value`` and ``compute_jacobian`` (checked against finite differences) and the
bounds; constraints that bound q̇ directly set ``has_error = False``.
"""

from __future__ import annotations

import numpy as np

from ..terms import Term, finite_float, key_error


class Constraint(Term):
    """Base of the inequality constraints (see the module docstring)."""

    kind = "constraint"
    unit = ""

    def __init__(self, robot, name: str | None = None, *, gain: float = 20.0, active: bool = True):
        super().__init__(robot, name, active=active)
        self.gain = gain
        self.value = np.zeros(0)
        self._computed = False

    @property
    def gain(self) -> float:
        """K [1/s] of the bounds' approach law."""
        return self._gain

    @gain.setter
    def gain(self, value) -> None:
        g = finite_float(value, "gain", low=0.0)
        if g == 0.0 and type(self).bounds is not Constraint.bounds:
            raise key_error("gain", f"{self.name}: gain must be > 0 1/s (with 0 the bounds would pin g at its current value)")
        self._gain = g
        if self._native is not None:
            self._native.set_gain(g)

    @property
    def value(self) -> np.ndarray:
        """This tick's g(q) (m,), in the constraint's units."""
        return self._native.value if self._native is not None else self._value

    @value.setter
    def value(self, g: np.ndarray) -> None:
        self._value = g

    @property
    def max_gain(self) -> float:
        return self._gain

    def compute_value(self) -> np.ndarray:
        """g(q) (m,) at the robot's current configuration."""
        raise NotImplementedError

    def compute_jacobian(self) -> np.ndarray:
        """C = ∂g/∂q (m, nv)."""
        raise NotImplementedError

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(g_min, g_max) (m,), ±inf where a side is open."""
        raise NotImplementedError

    def compute(self, dt: float, t: float = 0.0) -> None:
        if self._trajectory is not None:
            self._follow(t)
        if self._native is not None:  # a built-in type: its compiled twin writes the rows
            self._native.compute(self.robot.native_kinematics(), dt, t)
            self._raise_failure()
            return
        g = self.compute_value()
        self.value = g
        lo, hi = self.bounds()
        self.C = self.compute_jacobian()
        k = self._gain
        # ±inf bounds stay ±inf (k > 0 for every constraint with bounds; k·(±inf − g) = ±inf)
        self.lower = k * (lo - g)
        self.upper = k * (hi - g)
        self._computed = True

    def margins(self) -> np.ndarray:
        """Distance of g to the nearer bound (m,), negative where a bound is violated."""
        lo, hi = self.bounds()
        return np.minimum(self.value - lo, hi - self.value)

    def errors(self) -> list[tuple[str, float, str]]:
        if not self._computed:
            return []
        m = self.margins()
        return [("min margin", float(m.min()) if m.size else float("inf"), self.unit)]
