"""Frame: position and/or orientation of a point of a link (report eq. 17–19).

Error, with x the pose of the task point in the base frame (the world by default):

* position rows (m): e_p = p_des − p (eq. 18);
* orientation rows (1, the vector part of a quaternion, ‖e_o‖ = sin(θ/2)):
  e_o = w·v_des − w_des·v − v_des × v (eq. 19), sign chosen for the short path.

Jacobian: position rows J_v,rel (the point's velocity relative to the base, in base axes);
orientation rows E·J_ω,rel with E = ½(w_e I + [e_o]×) (see
:func:`wbqp.tasks._kinematics.orientation_error_rate_map`), so ė = −J q̇ exactly.

Rows: position J_v q̇ = v_ff + K·e_p, so the position error decays at the rate K [1/s].
Orientation rows use the bounded law E J_ω q̇ = ω_ff' + K·w_e·e_o (w_e = cos(θ/2)): the
commanded turn rate is ω = 2K·sin(θ/2) about the error axis, at most 2K rad/s even near
θ = π (with K·e_o alone it would be 2K·tan(θ/2), unbounded), and the error decays at the
rate K·cos(θ/2) — K to within θ²/8 near the target (0.1 % at 5°). At exactly θ = π the
direction is undefined and the task does not turn; a target half a turn away should be
approached through an intermediate one. The feed-forward ``velocity`` is the target's
twist [v (m/s), ω (rad/s)] in base axes; the orientation part is mapped into the error's
coordinates.

The task point is ``point`` [m] in the distal link's axes; :meth:`Frame.set_point` changes
it online (the report's contact points, §2.4).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from ..errors import FrameNotFound, InvalidInput
from ..terms import finite_array, finite_vector, key_error, register
from . import _kinematics as kin
from .base import Task


def _frame_id(robot, name: str, key: str) -> int:
    try:
        return robot.frame_id(name)
    except FrameNotFound as exc:
        exc.key = key
        raise


@register
class Frame(Task):
    """Pose of ``distal_link`` (offset by ``point``) in ``base_link`` ("world" or a frame name).

    ``position`` / ``orientation`` choose the parts (position rows x, y, z first, then
    orientation rows rx, ry, rz); ``indices`` selects among those rows. Until
    :meth:`set_target` is called, the target is the pose at the first tick (hold), its
    position moved by ``hold_offset`` [m, base axes] (default zero; e.g. a reach target
    relative to where the hand starts, in a stack file).
    """

    def __init__(self, robot, distal_link: str, name: str | None = None, *, base_link: str = "world",
                 position: bool = True, orientation: bool = True, point: Sequence[float] = (0.0, 0.0, 0.0),
                 hold_offset: Sequence[float] = (0.0, 0.0, 0.0), gain=1.0, indices: Sequence[int] | None = None, disabled_joints: Sequence[str] | None = None,
                 enabled_joints: Sequence[str] | None = None, active: bool = True, default_disabled: Sequence[str] = ()):
        if not (position or orientation):
            raise key_error("position", f"{name or distal_link}: a Frame task needs position and/or orientation")
        self.position, self.orientation = bool(position), bool(orientation)
        self.dim = 3 * (self.position + self.orientation)
        self.unit = "m" if not self.orientation else ("1" if not self.position else "m | 1")
        self.distal_link = distal_link
        self._fid = _frame_id(robot, distal_link, "distal_link")
        self.base_link = base_link
        self._bid = None if base_link == "world" else _frame_id(robot, base_link, "base_link")
        self.set_point(point)
        self.hold_offset = finite_vector(hold_offset, "hold_offset", 3)  # m, base axes
        self._twist = np.zeros(6)  # target twist [m/s, rad/s], base axes
        self._moving = False  # whether the twist is non-zero
        self._J = np.zeros((self.dim, robot.nv))
        super().__init__(robot, name or distal_link, gain=gain, indices=indices, disabled_joints=disabled_joints,
                         enabled_joints=enabled_joints, active=active, default_disabled=default_disabled)
        self.p_des: np.ndarray | None = None  # m, base axes
        self.R_des: np.ndarray | None = None
        self._we = 1.0

    @classmethod
    def examples(cls, robot):
        arms = [f for f in ("arm1_7", "arm2_7") if f in robot.frame_names]
        if not arms:
            link = robot.frame_names[-1]
            return [cls(robot, link), cls(robot, link, name="point", point=(0.05, 0.02, 0.1), orientation=False)]
        return [cls(robot, arms[0]),
                cls(robot, arms[-1], name="relative", base_link="pelvis", point=(0.05, 0.02, 0.1)),
                cls(robot, "wheel_1", name="wheel_in_torso", orientation=False, base_link="torso_2", indices=[0, 2]),
                cls(robot, "torso_2", name="torso_orientation", position=False)]

    # ------------------------------------------------------------------ online changes
    def set_point(self, point_local: Sequence[float]) -> None:
        """Move the task point to ``point_local`` [m, distal-link axes] (the target is kept)."""
        self.point = finite_vector(point_local, "point", 3)
        self._point = self.point if self.point.any() else None  # None: the frame origin (no offset term)

    def set_target(self, value, velocity=None) -> None:
        """Target pose in the base frame: a pin.SE3, a 4×4 transform, a position (3,) or a rotation (3, 3).

        ``velocity``: the target's twist [v (m/s), ω (rad/s)] in base axes, (6,), or the
        task's part only ((3,) for a position- or orientation-only task).
        """
        p, R = None, None
        if isinstance(value, pin.SE3) and velocity is None and self.position and self.orientation:
            p, R = value.translation.copy(), value.rotation.copy()  # pinocchio's are views of the SE3
            if not (np.isfinite(p).all() and kin.is_rotation(R)):
                raise InvalidInput(f"{self.name}: the target is not a finite rigid transform: {value}")
            self.p_des, self.R_des = p, R
            if self._moving:
                self._twist, self._moving = np.zeros(6), False
            return
        if isinstance(value, pin.SE3):
            p, R = value.translation, value.rotation
        else:
            arr = finite_array(value, "target", ((4, 4), (3,), (3, 3)), self.name)
            if arr.shape == (4, 4):
                p, R = arr[:3, 3], arr[:3, :3]
            elif arr.shape == (3,):
                p = arr
            else:
                R = arr
        if p is not None and not self.position and R is None:
            raise InvalidInput(f"{self.name}: an orientation-only task takes a rotation (3, 3), a 4x4 transform or a pin.SE3, not a position")
        if R is not None and not self.orientation and p is None:
            raise InvalidInput(f"{self.name}: a position-only task takes a position (3,), a 4x4 transform or a pin.SE3, not a rotation")
        if p is not None:
            p = finite_vector(p, "target", 3, self.name).copy()
        if R is not None:
            R = np.array(R, dtype=float)
            if not kin.is_rotation(R):
                raise InvalidInput(f"{self.name}: the target rotation is not a rotation matrix: {R.tolist()}")
        v6 = np.zeros(6)
        if velocity is not None:
            v = finite_vector(velocity, "velocity", owner=self.name)
            if v.shape[0] == 6:
                v6 = v
            elif v.shape[0] == 3 and self.dim == 3:
                v6[0:3] = v if self.position else 0.0
                v6[3:6] = v if not self.position else 0.0
            else:
                raise key_error("velocity", f"{self.name}: velocity must be a twist (6,) [m/s, rad/s]"
                                + (" or (3,)" if self.dim == 3 else "") + f", got {v.shape[0]} entries")
        if p is not None:
            self.p_des = p
        if R is not None:
            self.R_des = R
        self._twist = v6
        self._moving = bool(v6.any())

    # ------------------------------------------------------------------ math
    def _kinematics(self):
        robot = self.robot
        p, R, Jv, Jw = kin.point_world(robot, self._fid, self._point)
        if self._bid is None:
            return p, R, Jv, Jw
        return kin.relative(p, R, Jv, Jw, kin.point_world(robot, self._bid, None))

    def _state(self):
        p, R, Jv, Jw = self._kinematics()
        if self.p_des is None:
            self.p_des = p + self.hold_offset
        if self.R_des is None:
            self.R_des = R.copy()
        return p, R, Jv, Jw

    def evaluate(self) -> tuple[np.ndarray, np.ndarray]:
        p, R, Jv, Jw = self._state()
        J = self._J  # the task's buffer (the stack copies the rows)
        if self.position:
            J[:3] = Jv
            if not self.orientation:
                return self.p_des - p, J
        eo, self._we = kin.orientation_error(self.R_des, R)
        np.matmul(kin.orientation_error_rate_map(eo, self._we), Jw, out=J[3 if self.position else 0 :])
        if not self.position:
            return eo, J
        e = np.empty(6)
        np.subtract(self.p_des, p, out=e[:3])
        e[3:] = eo
        return e, J


    def scaled_error(self) -> np.ndarray:
        """Position rows: e_p. Orientation rows: w_e·e_o, which bounds the command (see the module docstring)."""
        if not self.orientation:
            return self.error
        out = self.error.copy()
        out[3 if self.position else 0 :] *= self._we
        return out

    @property
    def target_velocity(self) -> np.ndarray:
        """The target's twist (6,) [v m/s, ω rad/s] in base axes, as last set (zeros if none)."""
        return self._twist.copy()

    def feedforward(self) -> np.ndarray | None:
        if not self._moving:
            return None
        parts = []
        if self.position:
            parts.append(self._twist[:3])
        if self.orientation:
            e = self.error[3:] if self.position else self.error
            parts.append(kin.target_rate_map(e, self._we) @ self._twist[3:])
        return np.concatenate(parts) if len(parts) > 1 else parts[0]

    # ------------------------------------------------------------------ display
    def row_labels(self) -> list[str]:
        return (["x", "y", "z"] if self.position else []) + (["rx", "ry", "rz"] if self.orientation else [])

    def errors(self) -> list[tuple[str, float, str]]:
        if not self._computed:
            return []
        out = []
        sel = set(self.indices.tolist())
        if self.position:
            rows = [i for i in range(3) if i in sel]
            if rows:
                out.append(("position", float(np.linalg.norm(self.error[rows])), "m"))
        if self.orientation:
            off = 3 if self.position else 0
            rows = [i for i in range(off, off + 3) if i in sel]
            if len(rows) == 3:
                s = min(1.0, float(np.linalg.norm(self.error[rows])))
                out.append(("orientation", 2.0 * float(np.arcsin(s)), "rad"))
            elif rows:  # some rows only: the quaternion error's selected components, not an angle
                out.append(("orientation rows", float(np.linalg.norm(self.error[rows])), "1"))
        return out

    def describe(self) -> str:
        base = "" if self.base_link == "world" else f" in {self.base_link}"
        return f"{super().describe()}({self.distal_link}{base})"
