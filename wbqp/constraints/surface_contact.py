"""SurfaceContact: a sole held flat on the ground (a humanoid's foot; report eq. 6–8 for a surface).

Six rows: x, y, z [m/s] hold the sole's centre c (the geometry's ``center``) at its anchor and
rx, ry, rz [1/s] the frame's orientation (the bounded quaternion law of
:class:`wbqp.tasks.Frame`): the whole sole stays where it landed, the rigid contact of its
polygon. The polygon's corners [m, frame axes] make the support polygon
(:class:`~wbqp.constraints.CoMSupportPolygon`) and the contact points of gravity compensation.
Anchors and gain: :mod:`wbqp.constraints.frame_contact`.

Whether the sole could also tip (the CoP at its edge) is the support polygon's question, not
these rows': they hold the sole as a rigid contact.
"""

from __future__ import annotations

from collections.abc import Sequence

from ..terms import register
from .frame_contact import FrameContact


@register
class SurfaceContact(FrameContact):
    """Hold ``contact``'s sole on the ground: a robot contact's name (``robot.contacts``) or a frame name.

    A frame name takes the sole's polygon: ``length`` × ``width`` [m] along the frame's x and
    y about ``center`` [m, frame axes] (default the origin), or its corners ``points`` (k, 3)
    or (k, 2) [m, frame axes]. Rows x, y, z, rx, ry, rz.
    """

    unit = "m | 1"
    _surface = True

    def __init__(self, robot, contact: str, name: str | None = None, *, length: float | None = None,
                 width: float | None = None, points: Sequence[Sequence[float]] | None = None,
                 center: Sequence[float] | None = None, gain=10.0, indices: Sequence[int] | None = None,
                 disabled_joints: Sequence[str] | None = None, enabled_joints: Sequence[str] | None = None,
                 active: bool = True):
        self._setup(robot, contact, name, {"length": length, "width": width, "points": points, "center": center},
                    gain, indices, disabled_joints, enabled_joints, active)

    @classmethod
    def examples(cls, robot):
        link = next((f for f in ("ankle2_1", "pelvis") if f in robot.frame_names), robot.frame_names[-1])
        return [cls(robot, link, length=0.2, width=0.1),
                cls(robot, link, name="corners", points=[[0.1, 0.05], [-0.1, 0.05], [0.0, -0.05]], gain=5.0)]
