"""WheelFootprint: the wheel centres' x, y — the support polygon (report eq. 24–25).

e = X_des − X [m], X = (x_1, y_1, …, x_f, y_f) the wheel centres in ``base_link`` axes
(the world by default; "pelvis" shapes the polygon relative to the body). J is the true
Jacobian of X; as in eq. 25 the columns of each wheel's steering (ankle-yaw) and driving
(spin) joints are zeroed by default (``zero_steering_and_spin``), so the footprint is
shaped by the legs, and steering and driving stay free for the contacts and the ICR
steering (eq. 27–29). On CENTAURO those columns are zero anyway: the ankle-yaw axis
passes through the wheel centre, which lies on the spin axis.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .. import native
from ..errors import FrameNotFound, InvalidInput
from ..terms import MAX_POSITION, MAX_VELOCITY, echo, finite_array, key_error, register
from .base import Task


def wheel_specs(robot, wheels, key: str = "wheels"):
    """The WheelSpec of each wheel name or leg number in ``wheels`` (None: all)."""
    if not robot.wheels:
        raise InvalidInput(f"robot {robot.name!r} has no wheels in its description")
    if wheels is None:
        return list(robot.wheels)
    if isinstance(wheels, (str, int)):
        wheels = [wheels]
    valid = ", ".join(w.wheel for w in robot.wheels)
    if not isinstance(wheels, (list, tuple)) or not wheels:
        raise key_error(key, f"{key} must be a non-empty list of wheel names or leg numbers ({valid}), or left out "
                        f"for every wheel; got {echo(wheels)}")
    out = []
    for w in wheels:
        try:
            out.append(robot.wheel(w))
        except FrameNotFound as exc:
            exc.key = key
            raise
    if len({s.wheel for s in out}) != len(out):
        raise InvalidInput(f"{key}: a wheel is listed twice: {list(wheels)}")
    return out


@register
class WheelFootprint(Task):
    """x, y of the wheel centres (rows wheel_i.x, wheel_i.y). Until :meth:`set_target`, hold the first tick's."""

    unit = "m"

    def __init__(self, robot, name: str | None = "wheels", *, wheels: Sequence[str] | None = None,
                 base_link: str = "world", zero_steering_and_spin: bool = True, gain=1.0,
                 indices: Sequence[int] | None = None, disabled_joints: Sequence[str] | None = None,
                 enabled_joints: Sequence[str] | None = None, active: bool = True):
        self.wheels = wheel_specs(robot, wheels)
        self.dim = 2 * len(self.wheels)
        self._fids = [robot.frame_id(w.wheel) for w in self.wheels]
        self.base_link = base_link
        if base_link == "world":
            self._bid = None
        else:
            try:
                self._bid = robot.frame_id(base_link)
            except FrameNotFound as exc:
                exc.key = "base_link"
                raise
        default = [j for w in self.wheels for j in (w.steering_joint, w.spin_joint)] if zero_steering_and_spin else []
        self._native = native.module().WheelFootprintTask(robot.nv, self._fids, -1 if self._bid is None else self._bid)
        super().__init__(robot, name, gain=gain, indices=indices, disabled_joints=disabled_joints,
                         enabled_joints=enabled_joints, active=active, default_disabled=default)

    @property
    def target(self) -> np.ndarray | None:
        """The centres' x, y (2f,) [m, base axes]; None until the first tick holds them (or set_target)."""
        return self._native.target()

    @classmethod
    def examples(cls, robot):
        return [cls(robot), cls(robot, name="wheels_in_pelvis", base_link="pelvis", wheels=[1, 2, 4])]

    def set_target(self, value, velocity=None) -> None:
        """``value``: the centres' x, y [m, base axes], (2f,) or (f, 2); ``velocity`` [m/s], same shapes."""
        f = len(self.wheels)
        self._native.set_target(finite_array(value, "target", ((f, 2), (2 * f,)), self.name, MAX_POSITION, "m").reshape(-1))
        if velocity is not None:
            velocity = finite_array(velocity, "velocity", ((f, 2), (2 * f,)), self.name, MAX_VELOCITY, "m/s").reshape(-1)
        self._velocity = self._set_velocity(velocity)

    def row_labels(self) -> list[str]:
        return [f"{w.wheel}.{c}" for w in self.wheels for c in "xy"]
