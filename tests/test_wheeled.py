"""Wheeled motion in the IK: rolling contacts, camber, the steering task at the eq. 26 singularity."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import wbqp
from wbqp.constraints import Camber, RollingContact
from wbqp.tasks import Pelvis, Posture, Steering

WHEELS = ["j_wheel_1", "j_wheel_2", "j_wheel_3", "j_wheel_4"]


def test_ankle_yaw_is_singular_at_home(robot):
    """Eq. 26: at home the ankle-yaw axis passes vertically through the contact point; its column of J_c vanishes."""
    q = robot.home()
    for w in robot.wheels:
        Jc = robot.contact_jacobian(q, w.wheel)
        assert np.abs(Jc[:, robot.v_index(w.steering_joint)]).max() < 1e-6, w.wheel
        assert np.abs(Jc[:, robot.v_index(w.hip_yaw_joint)]).max() > 0.1


def _steering_stack(robot, **steering):
    """Rolling contacts and camber / the pelvis held and the steering / the posture (the shipped stack's shape)."""
    steer = Steering(robot, **steering)
    posture = Posture(robot, gain=1.0, disabled_joints=WHEELS + [w.steering_joint for w in robot.wheels])
    return steer, wbqp.Stack([[RollingContact(robot), Camber(robot)], [Pelvis(robot, gain=5.0), steer], [posture]])


def test_steering_rate_stays_within_the_limit_at_the_singular_configuration(robot):
    """A quarter-turn steering demand at home: finite, rate-limited commands; the wheels end at 90°."""
    steer, stack = _steering_stack(robot, rate_limit=1.5)
    steer.set_target((0.0, 0.2, 0.0))  # crab left: every wheel to +90°
    ctrl = wbqp.IKController(robot, stack)
    q = robot.home()
    ay = [robot.v_index(w.steering_joint) for w in robot.wheels]
    worst_heading_rate, worst_joint_rate = 0.0, 0.0
    for _ in range(1500):
        robot.update(q)
        qdot, q = ctrl.step(q)
        assert np.all(np.isfinite(qdot))
        worst_heading_rate = max(worst_heading_rate, float(np.abs(steer.A @ qdot).max()))
        worst_joint_rate = max(worst_joint_rate, float(np.abs(qdot[ay]).max()))
    assert worst_heading_rate <= 1.5 + 1e-9
    assert worst_joint_rate <= 1.5 + 1e-6  # only the steering joints move the headings
    assert worst_heading_rate > 1.4  # the limit was reached (a quarter turn takes > 1 s)
    assert np.allclose(steer.heading, np.pi / 2, atol=1e-3)


def test_steering_holds_in_the_dead_zone_and_limits_the_joint_range(robot):
    steer, stack = _steering_stack(robot)
    ctrl = wbqp.IKController(robot, stack)
    q = robot.home()
    for _ in range(50):  # no twist: nothing moves
        qdot, q = ctrl.step(q)
    assert np.allclose(steer.command, 0.0, atol=1e-10)  # the commanded angles hold (home: 4e-12)
    # the free rolling direction picks up round-off: measured 1.4e-4 rad/s, headings 1.6e-6 rad (closing note of #7)
    assert np.abs(qdot).max() < 1e-3 and np.allclose(steer.heading, 0.0, atol=1e-5)
    lim = steer.limits()
    # legs 1, 4: ankle_yaw +0.747 at home, upper limit 2.5384: heading ≥ −(2.5384 − 0.05 − 0.747)
    assert lim[0, 0] == pytest.approx(-(2.5384 - 0.05 - 0.746874), abs=1e-4)


def _driving_forward(robot, v: float):
    """The shipped wheeled stack at home, its pelvis target moving forward at ``v`` [m/s]: (stack, controller, q)."""
    stack = wbqp.load_stack("centauro_wheeled", robot)
    q = robot.home()
    M0 = robot.frame_placement("pelvis", q)
    stack.task("pelvis").set_trajectory(
        lambda t: (pin.SE3(M0.rotation, M0.translation + [v * t, 0.0, 0.0]), np.array([v, 0, 0, 0, 0, 0])))
    return stack, wbqp.IKController(robot, stack), q


def test_rolling_drive_spins_the_wheels_without_slip(robot):
    """Pelvis forward at 0.3 m/s on rolling contacts: spin rates = forward_sign·v/r, rim points still, camber 0."""
    v = 0.3
    stack, ctrl, q = _driving_forward(robot, v)
    for _ in range(500):
        qdot, q_next = ctrl.step(q)
        for w in robot.wheels:
            assert np.abs(robot.contact_jacobian(q, w.wheel)[:2] @ qdot).max() < 1e-9
        q = q_next
    for w in robot.wheels:
        assert qdot[robot.v_index(w.spin_joint)] == pytest.approx(w.forward_sign * v / robot.wheel_radius, rel=1e-3)
    assert robot.frame_placement("pelvis", q).translation[0] == pytest.approx(0.15, abs=1e-4)
    assert abs(stack.task("camber").error).max() < 1e-6  # explicit-Euler drift only (about 2e-8 rad)


def test_steering_twist_source_is_checked(robot):
    steer = Steering(robot, twist_from="base")
    stack = wbqp.Stack([[RollingContact(robot)], [steer]])
    with pytest.raises(wbqp.InvalidInput, match="no term 'base'"):
        wbqp.IKController(robot, stack).step(robot.home())
    with pytest.raises(wbqp.InvalidInput, match="twist_from"):
        steer.set_target((0.1, 0.0, 0.0))
    with pytest.raises(wbqp.InvalidInput, match="rate_limit"):
        Steering(robot, rate_limit=0.0)


def test_reshaping_the_footprint_while_driving(robot):
    """§3.2: the footprint task's new target (each wheel 5 cm further out) is reached while the pelvis drives on at 0.2 m/s."""
    v = 0.2
    stack, ctrl, q = _driving_forward(robot, v)
    foot = stack.task("footprint")
    for k in range(6000):
        if k == 500:
            wider = foot.target.reshape(-1, 2) * [1.0, 1.0 + 0.05 / 0.35]  # each wheel 5 cm further out
            foot.set_target(wider)
        q_prev = q
        qdot, q = ctrl.step(q)
    assert np.abs(foot.error).max() < 5e-3, foot.error  # the polygon was reshaped ...
    assert np.abs(stack.task("pelvis").error[:3]).max() < 1e-2  # ... while the pelvis kept its path
    assert np.abs(stack.task("steering").heading).max() < 0.05  # and the wheels steered back straight
    for w in robot.wheels:
        assert np.abs(robot.contact_jacobian(q_prev, w.wheel)[:2] @ qdot).max() < 1e-9  # not slipping
