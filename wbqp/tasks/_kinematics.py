"""Checks and constants the terms share: unit normals, rotations, a wheel's spin axis.

The terms' kinematics themselves (points and orientations relative to a base frame, the
orientation error of report eq. 19 and its rate maps) are the compiled core's
(wbqp/cpp/terms.cpp). "World" Jacobians are pinocchio's LOCAL_WORLD_ALIGNED (see
:mod:`wbqp.robot`).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED  # "world" Jacobians (see wbqp.robot)


def unit_normal(normal, key: str = "normal", max_tilt: float | None = None) -> np.ndarray:
    """``normal`` (3,) normalised; a zero or non-finite vector is refused, and with ``max_tilt`` [rad] one
    further than that from the world z axis (the error names ``key``)."""
    from ..terms import finite_vector, key_error

    n = finite_vector(normal, key, 3)
    scale = float(np.abs(n).max())
    if scale < 1e-9:
        raise key_error(key, f"{key} must be a non-zero 3-vector, got {n.tolist()}")
    n = n / scale  # no overflow in the norm of a huge vector
    n = n / float(np.linalg.norm(n))
    if max_tilt is not None and n[2] < np.cos(max_tilt):
        raise key_error(key, f"{key} {n.round(3).tolist()} is {np.degrees(np.arccos(np.clip(n[2], -1, 1))):.0f}° from "
                        f"the world z axis; a ground normal is within {np.degrees(max_tilt):.0f}° of it")
    return n


def spin_axis_local(robot, spec) -> np.ndarray:
    """The spin joint's axis (3,) in the wheel link's axes (constant: the wheel link is the joint's child)."""
    data = robot.model.createData()
    J = pin.computeFrameJacobian(robot.model, data, pin.neutral(robot.model), robot.frame_id(spec.wheel),
                                 pin.ReferenceFrame.LOCAL)
    return J[3:, robot.v_index(spec.spin_joint)].copy()


def is_rotation(R: np.ndarray, tol: float = 1e-6) -> bool:
    """R (3, 3) finite, orthonormal within ``tol`` and of determinant +1."""
    if R.shape != (3, 3) or not np.isfinite(R).all() or np.abs(R.T @ R - _EYE3).max() > tol:
        return False
    (a, b, c), (d, e, f), (g, h, i) = R.tolist()
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g) > 0.0


_EYE3 = np.eye(3)


