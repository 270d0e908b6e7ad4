"""Series-elastic joints (report eq. 13–15): the transmission model and the motor reference.

Each actuated joint is driven through an elastic element (eq. 13–14):

    B_m θ̈ + D_m θ̇ + τ_t = τ_m,     τ_t = K_t (θ − q) + D_t (θ̇ − q̇),

θ the motor position [rad] (joint side), K_t [N m/rad], D_t [N m s/rad], B_m [kg m²], D_m
[N m s/rad] per joint, from the robot's parameter table (``transmission:``, matched by joint
name prefix). In static conditions τ_t = τ_g, so the motor must sit at

    θ_d = q_d + K_t⁻¹ τ_g                                 (eq. 15)

for the link to reach q_d under the gravity torque τ_g (:func:`wbqp.control.gravity_compensation`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import DescriptionError, InvalidInput


@dataclass(frozen=True)
class SeriesElastic:
    """Per-joint transmission figures, ordered as ``robot.actuated_joint_names`` (each (n_a,))."""

    joints: list[str]
    stiffness: np.ndarray  # K_t [N m/rad]
    damping: np.ndarray  # D_t [N m s/rad]
    motor_inertia: np.ndarray  # B_m [kg m²]
    motor_damping: np.ndarray  # D_m [N m s/rad]
    source: str

    @classmethod
    def from_robot(cls, robot) -> SeriesElastic:
        desc = getattr(robot, "description", None)
        if desc is None or not desc.transmissions:
            raise DescriptionError(getattr(robot, "source", None) or "<model>",
                                   "the robot's parameter table has no 'transmission' section (eq. 13-14 figures)",
                                   key="transmission")
        rows = [desc.transmission_for(j) for j in robot.actuated_joint_names]
        return cls(list(robot.actuated_joint_names),
                   np.array([t.stiffness for t in rows]), np.array([t.damping for t in rows]),
                   np.array([t.motor_inertia for t in rows]), np.array([t.motor_damping for t in rows]),
                   desc.transmission_source)


def actuated_positions(robot, q) -> np.ndarray:
    """The actuated joints' angles [rad] (n_a,) from a configuration (nq,) (continuous joints via atan2)."""
    q = np.asarray(q, dtype=float)
    start, continuous = robot._actuated_q
    out = q[start]
    c = start[continuous]
    out[continuous] = np.arctan2(q[c + 1], q[c])
    return out


def motor_reference(q_d, tau_g, robot, transmission: SeriesElastic | None = None) -> np.ndarray:
    """θ_d = q_d + K_t⁻¹ τ_g (eq. 15), (n_a,) [rad], ordered as ``robot.actuated_joint_names``.

    ``q_d``: the desired link positions, a configuration (nq,) or the actuated angles (n_a,);
    ``tau_g``: (n_a,) [N m], or the result of :func:`wbqp.control.gravity_compensation`.
    """
    sea = transmission or SeriesElastic.from_robot(robot)
    n_a = len(robot.actuated_joint_names)
    tau = getattr(tau_g, "tau", tau_g)
    tau = np.asarray(tau, dtype=float)
    q_d = np.asarray(q_d, dtype=float)
    if q_d.shape == (robot.nq,):
        q_d = actuated_positions(robot, q_d)
    if q_d.shape != (n_a,) or tau.shape != (n_a,):
        raise InvalidInput(f"motor_reference: q_d must be ({robot.nq},) or ({n_a},) and tau_g ({n_a},); "
                           f"got {q_d.shape} and {tau.shape}")
    if not (np.isfinite(q_d).all() and np.isfinite(tau).all()):
        raise InvalidInput("motor_reference: q_d and tau_g must be finite")
    return q_d + tau / sea.stiffness
