"""The centralised controller (report §2.3, Fig. 2) and the wheeled-motion steering (§3.2).

* :func:`gravity_compensation` — τ_g by QR of the contact Jacobian (eq. 9–12), or by a
  contact-force distribution QP for comparison;
* :func:`motor_reference` — θ_d = q_d + K_t⁻¹ τ_g for series-elastic joints (eq. 13–15);
* :func:`steering_angles` — each wheel's rolling direction from a desired planar twist,
  by the ICR (eq. 27–29, the sign of eq. 28 corrected).

See ``docs/gravity-compensation.md`` and ``docs/wheeled.md``.
"""

from .gravity import GravityCompensation, PointContact, gravity_compensation
from .sea import SeriesElastic, actuated_positions, motor_reference
from .steering import icr, steering_angles, wheel_velocities, wrap

__all__ = ["GravityCompensation", "PointContact", "SeriesElastic", "actuated_positions", "gravity_compensation",
           "icr", "motor_reference", "steering_angles", "wheel_velocities", "wrap"]
