"""SeaSimulation: CENTAURO in MuJoCo with series-elastic joints and the report's controllers.

One control step (1 kHz, the MuJoCo step; ``SeaSimulation.dt``):

1. the measured link state q (pinocchio order, by joint name) and the motor state θ, θ̇;
2. the **centralised controller** (report Fig. 2), if on: τ_g from the measured q
   (:func:`wbqp.control.gravity_compensation`, eq. 9–12) and θ_d = q_d + K_t⁻¹ τ_g
   (eq. 15); if off, θ_d = q_d — the report's comparison;
3. the **decentralised impedance controller** on each motor: a PID on θ_d,
   τ_m = kp (θ_d − θ) + kd (θ̇_d − θ̇) + ki ∫(θ_d − θ) dt, saturated at the joint's effort
   limit, with gains from the rotor inertia B_m: kp = B_m ω², kd = 2 ζ B_m ω, ki = kp ω_i
   (ω = 2π·``motor_bandwidth_hz``, ζ = ``damping_ratio``, ω_i = 2π·``integral_hz``).
   The integral makes the motor side track θ_d with zero steady error, as the report's
   decentralised controller does (its Fig. 6a: the motor side tracks, the link sags);
4. wheels: velocity servos (the plain scene's), commanded with the wheel rates of v_d
   (``wheel_shape``: the collision shape of the wheels, see :func:`wbqp.sim.scene.sea_mjspec`);
5. one MuJoCo step.
"""

from __future__ import annotations

import numpy as np

from ..control import gravity_compensation
from ..control.sea import SeriesElastic, actuated_positions
from ..errors import InvalidInput
from ..mujoco_map import JointMap
from .scene import build_scene


class SeaSimulation:
    """The robot's SEA scene stepped with the centralised and decentralised controllers (module docstring)."""

    def __init__(self, robot, *, centralised: bool = True, contacts=None, gravity_method: str = "qr",
                 motor_bandwidth_hz: float = 20.0, damping_ratio: float = 1.0, integral_hz: float = 2.0,
                 transmission: SeriesElastic | None = None, wheel_shape: str = "cylinder"):
        import mujoco

        self.robot = robot
        self.centralised = bool(centralised)
        self.contacts = list(robot.wheel_frames if contacts is None else contacts)
        self.gravity_method = gravity_method
        self.sea = transmission or SeriesElastic.from_robot(robot)  # the centralised controller uses the same K_t
        self.scene = build_scene(robot, self.sea, wheel_shape)
        self.model = self.scene.model
        self.data = mujoco.MjData(self.model)
        self.jmap = JointMap(robot, self.model)
        self.dt = float(self.model.opt.timestep)
        names = robot.actuated_joint_names
        self._elastic = np.array([names.index(n) for n in self.scene.joints])  # into actuated order
        self._wheels = np.array([names.index(n) for n in self.scene.wheels], dtype=int)
        self.stiffness = self.sea.stiffness[self._elastic]
        B = self.sea.motor_inertia[self._elastic]
        w, wi = 2 * np.pi * motor_bandwidth_hz, 2 * np.pi * integral_hz
        self.kp, self.kd, self.ki = B * w**2, 2 * damping_ratio * B * w, B * w**2 * wi
        self._effort = np.where(np.isfinite(self.scene.effort), self.scene.effort, np.inf)  # N m
        if np.any(self.kd >= 2 * np.maximum(B, 1e-12) / self.dt):
            raise InvalidInput("motor kd ≥ 2·B_m/dt: the explicit motor PD would be unstable; lower the bandwidth")
        self.reset()

    # ------------------------------------------------------------------ state
    def reset(self, q=None) -> None:
        """Start at ``q`` (default home) at rest, motors pre-loaded if the centralised controller is on."""
        import mujoco

        mujoco.mj_resetDataKeyframe(self.model, self.data, self.model.key("home").id)
        if q is not None:
            self.data.qpos[:] = self.jmap.q_to_mujoco(np.asarray(q, dtype=float))  # motors set below
        q_act = self.link_positions()
        theta = q_act.copy()
        if self.centralised:
            theta += self._tau_g(self.measured_q()) / self.stiffness
        self.data.qpos[self.scene.motor_qpos] = theta
        self._integral = np.zeros(len(self.scene.joints))
        self.theta_d = theta.copy()
        self.q_d_elastic = q_act.copy()
        self.tau_g = np.zeros(len(self.scene.joints))
        mujoco.mj_forward(self.model, self.data)

    def measured_q(self) -> np.ndarray:
        """The link-side configuration (nq,), pinocchio order."""
        return self.jmap.q_from_mujoco(self.data.qpos)

    def link_positions(self) -> np.ndarray:
        """Link-side angles of the elastic joints [rad], ordered as ``scene.joints``."""
        return self.data.qpos[self.scene.link_qpos].copy()

    def motor_positions(self) -> np.ndarray:
        """Motor-side angles θ of the elastic joints [rad], ordered as ``scene.joints``."""
        return self.data.qpos[self.scene.motor_qpos].copy()

    @property
    def time(self) -> float:
        return float(self.data.time)

    def _tau_g(self, q: np.ndarray) -> np.ndarray:
        res = gravity_compensation(self.robot, q, self.contacts, method=self.gravity_method)
        return res.tau[self._elastic]

    # ------------------------------------------------------------------ control
    def step(self, q_d: np.ndarray, v_d: np.ndarray | None = None) -> None:
        """One control step towards the link reference ``q_d`` (nq,) with rates ``v_d`` (nv,) [rad/s]."""
        import mujoco

        qd_act = actuated_positions(self.robot, q_d)
        n_a = len(self.robot.actuated_joint_names)
        vd_act = np.zeros(n_a) if v_d is None else np.asarray(v_d, dtype=float)[self.robot.actuated_v_indices]
        if self.centralised:
            self.tau_g = self._tau_g(self.measured_q())
        else:
            self.tau_g[:] = 0.0
        self.q_d_elastic = qd_act[self._elastic]  # rad, the link references, ordered as scene.joints
        self.theta_d = self.q_d_elastic + self.tau_g / self.stiffness  # eq. 15 (θ_d = q_d when off)
        theta = self.data.qpos[self.scene.motor_qpos]
        theta_dot = self.data.qvel[self.scene.motor_dof]
        e = self.theta_d - theta
        self._integral += e * self.dt
        effort = self._effort
        self._integral = np.clip(self._integral, -effort / np.maximum(self.ki, 1e-12), effort / np.maximum(self.ki, 1e-12))
        tau_m = self.kp * e + self.kd * (vd_act[self._elastic] - theta_dot) + self.ki * self._integral
        self.data.ctrl[self.scene.motor_actuator] = np.clip(tau_m, -effort, effort)
        if self._wheels.size:
            self.data.ctrl[self.scene.wheel_actuator] = vd_act[self._wheels]
        mujoco.mj_step(self.model, self.data)
