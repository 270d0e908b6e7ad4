"""CoMSupportPolygon: static balance as an inequality (report §2.5).

A robot is statically balanced when the ground projection of its CoM lies inside the
convex support polygon of its contacts [report ref. 44]. The polygon is the hull of the
wheel centres' (x, y) [m, world], which are the contact points' on flat ground (normal z);
sloped ground (a tilted ``Contact.normal``) is not modelled here. With that hull and, for
each counter-clockwise edge e from vertex a_e to b_e, its outward unit normal n_e, the
value is the signed distance of the CoM's projection c to the edge's line,

    g_e = n_eᵀ (c − a_e)  [m]  ≤  −margin       (the hull shrunk inwards by ``margin``)

with the rows  ∂g_e/∂q · q̇ ≤ K·(−margin − g_e), K [1/s]. The Jacobian is exact, including
the motion of the hull itself (zero while the contacts hold):

    ∂g_e/∂q = n_eᵀ(J_c − J_a) + (c − a_e)ᵀ (I − n_e n_eᵀ) P (J_b − J_a) / ‖b_e − a_e‖,

P = [[0, 1], [−1, 0]] (n_e = P(b_e − a_e)/‖b_e − a_e‖), J the xy rows of the CoM and wheel
Jacobians. The hull's vertex order is kept between ticks and recomputed (Andrew's monotone
chain, in the compiled core) only when it stops being convex or a point leaves it. The wheels that make the
polygon are :meth:`CoMSupportPolygon.set_wheels`'s (default all); this term does not follow
a :class:`~wbqp.constraints.Contact` by itself: when a leg is lifted, update both.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from .. import native
from ..errors import InvalidInput
from ..tasks.wheel_footprint import wheel_specs
from ..terms import MAX_POSITION, finite_float, register
from .base import Constraint

@register
class CoMSupportPolygon(Constraint):
    """Keep the CoM's ground projection ``margin`` [m] inside the contact points' convex hull."""

    unit = "m"

    def __init__(self, robot, name: str | None = "support_polygon", *, wheels: Sequence[str] | None = None,
                 margin: float = 0.05, gain: float = 20.0, active: bool = True):
        super().__init__(robot, name, gain=gain, active=active)
        self.margin = finite_float(margin, "margin", low=0.0, high=MAX_POSITION)
        self.set_wheels(wheels)

    def set_wheels(self, wheels: Sequence[str] | None) -> None:
        """The wheels whose contacts make the polygon (None: all), e.g. after ``Contact.remove_wheel``."""
        specs = wheel_specs(self.robot, wheels)
        if len(specs) < 3:
            raise InvalidInput(f"{self.name}: a support polygon needs at least 3 wheels, got {[w.wheel for w in specs]}")
        self.wheels = specs
        self._fids = [self.robot.frame_id(w.wheel) for w in specs]
        self._native = native.module().SupportPolygon(self.robot.nv, self._fids)
        self._native.set_gain(self._gain)
        self._native.set_margin(self._margin)
        self._changed()

    @property
    def margin(self) -> float:
        """[m]: how far inside the polygon the CoM's projection is kept."""
        return self._margin

    @margin.setter
    def margin(self, value: float) -> None:
        self._margin = finite_float(value, "margin", low=0.0, high=MAX_POSITION)
        if self._native is not None:
            self._native.set_margin(self._margin)

    def _points(self) -> np.ndarray:
        return np.array([self.robot.frame_position(w.wheel)[:2] for w in self.wheels])

    def polygon(self) -> np.ndarray:
        """The support polygon's vertices (k, 2) [m, world], counter-clockwise."""
        pts = self._points()
        order = self._native.order or self._native.hull(pts)
        if order is None:
            raise InvalidInput(self._failure_message("collinear"))
        return pts[order]

    def compute_value(self) -> np.ndarray:
        self._native.compute(self.robot.native_kinematics(), 1.0, 0.0)
        self._raise_failure()
        return self._native.value

    def compute_jacobian(self) -> np.ndarray:
        self._native.compute(self.robot.native_kinematics(), 1.0, 0.0)
        self._raise_failure()
        return np.array(self._native.C)

    def bounds(self):
        m = len(self._native.value)
        return np.full(m, -np.inf), np.full(m, -self.margin)

    def _failure_message(self, failure: str) -> str:
        return (f"{self.name}: the contact points are collinear, there is no support polygon: "
                f"{self._points().tolist()}")

    def describe(self) -> str:
        return f"CoMSupportPolygon(margin={self.margin:g} m)"
