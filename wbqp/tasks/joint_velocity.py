"""JointVelocity: joint velocities towards a target (default zero) — regularisation.

Rows q̇_j = v_des,j [rad/s] for the selected joints (default all actuated joints). There is
no position error (``has_error`` is False): the gain plays no role. At the bottom of a
stack it picks the least-motion solution among those the higher levels leave.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .. import native
from ..errors import InvalidInput
from ..terms import MAX_VELOCITY, actuated_joints, finite_vector, register
from .base import Task


@register
class JointVelocity(Task):
    """q̇_j = v_des,j for ``joints`` (default every actuated joint); ``set_target(v_des)`` [rad/s]."""

    unit = "rad/s"
    has_error = False

    def __init__(self, robot, name: str | None = "joint_velocity", *, joints: Sequence[str] | None = None,
                 indices: Sequence[int] | None = None, disabled_joints: Sequence[str] | None = None,
                 enabled_joints: Sequence[str] | None = None, active: bool = True):
        self.joints = actuated_joints(robot, joints)
        self.dim = len(self.joints)
        self._native = native.module().JointVelocityTask(robot.nv, [robot.v_index(j) for j in self.joints])
        super().__init__(robot, name, gain=0.0, indices=indices, disabled_joints=disabled_joints,
                         enabled_joints=enabled_joints, active=active)

    def set_target(self, value, velocity=None) -> None:
        """``value``: the joint velocities [rad/s], (dim,) or one per selected row; ``velocity`` must be None."""
        if velocity is not None:
            raise InvalidInput(f"{self.name}: a JointVelocity target is the velocity itself; pass it as value, not velocity")
        self._velocity = self._set_velocity(finite_vector(value, "target", owner=self.name, bound=MAX_VELOCITY, unit="rad/s"))

    def row_labels(self) -> list[str]:
        return list(self.joints)

    def errors(self):
        return []  # no position error; the report gives the rows' residual [rad/s]
