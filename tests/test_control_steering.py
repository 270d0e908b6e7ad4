"""ICR steering geometry (report eq. 27–28): the physics decides, not the printed formula."""

from __future__ import annotations

import numpy as np
import pytest

import wbqp
from wbqp.control import icr, steering_angles, wheel_velocities, wrap

# CENTAURO's contact points at home, pelvis frame (FACTS.md), and a skewed layout
HOME = np.array([[0.34942, 0.34977], [0.34942, -0.34977], [-0.34942, 0.34977], [-0.34942, -0.34977]])
SKEWED = np.array([[0.5, 0.2], [0.3, -0.45], [-0.4, 0.35], [-0.2, -0.3]])


def _dirs(beta):
    return np.column_stack([np.cos(beta), np.sin(beta)])


@pytest.mark.parametrize("points", [HOME, SKEWED])
def test_pure_translation_steers_every_wheel_along_the_velocity(points):
    rng = np.random.default_rng(1)
    for _ in range(50):
        v = rng.normal(size=2)
        beta = steering_angles((v[0], v[1], 0.0), points)
        assert np.allclose(beta, np.arctan2(v[1], v[0]), atol=1e-12)


@pytest.mark.parametrize("omega", [0.3, -1.2])
@pytest.mark.parametrize("points", [HOME, SKEWED])
def test_pure_rotation_puts_every_wheel_tangent_to_its_circle(points, omega):
    d = _dirs(steering_angles((0.0, 0.0, omega), points))
    assert np.abs(np.sum(d * points, axis=1)).max() < 1e-12  # perpendicular to the radius
    # and turning the right way: the rigid-body velocity ω ẑ × p is along the wheel
    v = wheel_velocities((0.0, 0.0, omega), points)
    assert np.all(np.sum(d * v, axis=1) > 0)


def test_the_printed_eq28_steers_the_wheels_off_their_circle():
    """The report's "+ y_ci φ̇" (the sign slip): under a pure rotation the wheels come out radial, not tangent."""
    x, y = HOME[:, 0], HOME[:, 1]
    printed = np.arctan2(x * 1.0, y * 1.0)  # eq. 28 as printed with φ = 0, ẋ = ẏ = 0, φ̇ = 1
    tangency = np.abs(np.sum(_dirs(printed) * HOME, axis=1)) / np.linalg.norm(HOME, axis=1)
    assert tangency.min() > 0.99  # every wheel of the square footprint radial: |cos| = 1


def test_a_finite_icr_lies_on_every_wheel_axle():
    rng = np.random.default_rng(2)
    for _ in range(50):
        twist = (rng.normal(), rng.normal(), rng.uniform(0.1, 2.0) * rng.choice([-1, 1]))
        c = icr(twist)
        d = _dirs(steering_angles(twist, SKEWED))
        # the axle is the line through p_i perpendicular to the rolling direction
        assert np.abs(np.sum(d * (c - SKEWED), axis=1)).max() < 1e-9


def test_eq27_icr_in_the_world_rotated_by_the_heading():
    """Eq. 27 takes the world velocity and the heading φ; rotating it into the pelvis frame gives icr()."""
    phi, xd, yd, w = 0.7, 0.3, -0.2, 0.4
    eq27 = np.array([(xd * np.sin(phi) - yd * np.cos(phi)) / w, (xd * np.cos(phi) + yd * np.sin(phi)) / w])
    v_body = np.array([np.cos(phi) * xd + np.sin(phi) * yd, -np.sin(phi) * xd + np.cos(phi) * yd])
    assert np.allclose(icr((v_body[0], v_body[1], w)), eq27)


def test_backwards_translation_is_one_angle_for_every_wheel():
    for v in [(-1.0, -0.0), (-1.0, 0.0), (-0.3, 1e-12), (-0.3, -1e-12)]:
        beta = steering_angles((v[0], v[1], 0.0), HOME)
        assert np.all(beta == beta[0]) and beta[0] == pytest.approx(np.arctan2(v[1], v[0]), abs=1e-11)


