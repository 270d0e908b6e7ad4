"""RollingContact: wheels rolling on the ground without slipping (report §3.1, eq. 5–8).

For each wheel in contact, with n the ground normal (unit, world), T = (t_a, t_b) an
orthonormal basis of the ground plane, r the radius, c the wheel centre and ω the wheel's
angular velocity, the rim's material point at the contact, p_c = c − r·n (eq. 5), moves
with v_c + ω × (−r n) = J_c q̇, J_c = J_v,c + r [n]× J_ω (eq. 6–8,
:meth:`wbqp.RobotModel.contact_jacobian`). Rolling without slip is

    rows ta, tb:  T J_c q̇ = 0                         [m/s]  (no slip, longitudinal and lateral)
    row  n:       nᵀ J_v,c q̇ = K·nᵀ(p_ref − p_c)       [m/s]  (the wheel stays on the ground)

Unlike :class:`~wbqp.constraints.Contact` the contact point is not held: the spin joint is
free and the wheel rolls, carrying the robot (the tangential rows have no position
feedback — on a rolling wheel there is no position to return to). Turning about n
(steering) is free too; keep the camber with :class:`~wbqp.constraints.Camber` (without it
a wheel can also move sideways by tilting, which the tangential rows alone allow).

Only the contact height is fed back, K [1/s] (default 10 1/s): ``p_ref`` is the contact
point taken at the first tick after construction, :meth:`reset` or :meth:`add_wheel`
(only its component along n matters), or set by :meth:`set_target`. Everything else —
wheels online, :meth:`set_normal` — is as for :class:`~wbqp.constraints.Contact`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..terms import register
from .contact import Contact, RollingContactRows


@register
class RollingContact(Contact):
    """Wheels rolling without slip (rows wheel_i.ta, .tb, .n per wheel). Default: every wheel."""

    unit = "m"
    ROWS = RollingContactRows
    has_error = False  # the tangential rows are on q̇ (non-holonomic); tests/test_tasks.py checks the rows

    def __init__(self, robot, name: str | None = "rolling", *, wheels: Sequence[str] | None = None,
                 normal: Sequence[float] = (0.0, 0.0, 1.0), gain=10.0, indices: Sequence[int] | None = None,
                 disabled_joints: Sequence[str] | None = None, enabled_joints: Sequence[str] | None = None,
                 active: bool = True):
        """As :class:`~wbqp.constraints.Contact` (gain [1/s] on the height), named "rolling" by default."""
        super().__init__(robot, name, wheels=wheels, normal=normal, gain=gain, indices=indices,
                         disabled_joints=disabled_joints, enabled_joints=enabled_joints, active=active)

    @classmethod
    def examples(cls, robot):
        return [cls(robot), cls(robot, name="rolling_on_a_slope", wheels=[2, 4], normal=(0.0, 0.1, 1.0))]

    def set_target(self, value, velocity=None) -> None:
        """``value``: points on the ground [m, world], (f, 3) or (3f,), wheels in order; only their height along n is used."""
        super().set_target(value, velocity)

    def contact_points(self) -> np.ndarray:
        """The wheels' contact points now, c − r·n (f, 3) [m, world] (at the robot's current configuration)."""
        r = self.robot.wheel_radius
        return np.array([self.robot.frame_position(w.wheel) - r * self.normal for w in self.wheels]).reshape(-1, 3)

    def errors(self) -> list[tuple[str, float, str]]:
        if not self.wheels or not self._computed:
            return []
        return [("height", float(np.abs(self.error[2::3]).max()), "m")]

    def describe(self) -> str:
        return f"RollingContact({','.join(w.wheel for w in self.wheels)})"
