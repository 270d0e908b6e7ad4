"""Steering: each wheel's heading driven to its ICR steering angle (report §3.2, eq. 26–29).

**The heading.** For a wheel with spin axis u (unit, world), forward sign s (the sign of
the spin rate that drives it forward, from the robot description) and ground normal n, a
rolling wheel's centre moves along d = s·(u × n) (rim point still: v_centre = r θ̇ u × n).
Its heading ψ_i is the angle of d in the ground plane relative to the base link's forward
direction x_b (projected on the plane), about n [rad]:

    ψ_i = atan2(t_b·d, t_a·d) − atan2(t_b·x_b, t_a·x_b)       (T = (t_a, t_b), t_a × t_b = n)
    ψ̇_i = m_dᵀ ḋ − m_xᵀ ẋ_b,   m_v = (n × v)/‖v_T‖²,   ḋ = s [n]×[u]× ω_wheel,   ẋ_b = −[x_b]× ω_b

so J_ψ = s m_dᵀ[n]×[u]× J_ω,wheel + m_xᵀ[x_b]× J_ω,base (exact, checked by finite differences).
On CENTAURO at home all four headings are 0 and heading_i = −(Δhip_yaw_i + Δankle_yaw_i):
``ankle_yaw = 0`` is not straight (FACTS). Nothing here assumes it; the kinematics gives it.

**Why a task (eq. 26).** When the ankle-yaw axis is vertical through the wheel centre, the
contact Jacobian has a zero ankle-yaw column (eq. 26) and no contact or footprint task sees
that joint: an IK without this task leaves it at zero velocity or, with a regularisation
too weak to matter, commands unbounded rates. This task gives the joint its own row.

**Each tick** (``compute``), with the desired pelvis twist (v_x, v_y, ω) in the base frame
(from :meth:`set_target`, or read from the feed-forward of the task named ``twist_from``,
e.g. the ``Pelvis`` task, whose twist is in world axes):

1. (at standstill, the :meth:`set_preview` twist instead, to align the wheels before a start)
   the contact points p_i and their reference footprint p_i,ref (the target of the
   ``WheelFootprint`` task named ``footprint_from``, so that reshaping the polygon with it
   steers the wheels to their new places; else the first tick's, or :meth:`set_footprint`),
   both in the base heading frame [m] (a footprint task's centres in its base-link axes
   are the same x, y on flat ground with a level base);
2. the wheel-position regulation ṗ_i,rel = K_w (p_i,ref − p_i) (``regulation_gain`` K_w [1/s]);
3. β_des = :func:`wbqp.control.steering_angles` (eq. 27/28 with the corrected sign, plus
   ṗ_rel: eq. 29), with the β / β + π choice inside the steering joint's limits (less
   ``limit_margin``) nearest the commanded angle, and the dead-zone hold (``dead_zone`` m/s);
4. the commanded angle β moves towards β_des at most ``rate_limit`` [rad/s];
5. the rows J_ψ q̇ = sat(β̇ + K·wrap(β − ψ), ±rate_limit·|∂ψ/∂q_steer|).

By default only the steering joints' columns are used (``enabled_joints`` = the wheels'
steering joints), so the task turns the wheels without moving the pelvis or the legs, and
step 5 bounds the steering-joint rate the row asks for by ``rate_limit`` everywhere, the
singular configuration included. The heading relative to the pelvis also turns with the
hip yaw and the legs (the pelvis and footprint tasks move them); that part is not in the
bound, and the K·e feedback corrects it (with a lag while the command itself slews at
the limit).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .. import native
from ..control.steering import wrap
from ..errors import FrameNotFound, InvalidInput
from ..terms import MAX_POSITION, MAX_VELOCITY, finite_array, finite_float, key_error, register
from . import _kinematics as kin
from .base import Task
from .wheel_footprint import wheel_specs

#: The steepest ground a Steering task takes [rad]: its normal within 60° of the world z axis (the
#: wheels' headings are measured in the ground plane, which must not contain the base's x axis).
MAX_TILT = np.pi / 3
#: The accepted range of each parameter: rate_limit [rad/s], dead_zone [m/s], regulation_gain [1/s],
#: limit_margin [rad] (finite bounds, so that no row overflows).
_RANGES = {"rate_limit": (1e-6, MAX_VELOCITY), "dead_zone": (0.0, MAX_VELOCITY), "regulation_gain": (0.0, 1e6),
           "limit_margin": (0.0, MAX_POSITION)}


@register
class Steering(Task):
    """Wheel headings (rows wheel_i.heading) to the ICR steering angles of a desired twist."""

    unit = "rad"
    _late = True  # reads its sources' state of the same tick

    def __init__(self, robot, name: str | None = "steering", *, wheels: Sequence[str] | None = None,
                 base_link: str | None = None, twist_from: str | None = None, normal: Sequence[float] = (0.0, 0.0, 1.0),
                 rate_limit: float = 2.0, dead_zone: float = 0.01, regulation_gain: float = 1.0,
                 limit_margin: float = 0.05, feedback: bool = True, footprint_from: str | None = None,
                 gain=10.0, indices: Sequence[int] | None = None, disabled_joints: Sequence[str] | None = None,
                 enabled_joints: Sequence[str] | None = None, active: bool = True):
        from .pelvis import root_link

        self.wheels = wheel_specs(robot, wheels)
        missing = [w.wheel for w in self.wheels if w.steering_joint is None]
        if missing:
            raise InvalidInput(f"{name}: wheels {missing} have no steering_joint in the robot description")
        self.dim = len(self.wheels)
        self.base_link = root_link(robot) if base_link is None else base_link
        try:
            self._bid = robot.frame_id(self.base_link)
        except FrameNotFound as exc:
            exc.key = "base_link"
            raise
        for key, value in (("twist_from", twist_from), ("footprint_from", footprint_from)):
            if value is not None and not isinstance(value, str):
                raise key_error(key, f"{name}: {key} is the name of a task in the stack, got {value!r}")
        self.twist_from, self.footprint_from = twist_from, footprint_from
        self.normal = kin.unit_normal(normal, max_tilt=MAX_TILT)
        self._params = {key: finite_float(value, key, low=_RANGES[key][0], high=_RANGES[key][1]) for key, value in
                        (("rate_limit", rate_limit), ("dead_zone", dead_zone), ("regulation_gain", regulation_gain),
                         ("limit_margin", limit_margin))}
        self._params["feedback"] = bool(feedback)
        core = native.module()
        specs = []
        for w in self.wheels:
            spec = core.SteeringWheel()
            jq = robot.q_index(w.steering_joint).start
            spec.frame, spec.axis, spec.sign = robot.frame_id(w.wheel), kin.spin_axis_local(robot, w), float(w.forward_sign)
            spec.steer_v, spec.steer_q = robot.v_index(w.steering_joint), jq
            spec.lo, spec.hi = float(robot.model.lowerPositionLimit[jq]), float(robot.model.upperPositionLimit[jq])
            specs.append(spec)
        self._native = core.SteeringTask(robot.nv, specs, self._bid, float(robot.wheel_radius))
        self._native.set_normal(self.normal)
        self._push_params()
        if disabled_joints is None and enabled_joints is None:
            enabled_joints = [w.steering_joint for w in self.wheels]
        super().__init__(robot, name, gain=gain, indices=indices, disabled_joints=disabled_joints,
                         enabled_joints=enabled_joints, active=active)
        self.preview: np.ndarray | None = None  # twist to steer for at standstill (set_preview)
        self._twist = np.zeros(3)  # the desired twist of set_target [m/s, m/s, rad/s], base heading frame

    def _push_params(self) -> None:
        p = self._params
        self._native.set_params(p["rate_limit"], p["dead_zone"], p["regulation_gain"], p["limit_margin"], p["feedback"])

    def _param(key, unit):  # noqa: N805 (a property factory, used in the class body)
        def get(self):
            return self._params[key]

        def set_(self, value):
            self._params[key] = bool(value) if key == "feedback" else finite_float(
                value, key, low=_RANGES[key][0], high=_RANGES[key][1])
            self._push_params()

        return property(get, set_, doc=f"{key} [{unit}] (online)")

    rate_limit = _param("rate_limit", "rad/s")
    dead_zone = _param("dead_zone", "m/s")
    regulation_gain = _param("regulation_gain", "1/s")
    limit_margin = _param("limit_margin", "rad")
    feedback = _param("feedback", "bool: the twist source's K·e is added to its target twist")
    del _param

    # ------------------------------------------------------------------ this tick's state (the compiled twin's)
    @property
    def command(self) -> np.ndarray | None:
        """β (n,) [rad]: the rate-limited commanded angles (None before the first tick or after reset)."""
        return self._native.command()

    @property
    def desired(self) -> np.ndarray:
        """β_des (n,) [rad]: this tick's ICR angles."""
        return self._native.desired

    @property
    def heading(self) -> np.ndarray:
        """ψ (n,) [rad]: this tick's measured headings."""
        return self._native.heading

    @property
    def points(self) -> np.ndarray:
        """p_i (n, 2) [m, base heading frame]: this tick's contact points."""
        return self._native.points

    @property
    def footprint(self) -> np.ndarray | None:
        """(n, 2) [m, base heading frame]: the reference contact points the regulation steers back to."""
        return self._native.footprint()

    @classmethod
    def examples(cls, robot):
        return [cls(robot), cls(robot, name="steering_front_on_a_slope", wheels=[1, 2], normal=(0.05, 0.1, 1.0))]

    # ------------------------------------------------------------------ targets
    def set_target(self, value, velocity=None) -> None:
        """``value``: the desired pelvis twist (v_x, v_y, ω) [m/s, m/s, rad/s] in the base heading frame."""
        if velocity is not None:
            raise InvalidInput(f"{self.name}: the steering target is a twist; it takes no velocity")
        if self.twist_from is not None:
            raise InvalidInput(f"{self.name}: the twist is read from task {self.twist_from!r} (twist_from); "
                               "set that task's target instead")
        self._twist = finite_array(value, "target", ((3,),), self.name, MAX_VELOCITY, "m/s or rad/s").copy()
        self._native.set_twist(self._twist)

    def set_footprint(self, points_xy) -> None:
        """The reference contact points (n, 2) [m, base heading frame] the regulation steers back to."""
        self._native.set_footprint(finite_array(points_xy, "footprint", ((self.dim, 2),), self.name, MAX_POSITION, "m"))

    def set_preview(self, twist) -> None:
        """Steer for ``twist`` (3,) [m/s, m/s, rad/s] while the desired twist is zero (None: stop).

        Aligns the wheels before a start from standstill, so the body does not have to move
        sideways on its legs while the wheels turn (e.g. a quarter turn before a crab).
        """
        self.preview = None if twist is None else finite_array(twist, "preview", ((3,),), self.name, MAX_VELOCITY, "m/s or rad/s").copy()
        self._native.set_preview(np.zeros(3) if self.preview is None else self.preview, self.preview is not None)

    def aligned(self, tol: float = 0.02) -> bool:
        """True when every wheel's heading is within ``tol`` [rad] of this tick's ICR angle."""
        return bool(self._computed and np.abs(wrap(self.desired - self.heading)).max() <= tol)

    def reset(self) -> None:
        """Take the commanded angles and the footprint from the next tick's state."""
        self._native.reset()

    def _bind(self) -> None:
        """Point the twin at its sources in the stack (twist_from, footprint_from), checked by name and type."""
        from .frame import Frame
        from .wheel_footprint import WheelFootprint

        src = None
        if self.twist_from is not None:
            src = self._source("twist_from")
            if not isinstance(src, Frame) or src.base_link != "world":
                raise key_error("twist_from", f"{self.name}: twist_from={self.twist_from!r} is a {type(src).__name__}"
                                f"{' in ' + repr(src.base_link) if hasattr(src, 'base_link') else ''}: it must be a "
                                "Pelvis or Frame task in the world (its target twist is read in world axes)")
        self._native.set_twist_source(None if src is None else src._native)
        fp, index = None, []
        if self.footprint_from is not None:
            fp = self._source("footprint_from")
            if not isinstance(fp, WheelFootprint) or fp.base_link != self.base_link:
                raise key_error("footprint_from", f"{self.name}: footprint_from={self.footprint_from!r} must name a "
                                f"WheelFootprint task of the stack with base_link {self.base_link!r}")
            names = [w.wheel for w in fp.wheels]
            missing = [w.wheel for w in self.wheels if w.wheel not in names]
            if missing:
                raise key_error("footprint_from", f"{self.name}: footprint task {fp.name!r} has no target for "
                                f"{missing}; it has {names}")
            index = [names.index(w.wheel) for w in self.wheels]
        self._native.set_footprint_source(None if fp is None else fp._native, index)

    def _source(self, key: str):
        """The stack's term named by ``key`` (twist_from or footprint_from); the error names the key."""
        name = getattr(self, key)
        if self._stack is None:
            raise key_error(key, f"{self.name}: {key}={name!r} needs the task to be in a stack")
        try:
            return self._stack.task(name)
        except InvalidInput as exc:
            raise key_error(key, f"{self.name}: {key}: {exc}") from None

    def desired_twist(self) -> np.ndarray:
        """The twist (3,) [m/s, m/s, rad/s] the wheels were steered for at the last tick, in the base heading frame
        (the preview's at standstill)."""
        return self._native.desired_twist

    def limits(self) -> np.ndarray:
        """The reachable heading range (n, 2) [rad] of each wheel at the last tick, on the commanded angle's branch.

        From the steering joint's limits (less ``limit_margin``) and ∂ψ/∂q_steer (the
        Jacobian column) at that configuration; ±1e3 where that column vanishes.
        """
        return self._native.limits

    def compute(self, dt: float, t: float = 0.0) -> None:
        self._bind()
        super().compute(dt, t)

    def _failure_message(self, failure: str) -> str:
        if failure == "heading":
            return f"{self.name}: the base link's x axis is along the ground normal; no heading is defined"
        if failure.startswith("spin:"):
            wheel = self.wheels[int(failure[5:])].wheel
            return f"{self.name}: {wheel}'s spin axis is along the ground normal; the wheel has no heading"
        return super()._failure_message(failure)

    def row_labels(self) -> list[str]:
        return [f"{w.wheel}.heading" for w in self.wheels]

    def describe(self) -> str:
        src = f" ← {self.twist_from}" if self.twist_from else ""
        return f"Steering({','.join(w.wheel for w in self.wheels)}{src})"
