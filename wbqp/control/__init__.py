"""The centralised controller (report §2.3, Fig. 2): gravity compensation and series elasticity.

* :func:`gravity_compensation` — τ_g by QR of the contact Jacobian (eq. 9–12), or by a
  contact-force distribution QP for comparison;
* :func:`motor_reference` — θ_d = q_d + K_t⁻¹ τ_g for series-elastic joints (eq. 13–15).

See ``docs/gravity-compensation.md``.
"""

from .gravity import GravityCompensation, PointContact, gravity_compensation
from .sea import SeriesElastic, actuated_positions, motor_reference

__all__ = ["GravityCompensation", "PointContact", "SeriesElastic", "actuated_positions", "gravity_compensation",
           "motor_reference"]
