"""PointContact: a point of a frame held on the ground (a quadruped's foot; report eq. 6–8).

Three rows, x, y, z [m/s]: J_v,p q̇ = K·(p_ref − p), p the contact point (``point`` [m, frame
axes], default the frame's origin) in the world, held at its anchor. The frame may turn about
the point (a ball foot rolls); see :mod:`wbqp.constraints.frame_contact` for the anchors and
the gain.
"""

from __future__ import annotations

from collections.abc import Sequence

from ..terms import register
from .frame_contact import FrameContact


@register
class PointContact(FrameContact):
    """Hold ``contact``'s point on the ground: a robot contact's name (``robot.contacts``) or a frame name.

    A frame name takes ``point`` [m, frame axes] (default the origin). Rows x, y, z.
    """

    unit = "m"
    _surface = False

    def __init__(self, robot, contact: str, name: str | None = None, *, point: Sequence[float] | None = None,
                 gain=10.0, indices: Sequence[int] | None = None, disabled_joints: Sequence[str] | None = None,
                 enabled_joints: Sequence[str] | None = None, active: bool = True):
        self._setup(robot, contact, name, {"point": point}, gain, indices, disabled_joints, enabled_joints, active)

    @classmethod
    def examples(cls, robot):
        link = next((f for f in ("ankle2_1", "wheel_1") if f in robot.frame_names), robot.frame_names[-1])
        return [cls(robot, link), cls(robot, link, name="toe", point=(0.05, 0.0, -0.02), gain=5.0)]
