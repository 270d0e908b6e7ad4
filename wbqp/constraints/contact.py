"""Contact: wheels held on the ground at fixed points (report eq. 4–7).

For each wheel in contact, the contact point p_c = c − r·n (eq. 5: c the wheel centre, r
the radius, n the ground normal, world) stays where it was anchored, and the wheel does not
turn, so the rim does not slip (eq. 4: ẋ_c = 0):

    rows x, y, z:  J_v,c q̇ = K·(p_c,ref − p_c)      [m/s]   (∂p_c/∂q = the centre's J_v: n is fixed)
    row spin:      q̇_spin = K·(θ_ref − θ)           [rad/s]

K [1/s] is a small feedback (default 10 1/s) so integration drift does not accumulate; with
K = 0 the rows are eq. 6 exactly. Because the spin is held, the rim point's Jacobian
J_v,c + r[n]×J_ω (:meth:`wbqp.RobotModel.contact_jacobian`, eq. 8) equals the centre's on
these motions. The anchors are taken at the first tick after construction, :meth:`reset`,
or :meth:`add_wheel`; :meth:`set_target` places them explicitly.

Usable as the top level of a stack or as a hard constraint. Wheels are added and removed
online (:meth:`add_wheel`, :meth:`remove_wheel`); the ground normal is :meth:`set_normal`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from ..errors import InvalidInput
from ..tasks.base import Task
from ..tasks.wheel_footprint import wheel_specs
from ..terms import finite_vector, register


@register
class Contact(Task):
    """Fixed wheel contacts (rows wheel_i.x, .y, .z, .spin per wheel). Default: every wheel."""

    kind = "constraint"
    unit = "m | rad"

    def __init__(self, robot, name: str | None = "contacts", *, wheels: Sequence[str] | None = None,
                 normal: Sequence[float] = (0.0, 0.0, 1.0), gain=10.0, indices: Sequence[int] | None = None,
                 disabled_joints: Sequence[str] | None = None, enabled_joints: Sequence[str] | None = None,
                 active: bool = True):
        self.robot = robot
        self.set_normal(normal)
        self._set_wheels(wheel_specs(robot, wheels))
        super().__init__(robot, name, gain=gain, indices=indices, disabled_joints=disabled_joints,
                         enabled_joints=enabled_joints, active=active)

    @classmethod
    def examples(cls, robot):
        return [cls(robot), cls(robot, name="two_on_a_slope", wheels=[1, 3], normal=(0.1, 0.0, 1.0))]

    # ------------------------------------------------------------------ online changes
    def _set_wheels(self, specs) -> None:
        old = dict(zip((s.wheel for s in getattr(self, "wheels", [])), getattr(self, "_anchors", [])))
        self.wheels = list(specs)
        self.dim = 4 * len(self.wheels)
        self._fids = [self.robot.frame_id(w.wheel) for w in self.wheels]
        self._spin_q = [self.robot.q_index(w.spin_joint) for w in self.wheels]
        self._spin_v = [self.robot.v_index(w.spin_joint) for w in self.wheels]
        # per wheel [p_ref (3,) m world, θ_ref rad]; None: taken at the next tick
        self._anchors = [old.get(w.wheel, [None, None]) for w in self.wheels]
        self._J = np.zeros((self.dim, self.robot.nv))
        self._e = np.zeros(self.dim)
        if hasattr(self, "indices"):  # online: the row set changed
            self.set_indices(None)
            self._velocity = np.zeros(self.dim)
            self.error = np.zeros(self.dim)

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
        self._anchors = [[None, None] for _ in self.wheels]

    def set_normal(self, normal: Sequence[float]) -> None:
        """The ground normal (3,) in the world (normalised here)."""
        n = finite_vector(normal, "normal", 3)
        norm = float(np.linalg.norm(n))
        if norm < 1e-9:
            raise InvalidInput(f"normal must be a non-zero 3-vector, got {list(normal)}")
        self.normal = n / norm

    def set_target(self, value, velocity=None) -> None:
        """``value``: the contact points [m, world], (f, 3) or (3f,), wheels in order; spin angles are kept.

        ``velocity`` must be None: a fixed contact does not move (rolling is a separate mode).
        """
        if velocity is not None:
            raise InvalidInput(f"{self.name}: a fixed contact has no feed-forward velocity")
        pts = finite_vector(np.asarray(value, dtype=float).reshape(-1), "target", 3 * len(self.wheels)).reshape(-1, 3)
        for anchor, p in zip(self._anchors, pts):
            anchor[0] = p.copy()

    def contact_points(self) -> np.ndarray:
        """The anchored contact points (f, 3) [m, world] (NaN for a wheel not anchored yet)."""
        return np.array([a[0] if a[0] is not None else np.full(3, np.nan) for a in self._anchors]).reshape(-1, 3)

    # ------------------------------------------------------------------ math
    def _spin_angle(self, q, i) -> float:
        c, s = q[self._spin_q[i]]
        return float(np.arctan2(s, c))

    def evaluate(self) -> tuple[np.ndarray, np.ndarray]:
        robot, q, r = self.robot, self.robot.q, self.robot.wheel_radius
        for i, fid in enumerate(self._fids):
            p = robot.data.oMf[fid].translation - r * self.normal
            theta = self._spin_angle(q, i)
            anchor = self._anchors[i]
            if anchor[0] is None:
                anchor[0] = p.copy()
            if anchor[1] is None:
                anchor[1] = theta
            p_ref, th_ref = anchor
            k = 4 * i
            self._e[k : k + 3] = p_ref - p
            self._e[k + 3] = np.arctan2(np.sin(th_ref - theta), np.cos(th_ref - theta))
            J6 = pin.getFrameJacobian(robot.model, robot.data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            self._J[k : k + 3] = J6[:3]
            self._J[k + 3, self._spin_v[i]] = 1.0
        return self._e.copy(), self._J

    def compute_error(self) -> np.ndarray:
        return self.evaluate()[0]

    def compute_jacobian(self) -> np.ndarray:
        return self.evaluate()[1].copy()

    def row_labels(self) -> list[str]:
        return [f"{w.wheel}.{c}" for w in self.wheels for c in ("x", "y", "z", "spin")]

    def errors(self) -> list[tuple[str, float, str]]:
        if not self.wheels:
            return []
        e = self.error.reshape(-1, 4)
        return [("position", float(np.linalg.norm(e[:, :3], axis=1).max()), "m"),
                ("spin", float(np.abs(e[:, 3]).max()), "rad")]

    def describe(self) -> str:
        return f"Contact({','.join(w.wheel for w in self.wheels)})"
