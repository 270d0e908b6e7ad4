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
Jacobians. The hull's vertex order is kept between ticks and recomputed (scipy's
ConvexHull) only when it stops being convex or a point leaves it. The wheels that make the
polygon are :meth:`CoMSupportPolygon.set_wheels`'s (default all); this term does not follow
a :class:`~wbqp.constraints.Contact` by itself: when a leg is lifted, update both.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin
from scipy.spatial import ConvexHull, QhullError

from ..errors import InvalidInput
from ..tasks.wheel_footprint import wheel_specs
from ..terms import finite_float, register
from .base import Constraint

_P = np.array([[0.0, 1.0], [-1.0, 0.0]])


@register
class CoMSupportPolygon(Constraint):
    """Keep the CoM's ground projection ``margin`` [m] inside the contact points' convex hull."""

    unit = "m"

    def __init__(self, robot, name: str | None = "support_polygon", *, wheels: Sequence[str] | None = None,
                 margin: float = 0.05, gain: float = 20.0, active: bool = True):
        super().__init__(robot, name, gain=gain, active=active)
        self.set_wheels(wheels)
        self.margin = finite_float(margin, "margin", low=0.0)

    def set_wheels(self, wheels: Sequence[str] | None) -> None:
        """The wheels whose contacts make the polygon (None: all), e.g. after ``Contact.remove_wheel``."""
        specs = wheel_specs(self.robot, wheels)
        if len(specs) < 3:
            raise InvalidInput(f"{self.name}: a support polygon needs at least 3 wheels, got {[w.wheel for w in specs]}")
        self.wheels = specs
        self._fids = [self.robot.frame_id(w.wheel) for w in specs]
        self._order = None
        self._pts = np.zeros((len(specs), 2))

    def _points(self) -> np.ndarray:
        for i, f in enumerate(self._fids):
            self._pts[i] = self.robot.data.oMf[f].translation[:2]
        return self._pts

    def _hull_order(self, pts: np.ndarray) -> np.ndarray:
        order = self._order
        if order is not None:
            V = pts[order]
            d = np.roll(V, -1, axis=0) - V
            turns = d[:, 0] * np.roll(d, -1, axis=0)[:, 1] - d[:, 1] * np.roll(d, -1, axis=0)[:, 0]
            n = d @ _P.T
            # still convex, and every point inside every edge (the vertices lie on theirs)
            inside = (pts @ n.T) - np.einsum("ij,ij->i", n, V) <= 1e-12 * (1 + np.abs(pts).max())
            if (turns > 0).all() and inside.all():
                return order
        try:
            order = ConvexHull(pts).vertices
        except QhullError:
            raise InvalidInput(f"{self.name}: the contact points are collinear, there is no support polygon: "
                               f"{pts.tolist()}") from None
        self._order = order
        return order

    def polygon(self) -> np.ndarray:
        """The support polygon's vertices (k, 2) [m, world], counter-clockwise."""
        pts = self._points()
        return pts[self._hull_order(pts)].copy()

    def compute_value(self) -> np.ndarray:
        pts = self._points()
        order = self._hull_order(pts)
        a = pts[order]
        d = np.roll(a, -1, axis=0) - a
        length = np.linalg.norm(d, axis=1)
        self._n = (d @ _P.T) / length[:, None]
        self._edges = (order, np.roll(order, -1), length)
        c = self.robot.com()[:2]
        return np.einsum("ij,ij->i", self._n, c - a)

    def compute_jacobian(self) -> np.ndarray:
        robot = self.robot
        order, nxt, length = self._edges
        Jc = robot.com_jacobian()[:2]
        Jw = [pin.getFrameJacobian(robot.model, robot.data, f, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:2] for f in self._fids]
        c = robot.com()[:2]
        rows = np.empty((len(order), robot.nv))
        for e, (i, j) in enumerate(zip(order, nxt)):
            n = self._n[e]
            r = c - self._pts[i]
            proj = r - n * (n @ r)  # (I − n nᵀ) r
            rows[e] = n @ (Jc - Jw[i]) + (proj @ _P) @ (Jw[j] - Jw[i]) / length[e]
        return rows

    def bounds(self):
        m = len(self._edges[0])
        return np.full(m, -np.inf), np.full(m, -self.margin)

    def describe(self) -> str:
        return f"CoMSupportPolygon(margin={self.margin:g} m)"
