"""Pelvis: the floating base's pose (report eq. 22–23).

The report writes the pelvis position and orientation Jacobians as selections of the
floating-base velocity, J_p = [I 0 0], J_q = [0 I 0] (eq. 22–23), with the base velocity
in world axes. Pinocchio's free-flyer velocity is in the base's own axes (R the base
rotation), so here the position rows read [R 0 0] and the orientation rows E·[0 R 0], with
E = ½(w_e I + [e_o]×) the rate map of the quaternion error (½R at zero error): the same
constraints on the motion, scaled so that the gain is the decay rate of the error itself
(this scaling matters only when the rows are weighted against others in one level).
This is a :class:`~wbqp.tasks.frame.Frame` task on the root link: errors, units, targets and
feed-forwards are those of Frame (position m; orientation the quaternion vector part, eq. 19).
"""

from __future__ import annotations

from collections.abc import Sequence

import pinocchio as pin

from ..errors import InvalidInput
from ..terms import register
from .frame import Frame


def root_link(robot) -> str:
    """The link carried by the free-flyer (the robot description's root, else the first body frame of joint 1)."""
    if not robot.floating:
        raise InvalidInput(f"robot {robot.name!r} has a fixed base: a Pelvis task needs a floating base (load_robot(..., floating=True))")
    desc = getattr(robot, "description", None)
    if desc is not None and getattr(desc, "root", None):
        return desc.root
    for f in robot.model.frames:
        if f.parentJoint == 1 and f.type == pin.FrameType.BODY:
            return f.name
    raise InvalidInput(f"robot {robot.name!r}: no body frame is attached to the free-flyer")


@register
class Pelvis(Frame):
    """Position and orientation of the floating base, in the world (rows x, y, z, rx, ry, rz)."""

    def __init__(self, robot, name: str | None = "pelvis", *, position: bool = True, orientation: bool = True,
                 gain=1.0, indices: Sequence[int] | None = None, disabled_joints: Sequence[str] | None = None,
                 enabled_joints: Sequence[str] | None = None, active: bool = True):
        super().__init__(robot, root_link(robot), name, base_link="world", position=position, orientation=orientation,
                         gain=gain, indices=indices, disabled_joints=disabled_joints, enabled_joints=enabled_joints,
                         active=active)

    @classmethod
    def examples(cls, robot):
        return [cls(robot), cls(robot, name="pelvis_height_and_orientation", indices=[2, 3, 4, 5])]

    def describe(self) -> str:
        return super().describe().replace("Frame", "Pelvis", 1)