@pytest.mark.parametrize("v", [(0.4, 0.1), (-1.0, 0.0), (-0.2, -0.3)])
def test_vanishing_yaw_rate_is_continuous_with_translation(v):
    straight = steering_angles((v[0], v[1], 0.0), SKEWED)
    for w in (1e-2, -1e-4, 1e-6, -1e-9, 1e-12):  # the ICR form, then eq. 28 beyond ICR_MAX
        beta = steering_angles((v[0], v[1], w), SKEWED)
        assert np.abs(beta - straight).max() < 5 * abs(w)  # the raw angles, no wrapping


def test_slow_twists_keep_the_geometry_by_default():
    """The dead-zone is off unless asked for: a slow turn still steers every wheel tangent."""
    d = _dirs(steering_angles((0.0, 0.0, 1e-3), HOME))
    assert np.abs(np.sum(d * HOME, axis=1)).max() < 1e-12
    assert np.allclose(steering_angles((5e-4, 5e-4, 0.0), HOME), np.pi / 4)
    assert np.allclose(steering_angles((5e-4, 5e-4, 0.0), HOME, current=np.zeros(4), dead_zone=1e-3), 0.0)


def test_flip_to_beta_plus_pi_stays_in_limits_and_near_the_current_angle():
    pts = HOME[:1]
    # driving backwards: with the current angle at 0 the wheel flips and rolls backwards
    assert steering_angles((-0.3, 0.0, 0.0), pts, current=[0.1])[0] == pytest.approx(0.0)
    assert steering_angles((-0.3, 0.0, 0.0), pts)[0] == pytest.approx(np.pi)  # no current angle: β itself
    # β = 100° is outside [−90°, 90°]: the flip −80° is taken
    b = np.radians(100.0)
    out = steering_angles((np.cos(b), np.sin(b), 0.0), pts, current=[np.radians(80.0)], limits=[[-np.pi / 2, np.pi / 2]])
    assert out[0] == pytest.approx(np.radians(-80.0))
    # neither in range: the candidate nearest the range
    out = steering_angles((0.0, 1.0, 0.0), pts, current=[0.0], limits=[[-0.5, 0.5]])
    assert abs(out[0]) == pytest.approx(np.pi / 2)


def test_dead_zone_holds_the_current_angle():
    # the ICR at wheel 1: it does not move, its angle is undefined and holds
    w = 0.5
    twist = (w * HOME[0, 1], -w * HOME[0, 0], w)  # icr = (−v_y/ω, v_x/ω) = p_1
    assert np.allclose(icr(twist), HOME[0])
    beta = steering_angles(twist, HOME, current=[0.3, 0.0, 0.0, 0.0], dead_zone=1e-3)
    assert beta[0] == 0.3
    assert np.all(np.isfinite(beta))
    assert np.allclose(steering_angles((0.0, 0.0, 0.0), HOME, current=[0.1, 0.2, 0.3, 0.4]), [0.1, 0.2, 0.3, 0.4])


def test_relative_velocity_is_added_eq29():
    rel = np.zeros((4, 2))
    rel[2] = (0.0, 0.2)
    beta = steering_angles((0.2, 0.0, 0.0), HOME, relative_velocity=rel)
    assert beta[2] == pytest.approx(np.pi / 4) and np.allclose(beta[[0, 1, 3]], 0.0)


@pytest.mark.parametrize("call, match", [
    (lambda: steering_angles((0.1, 0.0), HOME), "twist must have shape"),
    (lambda: steering_angles((0.1, 0.0, np.nan), HOME), "non-finite"),
    (lambda: steering_angles((0.1, 0.0, 0.0), HOME[:, 0]), "contact_points_xy must have shape \\(n, 2\\)"),
    (lambda: steering_angles((0.1, 0.0, 0.0), [[1.0, 2.0], [3.0]]), "contact_points_xy must have shape"),
    (lambda: steering_angles((0.1, 0.0, 0.0), HOME, current=[0.0]), "current must have shape \\(4,\\)"),
    (lambda: steering_angles((0.1, 0.0, 0.0), HOME, limits=[[1.0, -1.0]] * 4), "lower ≤ upper"),
    (lambda: steering_angles((0.1, 0.0, 0.0), HOME, dead_zone=-1.0), "dead_zone"),
])
def test_bad_input_is_refused_clearly(call, match):
    with pytest.raises(wbqp.InvalidInput, match=match):
        call()
