"""Shared kinematics of the frame-type tasks: points and orientations relative to a base frame.

All quantities are at the robot's current configuration (``robot.update(q)`` done).
"World" Jacobians are pinocchio's LOCAL_WORLD_ALIGNED (see :mod:`wbqp.robot`).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED  # "world" Jacobians (see wbqp.robot)


def point_world(robot, fid: int, point_local: np.ndarray | None):
    """(p, R, J_v, J_ω): the point ``point_local`` [m, frame axes; None: the origin] of frame ``fid`` in the world.

    p (3,) [m], R (3, 3) the frame's rotation, J_v (3, nv) the point's velocity Jacobian and
    J_ω (3, nv) the frame's angular-velocity Jacobian, both in world axes.
    """
    oMf = robot.data.oMf[fid]
    J = pin.getFrameJacobian(robot.model, robot.data, fid, LWA)
    R = oMf.rotation
    Jv, Jw = J[:3], J[3:]
    if point_local is not None and point_local.any():
        r = R @ point_local
        Jv = Jv - pin.skew(r) @ Jw  # v_p = v_o + ω × r
        return oMf.translation + r, R, Jv, Jw
    return oMf.translation.copy(), R, Jv, Jw  # oMf's arrays are views of pinocchio's data


def unit_normal(normal, key: str = "normal") -> np.ndarray:
    """``normal`` (3,) normalised; a zero or non-finite vector is refused (the error names ``key``)."""
    from ..terms import finite_vector, key_error

    n = finite_vector(normal, key, 3)
    norm = float(np.linalg.norm(n))
    if norm < 1e-9:
        raise key_error(key, f"{key} must be a non-zero 3-vector, got {list(normal)}")
    return n / norm


def plane_basis(n: np.ndarray) -> np.ndarray:
    """(2, 3): an orthonormal basis (t_a, t_b) of the plane ⊥ n, t_a × t_b = n; t_a = world x projected when possible."""
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    ta = a - n * (n @ a)
    ta /= np.linalg.norm(ta)
    return np.vstack([ta, np.cross(n, ta)])


def spin_axis_local(robot, spec) -> np.ndarray:
    """The spin joint's axis (3,) in the wheel link's axes (constant: the wheel link is the joint's child)."""
    data = robot.model.createData()
    J = pin.computeFrameJacobian(robot.model, data, pin.neutral(robot.model), robot.frame_id(spec.wheel),
                                 pin.ReferenceFrame.LOCAL)
    return J[3:, robot.v_index(spec.spin_joint)].copy()


def relative(p, R, Jv, Jw, base):
    """Express a point/frame (p, R, J_v, J_ω in the world) in a base frame.

    ``base`` is None (the world) or (p_b, R_b, J_v,b, J_ω,b). Returns (p_rel, R_rel, J_v,rel,
    J_ω,rel): the position and rotation in the base frame, and the Jacobians of the relative
    linear and angular velocity in base axes,
    J_v,rel = R_bᵀ(J_v − J_v,b + [p − p_b]× J_ω,b), J_ω,rel = R_bᵀ(J_ω − J_ω,b).
    """
    if base is None:
        return p, R, Jv, Jw
    pb, Rb, Jvb, Jwb = base
    d = p - pb
    return Rb.T @ d, Rb.T @ R, Rb.T @ (Jv - Jvb + pin.skew(d) @ Jwb), Rb.T @ (Jw - Jwb)


def quaternion(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix."""
    qx, qy, qz, qw = pin.Quaternion(R).coeffs()
    return np.array([qw, qx, qy, qz])


def orientation_error(R_des: np.ndarray, R: np.ndarray):
    """Report eq. 19 with the short-path sign: (e, w_e).

    With ρ = (w, v): e = w·v_des − w_des·v − v_des × v, the vector part of ρ_e = ρ_des ⊗ ρ⁻¹
    (the rotation from R to R_des, in the axes R and R_des are expressed in), and
    w_e = w_des·w + v_des·v its scalar part. ρ_e is the quaternion of R_des Rᵀ, which is how
    it is computed here (one conversion instead of two; ``tests/test_tasks.py`` checks it
    against eq. 19 term by term). Its sign is chosen so that w_e ≥ 0 (the short path:
    rotation angle θ ≤ π); then ‖e‖ = sin(θ/2).
    """
    x, y, z, w = pin.Quaternion(R_des @ R.T).coeffs().tolist()
    if w < 0.0:
        return np.array([-x, -y, -z]), -w
    return np.array([x, y, z]), w


def is_rotation(R: np.ndarray, tol: float = 1e-6) -> bool:
    """R (3, 3) finite, orthonormal within ``tol`` and of determinant +1."""
    if R.shape != (3, 3) or not np.isfinite(R).all() or np.abs(R.T @ R - _EYE3).max() > tol:
        return False
    (a, b, c), (d, e, f), (g, h, i) = R.tolist()
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g) > 0.0


_EYE3 = np.eye(3)


def orientation_error_rate_map(e: np.ndarray, w_e: float) -> np.ndarray:
    """The (3, 3) matrix E with ė = −E ω for an angular velocity ω of the frame, E = ½(w_e I + [e]×).

    Derivation: ρ_e = ρ_des ⊗ ρ*, ρ̇ = ½ ω ⊗ ρ, so ρ̇_e = −½ ρ_e ⊗ ω, whose vector part is
    −½(w_e ω + e × ω). E is invertible while w_e > 0 (angle < π); its smallest singular
    value is w_e = cos(θ/2).
    """
    x, y, z = 0.5 * e[0], 0.5 * e[1], 0.5 * e[2]
    w = 0.5 * w_e
    return np.array([[w, -z, y], [z, w, -x], [-y, x, w]])


def target_rate_map(e: np.ndarray, w_e: float) -> np.ndarray:
    """The (3, 3) matrix with ė = F ω_des for a target turning at ω_des, F = ½(w_e I − [e]×)."""
    x, y, z = 0.5 * e[0], 0.5 * e[1], 0.5 * e[2]
    w = 0.5 * w_e
    return np.array([[w, z, -y], [-z, w, x], [y, -x, w]])
