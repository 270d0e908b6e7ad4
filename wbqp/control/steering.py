"""ICR steering: each wheel's rolling direction from a desired planar twist (report §3.2, eq. 27–29).

Everything here is planar and in the pelvis (robot) frame: x forward, y left, angles about
the ground normal (+z), counter-clockwise, in rad. A twist is (v_x, v_y, ω) [m/s, m/s, rad/s],
the pelvis's desired velocity in its own heading frame (v = R(φ)ᵀ ṗ_world, which is how
eq. 27–28 rotate the world velocity by the heading φ).

**Rigid-body velocity of a wheel.** A contact point p_i = (x_i, y_i) of a body moving with
the twist has the velocity

    v_i = (v_x − ω·y_i,  v_y + ω·x_i)                               (ω ẑ × p_i added to v)

and its wheel rolls without slip only if it points along v_i: β_i = atan2(v_i,y, v_i,x). That
is eq. 28, *with the sign of the report's y_ci·φ̇ term corrected*: the report prints
"cos φ ẋ + sin φ ẏ + y_ci φ̇" in the denominator; the x-velocity of a point at y_i on a body
turning at φ̇ is v_x − φ̇·y_i (with "+", a pure rotation would steer the front-left and
rear-right wheels radially instead of tangentially — ``tests/test_control_steering.py``).

**ICR form (eq. 27).** With ω ≠ 0 the body turns about its instantaneous centre of rotation
ICR = (−v_y/ω, v_x/ω) (eq. 27 after the rotation by φ), and every wheel is perpendicular
to its radius from the ICR: β_i = atan2(ω·(x_i − x_ICR), −ω·(y_i − y_ICR)). This is the
same direction as eq. 28, computed from the ICR; :func:`steering_angles` uses it while the
ICR is within ``ICR_MAX`` of the pelvis and eq. 28 beyond (φ̇ → 0, the ICR goes to
infinity), so the result is continuous through straight driving.

**Eq. 29 and the wheel-position regulation.** While the support polygon changes, a wheel
moves relative to the pelvis with ṗ_i,rel, and its ground velocity is v_i + ṗ_i,rel. The
report closes this with a regulation of the wheel positions: ṗ_i,rel = K_w (p_i,ref − p_i),
so tracking errors that would otherwise accumulate (the polygon drifting) are steered out.
:func:`steering_angles` takes that velocity as ``relative_velocity``.

**β or β + π.** A wheel rolling along β can as well roll backwards along β + π. Of the
candidates β + kπ inside ``limits`` the one nearest ``current`` (β itself if no current angle
is given) is returned: the steering joint turns least and stays in range; with no candidate
in range, the one nearest to the range.
**Dead-zone.** Where a wheel's speed is at or below ``dead_zone`` [m/s] (default 0: only a
wheel exactly at the ICR) its direction is undefined; its angle then holds at ``current``
(0, straight ahead, if no current angle is given). The Steering task uses 0.01 m/s.

Written here rather than taken from a library: the geometry is a few lines, and the known
steering libraries (ROS 2 ``steering_controllers_library``) are C++ controllers for fixed
wheel layouts that do not take a moving footprint or joint-limit-aware flips. The
computation itself is the compiled core's (``steering_angles`` in wbqp/cpp/terms.cpp, which
the Steering task runs every tick); this module checks the arguments and calls it.
"""

from __future__ import annotations

import numpy as np

from .. import native
from ..errors import InvalidInput
from ..terms import finite_array, finite_float

#: m: beyond this ICR distance from the pelvis, eq. 28 is used instead of the ICR form (eq. 27).
ICR_MAX = 1.0e3  # the compiled steering_angles uses the same bound (kIcrMax, wbqp/cpp/terms.cpp)


def wrap(angle):
    """Angle(s) wrapped to [−π, π) [rad]."""
    return (np.asarray(angle, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi


def icr(twist) -> np.ndarray | None:
    """The instantaneous centre of rotation (2,) [m, pelvis frame] of ``twist`` (eq. 27); None if ω = 0."""
    vx, vy, w = _twist(twist)
    if w == 0.0:
        return None
    return np.array([-vy / w, vx / w])


def wheel_velocities(twist, contact_points_xy, relative_velocity=None) -> np.ndarray:
    """The ground velocity (n, 2) [m/s, pelvis frame] of each contact point: eq. 28's rigid-body part + ṗ_rel."""
    vx, vy, w = _twist(twist)
    p = _points(contact_points_xy)
    v = np.column_stack([vx - w * p[:, 1], vy + w * p[:, 0]])
    if relative_velocity is not None:
        v += finite_array(relative_velocity, "relative_velocity", (p.shape,))
    return v


def steering_angles(twist, contact_points_xy, current=None, limits=None, *, relative_velocity=None,
                    dead_zone: float = 0.0) -> np.ndarray:
    """Each wheel's rolling-direction angle (n,) [rad, about the ground normal, pelvis frame].

    ``twist`` = (v_x, v_y, ω) [m/s, m/s, rad/s] and ``contact_points_xy`` (n, 2) [m], both in
    the pelvis frame. ``current`` (n,) [rad]: the wheels' present angles, used to choose
    between β and β + π and held inside the dead-zone. ``limits`` (n, 2) [rad]: the reachable
    angle range of each wheel (from its steering joint's limits), or None for no limit.
    ``relative_velocity`` (n, 2) [m/s]: each wheel's velocity relative to the pelvis (eq. 29,
    the wheel-position regulation). ``dead_zone`` [m/s] (default 0): at or below this wheel
    speed the angle holds. Without ``current`` every angle is taken on the branch of the
    body's direction of travel, atan2(v_y, v_x) (0 when v = 0): a pure translation gives
    exactly atan2(v_y, v_x) for every wheel, backwards included.
    See the module docstring for the equations.
    """
    vx, vy, w = _twist(twist)
    p = _points(contact_points_xy)
    n = p.shape[0]
    dead_zone = finite_float(dead_zone, "dead_zone", low=0.0)
    cur = None if current is None else finite_array(current, "current", ((n,),))
    lim = None if limits is None else finite_array(limits, "limits", ((n, 2),))
    if lim is not None and np.any(lim[:, 0] > lim[:, 1]):
        raise InvalidInput(f"limits must be (lower, upper) pairs with lower ≤ upper, got {lim.tolist()}")

    rel = None if relative_velocity is None else finite_array(relative_velocity, "relative_velocity", ((n, 2),))
    return native.module().steering_angles(np.array([vx, vy, w]), p, _EMPTY2 if rel is None else rel,
                                           _EMPTY if cur is None else cur, _EMPTY2 if lim is None else lim,
                                           dead_zone)


_EMPTY, _EMPTY2 = np.zeros(0), np.zeros((0, 2))


def _twist(twist) -> tuple[float, float, float]:
    t = finite_array(twist, "twist", ((3,),))
    return float(t[0]), float(t[1]), float(t[2])


def _points(points) -> np.ndarray:
    try:
        shape = np.shape(points)
    except ValueError:  # ragged
        shape = None
    if shape is None or len(shape) != 2 or shape[1] != 2:
        raise InvalidInput(f"contact_points_xy must have shape (n, 2) [m, pelvis frame], got {points!r}")
    return finite_array(points, "contact_points_xy", (shape,))
