"""Camber: each wheel's spin axis parallel to the ground (report §3.2: camber kept at zero).

With u the unit spin axis of a wheel (world) and n the ground normal, the wheel is upright
(zero camber) when nᵀu = 0; nᵀu = sin γ for a camber angle γ. Per wheel, one row:

    e = 0 − nᵀu  [1 = sin γ],   ė = −J q̇,   J = (u × n)ᵀ J_ω      (d(nᵀu)/dt = nᵀ(ω × u) = (u × n)ᵀω)

with J_ω the wheel link's angular-velocity Jacobian (world axes). Zero camber is what eq. 5
assumes (the contact under the centre, c − r·n) and what makes a rolling wheel's motion
lie along its heading: with :class:`~wbqp.constraints.RollingContact` it is the rolling
constraint of wheeled motion. Usable in a level (usually the top one, with the contacts) or
as a hard constraint. Gain K [1/s], default 10 1/s.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .. import native
from ..tasks import _kinematics as kin
from ..tasks.base import Task
from ..tasks.wheel_footprint import wheel_specs
from ..terms import register


@register
class Camber(Task):
    """Wheel spin axes parallel to the ground (row wheel_i.camber per wheel). Default: every wheel."""

    kind = "constraint"
    unit = "1"

    def __init__(self, robot, name: str | None = "camber", *, wheels: Sequence[str] | None = None,
                 normal: Sequence[float] = (0.0, 0.0, 1.0), gain=10.0, indices: Sequence[int] | None = None,
                 disabled_joints: Sequence[str] | None = None, enabled_joints: Sequence[str] | None = None,
                 active: bool = True):
        self.wheels = wheel_specs(robot, wheels)
        self.dim = len(self.wheels)
        self._fids = [robot.frame_id(w.wheel) for w in self.wheels]
        self._axes = [kin.spin_axis_local(robot, w) for w in self.wheels]
        self.normal = kin.unit_normal(normal)
        self._native = native.module().CamberTask(robot.nv, self._fids, self._axes)
        self._native.set_normal(self.normal)
        super().__init__(robot, name, gain=gain, indices=indices, disabled_joints=disabled_joints,
                         enabled_joints=enabled_joints, active=active)

    @classmethod
    def examples(cls, robot):
        return [cls(robot), cls(robot, name="camber_on_a_slope", wheels=[1, 4], normal=(0.1, -0.1, 1.0))]

    def set_normal(self, normal: Sequence[float]) -> None:
        """The ground normal (3,) in the world (normalised here)."""
        self.normal = kin.unit_normal(normal)
        self._native.set_normal(self.normal)

    def row_labels(self) -> list[str]:
        return [f"{w.wheel}.camber" for w in self.wheels]

    def errors(self) -> list[tuple[str, float, str]]:
        if not self._computed:
            return []
        return [("camber", float(np.arcsin(min(1.0, np.abs(self.error[self.indices]).max()))), "rad")]
