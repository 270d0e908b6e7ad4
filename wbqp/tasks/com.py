"""CoM: the whole-body centre of mass (report eq. 20–21).

e = p_com,des − p_com [m, world], J = J_com = Σ_j (m_j / M)·J_com,j (3, nv), world axes —
the part Jacobians weighted by m_j/M (the report's eq. 21 prints them divided by m_j: a
slip). Pinocchio's ``jacobianCenterOfMass`` computes exactly this sum. The report's
balancing task is the x, y rows (``indices=[0, 1]``); with all three rows the height is
held too. Static balance as an inequality is :class:`wbqp.constraints.CoMSupportPolygon`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .. import native
from ..errors import InvalidInput
from ..terms import MAX_POSITION, MAX_VELOCITY, finite_vector, register
from .base import Task


@register
class CoM(Task):
    """Centre-of-mass position in the world (rows x, y, z). Until :meth:`set_target`, hold the first tick's CoM."""

    dim = 3
    unit = "m"

    def __init__(self, robot, name: str | None = "com", *, gain=1.0, indices: Sequence[int] | None = None,
                 disabled_joints: Sequence[str] | None = None, enabled_joints: Sequence[str] | None = None,
                 active: bool = True):
        self._native = native.module().CoMTask(robot.nv)
        super().__init__(robot, name, gain=gain, indices=indices, disabled_joints=disabled_joints,
                         enabled_joints=enabled_joints, active=active)

    @property
    def target(self) -> np.ndarray | None:
        """The target [m, world] (3,); None until the first tick holds the CoM (NaN: rows held from it)."""
        return self._native.target()

    def set_target(self, value, velocity=None) -> None:
        """``value``: the CoM position [m, world], (3,), or one entry per selected row (x, y for an xy task).

        ``velocity``: its rate [m/s], same shapes. Rows not selected keep their target.
        """
        if type(value) is np.ndarray and value.shape == (3,) and value.dtype == np.float64 and (
                velocity is None or (type(velocity) is np.ndarray and velocity.shape == (3,)
                                     and velocity.dtype == np.float64 and np.abs(velocity).max() <= MAX_VELOCITY)) \
                and self._native.set_target_checked(value):  # the fast path: finite (3,) arrays
            self._velocity = self._set_velocity(None) if velocity is None else velocity.copy()
            return
        v = finite_vector(value, "target", owner=self.name, bound=MAX_POSITION, unit="m")
        if v.shape[0] == 3:
            full = v.copy()
        elif v.shape[0] == self.indices.size:
            full = self.target.copy() if self.target is not None else np.full(3, np.nan)
            full[self.indices] = v
        else:
            raise InvalidInput(f"{self.name}: a CoM target has 3 entries (x, y, z) or {self.indices.size} "
                               f"(the selected rows {self.describe()}), got {v.shape[0]}")
        self._native.set_target(full)  # NaN rows: taken from the next tick's CoM
        self._velocity = self._set_velocity(velocity)

    def row_labels(self) -> list[str]:
        return ["x", "y", "z"]
