"""Constraint types, one per module; each registers itself by class name for stack files.

=======================  =====================================================  ==========
type                     what it keeps                                          report
=======================  =====================================================  ==========
``Contact``              wheels fixed on the ground (equality rows)             eq. 4–7
``RollingContact``       wheels rolling without slip (spin and steering free)   eq. 5–8
``PointContact``         a point of any frame held on the ground (a foot)       eq. 6–8
``SurfaceContact``       a sole held flat on the ground (6 rows, its polygon)   eq. 6–8
``Camber``               wheel spin axes parallel to the ground                 §3.2
``JointPositionLimits``  joint positions in range (velocity-level inequality)   —
``JointVelocityLimits``  joint velocities in range                              —
``CoMSupportPolygon``    the CoM's ground projection inside the support hull    §2.5
=======================  =====================================================  ==========

Any of them can be a hard constraint of a :class:`wbqp.Stack` (held at every level) or sit
in a priority level (then minimised in least squares: for an inequality, its violation).
"""

from .base import Constraint
from .camber import Camber
from .contact import Contact
from .joint_limits import JointPositionLimits, JointVelocityLimits
from .point_contact import PointContact
from .rolling_contact import RollingContact
from .support_polygon import CoMSupportPolygon
from .surface_contact import SurfaceContact

__all__ = ["Camber", "CoMSupportPolygon", "Constraint", "Contact", "JointPositionLimits", "JointVelocityLimits",
           "PointContact", "RollingContact", "SurfaceContact"]
