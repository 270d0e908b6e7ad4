"""CoMSupportPolygon: static balance as an inequality (report §2.5).

A robot is statically balanced when the ground projection of its CoM lies inside the
convex support polygon of its contacts [report ref. 44]. The polygon is the hull of the
contact points' (x, y) [m, world]: the wheel centres (the contact points' on flat ground,
normal z; sloped ground, a tilted ``Contact.normal``, is not modelled here) and the points of
the contacts on frames (:class:`~wbqp.constraints.PointContact`'s point,
:class:`~wbqp.constraints.SurfaceContact`'s sole corners). With that hull and, for each
counter-clockwise edge e from vertex a_e to b_e, its outward unit normal n_e, the value is
the signed distance of the CoM's projection c to the edge's line,

    g_e = n_eᵀ (c − a_e)  [m]  ≤  −margin       (the hull shrunk inwards by ``margin``)

with the rows  ∂g_e/∂q · q̇ ≤ K·(−margin − g_e), K [1/s]. The Jacobian is exact, including
the motion of the hull itself (zero while the contacts hold):

    ∂g_e/∂q = n_eᵀ(J_c − J_a) + (c − a_e)ᵀ (I − n_e n_eᵀ) P (J_b − J_a) / ‖b_e − a_e‖,

P = [[0, 1], [−1, 0]] (n_e = P(b_e − a_e)/‖b_e − a_e‖), J the xy rows of the CoM and of the
points' Jacobians (a point r in a frame: J_v − [R r]× J_ω). The hull's vertex order is kept
between ticks and recomputed (Andrew's monotone chain, in the compiled core) only when it
stops being convex or a point leaves it.

Which contacts make the polygon:

* ``contacts`` (names of contact terms in the stack, or the terms): those of them that are
  active, re-read whenever the stack changes (a foot lifted by ``active = False`` leaves the
  polygon at the next tick, and comes back when it lands);
* ``wheels``: a fixed set of wheels (default all, on a robot with wheels); this does not
  follow a :class:`~wbqp.constraints.Contact`: when a leg is lifted, update both;
* neither, on a robot without wheels: every active PointContact and SurfaceContact of the stack.

Fewer than 3 points, or points on one line, have no polygon: the tick then stops with an
error naming the points (switch the constraint off for such phases, e.g. a trot's two feet).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from .. import native
from ..errors import InvalidInput
from ..tasks.wheel_footprint import wheel_specs
from ..terms import MAX_POSITION, finite_float, key_error, register
from .base import Constraint

@register
class CoMSupportPolygon(Constraint):
    """Keep the CoM's ground projection ``margin`` [m] inside the contact points' convex hull."""

    unit = "m"

    def __init__(self, robot, name: str | None = "support_polygon", *, wheels: Sequence[str] | None = None,
                 contacts: Sequence[str] | None = None, margin: float = 0.05, gain: float = 20.0, active: bool = True):
        self._native = native.module().SupportPolygon(robot.nv, [], [])  # its points are set below
        super().__init__(robot, name, gain=gain, active=active)  # the gain goes to the twin
        self.margin = margin  # checked, and sent to the twin
        self._points_key = None
        self.contacts = None if contacts is None else _contact_list(contacts, self.name)
        self.set_wheels(wheels)

    @classmethod
    def examples(cls, robot):
        if not robot.wheels:
            return []
        from .surface_contact import SurfaceContact

        sole = SurfaceContact(robot, next(f for f in ("ankle2_1", "pelvis") if f in robot.frame_names), name="sole",
                              length=0.3, width=0.2, center=(0.0, 0.0, -0.1))
        return [cls(robot), cls(robot, name="with_sole", contacts=[sole], margin=0.02)]

    def set_wheels(self, wheels: Sequence[str] | None) -> None:
        """The wheels whose contacts make the polygon (None: all), e.g. after ``Contact.remove_wheel``."""
        if wheels is None and not self.robot.wheels:
            self.wheels = []
        else:
            specs = wheel_specs(self.robot, wheels)
            if len(specs) < 3 and self.contacts is None:
                raise InvalidInput(f"{self.name}: a support polygon needs at least 3 wheels, got {[w.wheel for w in specs]}")
            self.wheels = specs
        self._bind(strict=False)
        self._changed()

    def set_contacts(self, contacts: Sequence[str] | None) -> None:
        """The contact terms (names in the stack, or the terms) whose active points make the polygon
        (None: every active PointContact and SurfaceContact of the stack, on a robot without wheels)."""
        self.contacts = None if contacts is None else _contact_list(contacts, self.name)
        self._bind(strict=False)
        self._changed()

    def _terms(self, strict: bool = True) -> list:
        """The active contact terms of the polygon (resolved by name in the stack; outside a stack,
        names are an error if ``strict``, else left for the stack's plan)."""
        from .frame_contact import FrameContact

        if self.contacts is None:
            if self.wheels or self._stack is None:
                return []
            return [t for t in self._stack.tasks() + self._stack.constraints() if isinstance(t, FrameContact) and t.active]
        out = []
        for c in self.contacts:
            if isinstance(c, str):
                if self._stack is None and not strict:
                    continue
                if self._stack is None:
                    raise key_error("contacts", f"{self.name}: contacts={self.contacts!r} names terms: the constraint "
                                    "must be in a stack (or be given the terms)")
                try:
                    c = self._stack.task(c)
                except InvalidInput as exc:
                    raise key_error("contacts", f"{self.name}: contacts: {exc}") from None
            if not isinstance(c, FrameContact):
                raise key_error("contacts", f"{self.name}: contacts are PointContact or SurfaceContact terms, "
                                f"got {type(c).__name__} {getattr(c, 'name', c)!r}")
            if c.active:
                out.append(c)
        return out

    def _point_set(self, strict: bool = True) -> tuple[list[int], list[np.ndarray]]:
        frames = [self.robot.frame_id(w.wheel) for w in self.wheels]
        offsets = [np.zeros(3) for _ in self.wheels]
        for term in self._terms(strict):
            fid = self.robot.frame_id(term.frame)
            for p in term.geometry.points:
                frames.append(fid)
                offsets.append(p)
        return frames, offsets

    def _bind(self, strict: bool = True) -> None:
        frames, offsets = self._point_set(strict)
        key = (tuple(frames), tuple(tuple(o) for o in offsets))
        if key != self._points_key:  # a new point set: the hull is recomputed at the next tick
            self._native.set_points(frames, offsets)
            self._points_key = key

    @property
    def margin(self) -> float:
        """[m]: how far inside the polygon the CoM's projection is kept."""
        return self._margin

    @margin.setter
    def margin(self, value: float) -> None:
        self._margin = finite_float(value, "margin", low=0.0, high=MAX_POSITION)
        self._native.set_margin(self._margin)

    def _points(self) -> np.ndarray:
        frames, offsets = self._point_set()
        self.robot._at(None)
        return np.array([(self.robot.data.oMf[f].translation + self.robot.data.oMf[f].rotation @ o)[:2]
                         for f, o in zip(frames, offsets)]).reshape(-1, 2)

    def polygon(self) -> np.ndarray:
        """The support polygon's vertices (k, 2) [m, world], counter-clockwise."""
        pts = self._points()
        order = self._native.order or self._native.hull(pts)
        if order is None:
            raise InvalidInput(self._failure_message("collinear"))
        return pts[order]

    def compute_value(self) -> np.ndarray:
        self._bind()
        self._native.compute(self.robot.native_kinematics(), 1.0, 0.0)
        self._raise_failure()
        return self._native.value

    def compute_jacobian(self) -> np.ndarray:
        self._bind()
        self._native.compute(self.robot.native_kinematics(), 1.0, 0.0)
        self._raise_failure()
        return np.array(self._native.C)

    def compute(self, dt: float, t: float = 0.0) -> None:
        self._bind()  # the compiled tick binds at each plan; the Python path here
        super().compute(dt, t)

    def bounds(self):
        m = len(self._native.value)
        return np.full(m, -np.inf), np.full(m, -self.margin)

    def _failure_message(self, failure: str) -> str:
        pts = self._points()
        what = "fewer than 3 contact points" if len(pts) < 3 else "the contact points are collinear"
        return f"{self.name}: {what}, there is no support polygon: {np.round(pts, 4).tolist()}"

    def describe(self) -> str:
        return f"CoMSupportPolygon(margin={self.margin:g} m)"


def _contact_list(contacts, owner: str) -> list:
    if isinstance(contacts, (str, bytes)) or not hasattr(contacts, "__iter__"):
        raise key_error("contacts", f"{owner}: contacts must be a list of contact term names, got {contacts!r}")
    return list(contacts)
