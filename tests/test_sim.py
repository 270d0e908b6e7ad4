"""The series-elastic MuJoCo scene and the report's centralised/decentralised control (Fig. 2, Fig. 6)."""

from __future__ import annotations

import logging

import mujoco
import numpy as np
import pytest

from wbqp.control import gravity_compensation
from wbqp.control.sea import SeriesElastic, actuated_positions
from wbqp.sim import SeaSimulation
from wbqp.sim.scene import build_scene

log = logging.getLogger(__name__)


def test_the_tendon_is_the_transmission_of_eq_14(robot):
    """With θ − q = δ on one joint, MuJoCo's tendon puts τ_t = K_t δ on the link and −τ_t on the motor."""
    scene = build_scene(robot)
    m = scene.model
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    k = scene.joints.index("knee_pitch_1")
    d.qpos[scene.motor_qpos[k]] += 0.01
    mujoco.mj_forward(m, d)
    K = SeriesElastic.from_robot(robot).stiffness[robot.actuated_joint_names.index("knee_pitch_1")]
    assert d.qfrc_passive[scene.link_dof[k]] == pytest.approx(K * 0.01, rel=1e-9)
    assert d.qfrc_passive[scene.motor_dof[k]] == pytest.approx(-K * 0.01, rel=1e-9)
    assert m.ntendon == len(scene.joints) == len(robot.actuated_joint_names) - len(robot.wheels)


def _hold(robot, centralised: bool, method: str = "qr", seconds: float = 3.0):
    sim = SeaSimulation(robot, centralised=centralised, gravity_method=method)
    q_d = robot.home()
    for _ in range(round(seconds / sim.dt)):
        sim.step(q_d)
    legs = [i for i, n in enumerate(sim.scene.joints) if n.startswith(("hip", "knee", "ankle"))]
    link = sim.link_positions() - actuated_positions(robot, q_d)[sim._elastic]
    motor = sim.motor_positions() - sim.theta_d
    return sim, float(np.abs(link[legs]).max()), float(np.abs(motor[legs]).max())


def test_without_the_centralised_controller_the_link_sags_while_the_motor_tracks(robot):
    """The mechanism of the report's Fig. 6: the decentralised controller drives the motor-side error to
    zero, and gravity deflects the elastic transmission, so the link side has a steady error τ_g / K_t."""
    sim, link, motor = _hold(robot, centralised=False)
    k = sim.scene.joints.index("knee_pitch_1")
    tau_g = gravity_compensation(robot, sim.measured_q(), robot.wheel_frames).tau[sim._elastic]
    log.info("without the centralised controller: legs' link error %.2e rad, motor error %.2e rad", link, motor)
    assert motor < 1e-4 and link > 1e-3
    assert sim.data.qpos[2] > 0.7  # standing
    sag = (sim.link_positions() - actuated_positions(robot, robot.home())[sim._elastic])[k]
    assert np.sign(sag) == -np.sign(tau_g[k]) and abs(sag) > 0.3 * abs(tau_g[k]) / sim.stiffness[k]


def test_with_the_centralised_controller_the_link_holds(robot):
    _, link_off, _ = _hold(robot, centralised=False)
    _, link_qr, motor_qr = _hold(robot, centralised=True)
    _, link_fd, _ = _hold(robot, centralised=True, method="force-distribution")
    log.info("legs' link error: off %.2e, QR %.2e, force-distribution %.2e rad", link_off, link_qr, link_fd)
    assert motor_qr < 1e-4
    assert link_qr * 2 < link_off  # eq. 12's torques assume internal forces MuJoCo's contacts do not carry
    assert link_fd * 20 < link_off


def test_reset_at_a_configuration_preloads_the_motors(robot):
    sim = SeaSimulation(robot, centralised=True)
    q = robot.home()
    q[robot.q_index("knee_pitch_1")] += 0.1
    sim.reset(q)
    k = sim.scene.joints.index("knee_pitch_1")
    assert sim.link_positions()[k] == pytest.approx(q[robot.q_index("knee_pitch_1")][0])
    deflection = sim.motor_positions() - sim.link_positions()
    tau_g = gravity_compensation(robot, sim.measured_q(), robot.wheel_frames).tau[sim._elastic]
    np.testing.assert_allclose(deflection, tau_g / sim.stiffness, atol=1e-12)
