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
import pinocchio as pin

from ..control.steering import steering_angles, wrap
from ..errors import FrameNotFound, InvalidInput
from ..terms import finite_array, finite_float, key_error, register
from . import _kinematics as kin
from .base import Task
from .wheel_footprint import wheel_specs


@register
class Steering(Task):
    """Wheel headings (rows wheel_i.heading) to the ICR steering angles of a desired twist."""

    unit = "rad"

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
        self.feedback = bool(feedback)
        self.normal = kin.unit_normal(normal)
        self._T = kin.plane_basis(self.normal)
        self.rate_limit = finite_float(rate_limit, "rate_limit", low=1e-6)
        self.dead_zone = finite_float(dead_zone, "dead_zone", low=0.0)
        self.regulation_gain = finite_float(regulation_gain, "regulation_gain", low=0.0)
        self.limit_margin = finite_float(limit_margin, "limit_margin", low=0.0)
        self._fids = [robot.frame_id(w.wheel) for w in self.wheels]
        self._axes = [kin.spin_axis_local(robot, w) for w in self.wheels]
        self._sign = np.array([float(w.forward_sign) for w in self.wheels])
        self._steer_v = np.array([robot.v_index(w.steering_joint) for w in self.wheels])
        jl = [robot.joint_id(w.steering_joint) for w in self.wheels]
        iq = [robot.model.joints[j].idx_q for j in jl]
        self._steer_q = np.array(iq)
        self._steer_lim = np.column_stack([robot.model.lowerPositionLimit[iq], robot.model.upperPositionLimit[iq]])
        if disabled_joints is None and enabled_joints is None:
            enabled_joints = [w.steering_joint for w in self.wheels]
        super().__init__(robot, name, gain=gain, indices=indices, disabled_joints=disabled_joints,
                         enabled_joints=enabled_joints, active=active)
        self._twist = np.zeros(3)
        self.preview: np.ndarray | None = None  # twist to steer for at standstill (set_preview)
        self.footprint: np.ndarray | None = None  # (n, 2) m, base heading frame
        self.command: np.ndarray | None = None  # β (n,) rad, the rate-limited commanded angles
        self.desired = np.zeros(self.dim)  # β_des (n,) rad, this tick's ICR angles
        self.heading = np.zeros(self.dim)  # ψ (n,) rad, this tick's measured headings
        self.points = np.zeros((self.dim, 2))  # p_i (n, 2) m, this tick's contact points, base heading frame
        self._J = np.zeros((self.dim, robot.nv))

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
        self._twist = finite_array(value, "target", ((3,),), self.name).copy()

    def set_footprint(self, points_xy) -> None:
        """The reference contact points (n, 2) [m, base heading frame] the regulation steers back to."""
        self.footprint = finite_array(points_xy, "footprint", ((self.dim, 2),), self.name).copy()

    def set_preview(self, twist) -> None:
        """Steer for ``twist`` (3,) [m/s, m/s, rad/s] while the desired twist is zero (None: stop).

        Aligns the wheels before a start from standstill, so the body does not have to move
        sideways on its legs while the wheels turn (e.g. a quarter turn before a crab).
        """
        self.preview = None if twist is None else finite_array(twist, "preview", ((3,),), self.name).copy()

    def aligned(self, tol: float = 0.02) -> bool:
        """True when every wheel's heading is within ``tol`` [rad] of this tick's ICR angle."""
        return bool(self._computed and np.abs(wrap(self.desired - self.heading)).max() <= tol)

    def reset(self) -> None:
        """Take the commanded angles and the footprint from the next tick's state."""
        self.command, self.footprint = None, None

    def _footprint_from_task(self) -> None:
        """footprint ← the target of the WheelFootprint task ``footprint_from`` (once it has one)."""
        from .wheel_footprint import WheelFootprint

        src = self._stack.task(self.footprint_from) if self._stack is not None else None
        if not isinstance(src, WheelFootprint) or src.base_link != self.base_link:
            raise InvalidInput(f"{self.name}: footprint_from={self.footprint_from!r} must name a WheelFootprint task of "
                               f"the stack with base_link {self.base_link!r}")
        if src.target is None:
            return
        names = [w.wheel for w in src.wheels]
        missing = [w.wheel for w in self.wheels if w.wheel not in names]
        if missing:
            raise InvalidInput(f"{self.name}: footprint task {src.name!r} has no target for {missing}; it has {names}")
        xy = src.target.reshape(-1, 2)
        self.footprint = np.array([xy[names.index(w.wheel)] for w in self.wheels])

    def desired_twist(self) -> np.ndarray:
        """The twist (3,) [m/s, m/s, rad/s] the wheels are steered for, in the base heading frame."""
        if self.twist_from is None:
            return self._twist
        if self._stack is None:
            raise InvalidInput(f"{self.name}: twist_from={self.twist_from!r} needs the task to be in a stack")
        src = self._stack.task(self.twist_from)
        if not hasattr(src, "target_velocity") or getattr(src, "base_link", None) != "world":
            raise InvalidInput(f"{self.name}: twist_from={self.twist_from!r} is a {type(src).__name__}"
                               f"{' in ' + repr(src.base_link) if hasattr(src, 'base_link') else ''}: it must be a "
                               "Pelvis or Frame task in the world (its target twist is read in world axes)")
        v6 = src.target_velocity  # world axes for a Pelvis task
        if self.feedback and src._computed:  # + K·e: the twist the task commands (small-angle yaw)
            k = np.zeros(src.dim)
            k[src.indices] = src.gain
            e = src.error
            if src.position:
                v6[:3] += k[:3] * e[:3]
            if src.orientation:
                o = 3 if src.position else 0
                v6[3:] += 2.0 * k[o : o + 3] * e[o : o + 3]
        h, lat = self._frame[0], self._frame[1]
        return np.array([h @ v6[:3], lat @ v6[:3], self.normal @ v6[3:]])

    # ------------------------------------------------------------------ math
    def evaluate(self) -> tuple[np.ndarray, np.ndarray]:
        """(wrap(β − ψ), J_ψ) at the current configuration; also updates heading and points."""
        robot, n, T = self.robot, self.normal, self._T
        ob = robot.data.oMf[self._bid]
        xb = ob.rotation[:, 0]
        xT = xb - n * (n @ xb)
        nx2 = float(xT @ xT)
        if nx2 < 1e-12:
            raise InvalidInput(f"{self.name}: the base link's x axis is along the ground normal; no heading is defined")
        h = xT / np.sqrt(nx2)
        self._frame = (h, np.cross(n, h))
        Jb = pin.getFrameJacobian(robot.model, robot.data, self._bid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[3:]
        row_b = -(np.cross(n, xT) / nx2) @ pin.skew(xb) @ Jb  # ψ̇_b = m_xᵀ ẋ_b = −m_xᵀ [x_b]× ω_b
        psi_b = np.arctan2(T[1] @ xb, T[0] @ xb)
        skew_n = pin.skew(n)
        r = robot.wheel_radius
        for i, fid in enumerate(self._fids):
            oMf = robot.data.oMf[fid]
            u = oMf.rotation @ self._axes[i]
            d = self._sign[i] * np.cross(u, n)
            d2 = float(d @ d)
            if d2 < 1e-12:
                raise InvalidInput(f"{self.name}: {self.wheels[i].wheel}'s spin axis is along the ground normal; "
                                   "the wheel has no heading")
            Jw = pin.getFrameJacobian(robot.model, robot.data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[3:]
            self._J[i] = self._sign[i] * (np.cross(n, d) / d2) @ skew_n @ pin.skew(u) @ Jw - row_b
            self.heading[i] = wrap(np.arctan2(T[1] @ d, T[0] @ d) - psi_b)
            p = oMf.translation - r * n - ob.translation
            self.points[i] = (h @ p, self._frame[1] @ p)
        if self.command is None:
            self.command = self.heading.copy()
        return wrap(self.command - self.heading), self._J


    def limits(self) -> np.ndarray:
        """The reachable heading range (n, 2) [rad] of each wheel, on the commanded angle's branch.

        From the steering joint's limits (less ``limit_margin``) and ∂ψ/∂q_steer (the
        Jacobian column) at the current configuration; ±1e3 where that column vanishes.
        """
        q = self.robot.q
        psi = self.command - wrap(self.command - self.heading)  # ψ on β's branch
        s = self._J[np.arange(self.dim), self._steer_v]
        lo = self._steer_lim[:, 0] + self.limit_margin - q[self._steer_q]
        hi = self._steer_lim[:, 1] - self.limit_margin - q[self._steer_q]
        a, b = psi + s * lo, psi + s * hi
        out = np.column_stack([np.minimum(a, b), np.maximum(a, b)])
        out[np.abs(s) < 0.1] = [-1e3, 1e3]
        return out

    def compute(self, dt: float, t: float = 0.0) -> None:
        self._follow(t)
        self.error, J = self.evaluate()
        twist = self.desired_twist()
        if self.preview is not None and max(np.hypot(twist[0], twist[1]), abs(twist[2])) < self.dead_zone:
            twist = self.preview  # standstill (up to the pelvis task's small corrections)
        if self.footprint_from is not None:
            self._footprint_from_task()
        if self.footprint is None:
            self.footprint = self.points.copy()
        rel = self.regulation_gain * (self.footprint - self.points)
        self.desired = steering_angles(twist, self.points, current=self.command, limits=self.limits(),
                                       relative_velocity=rel, dead_zone=self.dead_zone)
        step = np.clip(self.desired - self.command, -self.rate_limit * dt, self.rate_limit * dt)
        self.command = self.command + step
        self.error = wrap(self.command - self.heading)
        idx = self.indices
        A = J[idx]
        if self._masked is not None:
            A[:, self._masked] = 0.0
        self.A = A
        # the row's rate is s·q̇_steer (s = ∂ψ/∂q_steer): |q̇_steer| ≤ rate_limit ⇔ |row| ≤ rate_limit·|s|
        bound = self.rate_limit * np.abs(self._J[np.arange(self.dim), self._steer_v])[idx]
        self.b = np.clip(step[idx] / dt + self._gain * self.error[idx], -bound, bound)
        self._computed = True

    def row_labels(self) -> list[str]:
        return [f"{w.wheel}.heading" for w in self.wheels]

    def describe(self) -> str:
        src = f" ← {self.twist_from}" if self.twist_from else ""
        return f"Steering({','.join(w.wheel for w in self.wheels)}{src})"
