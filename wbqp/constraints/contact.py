"""Contact: wheels held on the ground at fixed points (report eq. 4–7).

For each wheel in contact, with n the ground normal (unit, world) and r the radius, the
contact point p_c = c − r·n (eq. 5: c the wheel centre) stays where it was anchored, and
the wheel does not turn about any axis of the ground plane (it neither rolls nor tilts):

    rows x, y, z:   J_v,c q̇ = K·(p_c,ref − p_c)              [m/s]  (∂p_c/∂q = J_v of the centre: n is fixed)
    rows ta, tb:    T E J_ω q̇ = K·T·e_o(R_ref, R)            [1/s]

e_o is the quaternion orientation error of the wheel link (eq. 19, see
:func:`wbqp.tasks._kinematics.orientation_error`), E = ½(w_e I + [e_o]×) its rate map and T
(2 × 3) an orthonormal basis (t_a, t_b) of the ground plane. Together the rows make the rim
point at the contact still: its velocity v_c + ω × (−r n) vanishes when v_c = 0 and
ω ∥ n, so the report's no-slip condition J_c q̇ = 0 (eq. 6–8, with the rim Jacobian
:meth:`wbqp.RobotModel.contact_jacobian`) holds, the wheel does not roll away from its
anchor, and the camber stays as it was (eq. 5 assumes zero camber). Turning about n (the
steering axis at home) is left free: at the ankle-yaw singularity of eq. 26 that joint is
resolved by lower levels. Rolling contacts for wheeled motion are
:class:`~wbqp.constraints.RollingContact` (a subclass with its own rows).

K [1/s] is a small feedback (default 10 1/s) so integration drift does not accumulate; with
K = 0 the rows are ẋ_c = 0 exactly (eq. 4). The anchors (p_c,ref, R_ref) are taken at the
first tick after construction, :meth:`reset` or :meth:`add_wheel`; :meth:`set_target`
places the points explicitly. Usable as the top level of a stack or as a hard constraint.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import ClassVar

import numpy as np
import pinocchio as pin

from .. import native
from ..errors import InvalidInput
from ..tasks import _kinematics as kin
from ..tasks.base import Task
from ..tasks.wheel_footprint import wheel_specs
from ..terms import MAX_POSITION, finite_array, register


RollingContactRows = ("ta", "tb", "n")  # RollingContact.ROWS: the twin's rolling rows


@register
class Contact(Task):
    """Fixed wheel contacts (rows wheel_i.x, .y, .z, .ta, .tb per wheel). Default: every wheel."""

    kind = "constraint"
    unit = "m | 1"
    ROWS: ClassVar[tuple[str, ...]] = ("x", "y", "z", "ta", "tb")  # per wheel

    def __init__(self, robot, name: str | None = "contacts", *, wheels: Sequence[str] | None = None,
                 normal: Sequence[float] = (0.0, 0.0, 1.0), gain=10.0, indices: Sequence[int] | None = None,
                 disabled_joints: Sequence[str] | None = None, enabled_joints: Sequence[str] | None = None,
                 active: bool = True):
        self.robot = robot
        self.wheels: list = []
        self.normal = kin.unit_normal(normal)
        self._set_wheels(wheel_specs(robot, wheels))
        super().__init__(robot, name, gain=gain, indices=indices, disabled_joints=disabled_joints,
                         enabled_joints=enabled_joints, active=active)

    @classmethod
    def examples(cls, robot):
        return [cls(robot), cls(robot, name="two_on_a_slope", wheels=[1, 3], normal=(0.1, 0.0, 1.0))]

    # ------------------------------------------------------------------ online changes
    def _set_wheels(self, specs) -> None:
        """Change the wheel set. The row selection resets to all rows; a per-row gain is refused."""
        if isinstance(getattr(self, "_gain", None), np.ndarray):
            raise InvalidInput(f"{self.name}: changing the wheels changes the rows; set a scalar gain first "
                               f"(the per-row gain has {self._gain.size} values)")
        old = self._native
        kept = {w.wheel: i for i, w in enumerate(self.wheels)}
        self.wheels = list(specs)
        self.dim = len(self.ROWS) * len(self.wheels)
        self._fids = [self.robot.frame_id(w.wheel) for w in self.wheels]
        radius = self.robot.wheel_radius
        tw = native.module().ContactTask(self.robot.nv, self._fids, radius, self.ROWS == RollingContactRows)
        tw.set_normal(self.normal)
        for i, w in enumerate(self.wheels):  # the anchors of the wheels kept stay; the new ones are taken at the next tick
            j = kept.get(w.wheel)
            if old is not None and j is not None:
                p, R = old.anchor(j), old.anchor_rotation(j)
                if p is not None:
                    tw.set_anchor(i, p)
                if R is not None:
                    tw.set_anchor_rotation(i, R)
        self._native = tw
        if hasattr(self, "indices"):  # online: the row set changed; the twin takes the options again
            self.set_indices(None)
            self.set_joints(self.disabled_joints, self.enabled_joints)
            self.gain = self._gain
            self._velocity = np.zeros(self.dim)
            self._changed()

    def add_wheel(self, wheel: str | int) -> None:
        """Put ``wheel`` in contact: anchored where it is at the next tick."""
        spec = wheel_specs(self.robot, [wheel])[0]
        if spec.wheel in (w.wheel for w in self.wheels):
            raise InvalidInput(f"{self.name}: {spec.wheel} is already in contact")
        self._set_wheels([*self.wheels, spec])

    def remove_wheel(self, wheel: str | int) -> None:
        """Take ``wheel`` out of contact (e.g. to lift the leg)."""
        spec = wheel_specs(self.robot, [wheel])[0]
        names = [w.wheel for w in self.wheels]
        if spec.wheel not in names:
            raise InvalidInput(f"{self.name}: {spec.wheel} is not in contact; in contact: {names}")
        self._set_wheels([w for w in self.wheels if w.wheel != spec.wheel])

    def reset(self) -> None:
        """Re-anchor every contact where it is at the next tick."""
        for i in range(len(self.wheels)):
            self._native.clear_anchor(i)

    def set_normal(self, normal: Sequence[float]) -> None:
        """The ground normal (3,) in the world (normalised here).

        The anchored contact points move with it so that the anchored wheel centres stay put
        (p_ref ← p_ref + r·(n_old − n_new)).
        """
        n = kin.unit_normal(normal)
        self._native.set_normal(n)  # moves the anchored points: p_ref ← p_ref + r·(n_old − n_new)
        self.normal = n

    def set_target(self, value, velocity=None) -> None:
        """``value``: the contact points [m, world], (f, 3) or (3f,), wheels in order (orientations are kept).

        ``velocity`` must be None: a fixed contact does not move (rolling: RollingContact).
        """
        if velocity is not None:
            raise InvalidInput(f"{self.name}: a contact target has no feed-forward velocity")
        f = len(self.wheels)
        pts = finite_array(value, "target", ((f, 3), (3 * f,)), self.name, MAX_POSITION, "m").reshape(f, 3)
        for i, p in enumerate(pts):
            self._native.set_anchor(i, p)

    @property
    def plane(self) -> np.ndarray:
        """(2, 3): the orthonormal basis (t_a, t_b) of the ground plane the rows ta, tb use, t_a × t_b = n."""
        return self._native.plane()

    def contact_points(self) -> np.ndarray:
        """The anchored contact points (f, 3) [m, world] (NaN for a wheel not anchored yet)."""
        pts = [self._native.anchor(i) for i in range(len(self.wheels))]
        return np.array([p if p is not None else np.full(3, np.nan) for p in pts]).reshape(-1, 3)

    def set_indices(self, indices) -> None:
        super().set_indices(indices)
        #: whether a tilt row is selected (when none is, the tilt errors are not computed)
        self._tilt = bool((self.indices % len(self.ROWS) >= 3).any())
        self._native.set_tilt(self._tilt)

    def row_labels(self) -> list[str]:
        return [f"{w.wheel}.{c}" for w in self.wheels for c in self.ROWS]

    def errors(self) -> list[tuple[str, float, str]]:
        if not self.wheels or not self._computed:
            return []
        e = self.error.reshape(-1, 5)
        out = [("position", float(np.linalg.norm(e[:, :3], axis=1).max()), "m")]
        if self._tilt:  # the tilt rows are computed only when one is selected
            tilt = float(np.linalg.norm(e[:, 3:], axis=1).max())
            out.append(("tilt", 2.0 * float(np.arcsin(min(1.0, tilt))), "rad"))
        return out

    def describe(self) -> str:
        return f"Contact({','.join(w.wheel for w in self.wheels)})"
