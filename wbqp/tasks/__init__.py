"""Task types, one per module; each registers itself by class name for stack files.

=================  ==========================================  ===============
type               what it drives                               report eq.
=================  ==========================================  ===============
``Frame``          a link point's position / orientation        17–19
``Pelvis``         the floating base's pose                     22–23
``CoM``            the centre of mass                           20–21
``WheelFootprint`` the wheel centres' x, y (support polygon)    24–25
``Steering``       wheel headings to the ICR steering angles    26–29
``Posture``        joint positions to a reference               —
``JointVelocity``  joint velocities (regularisation)            —
=================  ==========================================  ===============

The row law and the sign convention are in :mod:`wbqp.tasks.base`; constraints
(contacts, limits, the support polygon) are in :mod:`wbqp.constraints`.
"""

from .base import Task
from .com import CoM
from .frame import Frame
from .joint_velocity import JointVelocity
from .pelvis import Pelvis
from .posture import Posture
from .steering import Steering
from .wheel_footprint import WheelFootprint

__all__ = ["CoM", "Frame", "JointVelocity", "Pelvis", "Posture", "Steering", "Task", "WheelFootprint"]
