"""The Python oracle of the compiled tick: the built-in terms' rows from their parameters.

The math wbqp's terms had in Python before the compiled core (wbqp/cpp/terms.cpp) took it
over, kept here to test the C++ against: each type's rows computed with pinocchio's Python
bindings from the parameters of a wbqp term, its held targets and anchors kept by the oracle
itself, and a controller (:class:`OracleController`) that assembles them into levels as
:class:`wbqp.Stack` does and solves them with :mod:`wbqp.hqp`. The equations and their
derivations are in the docstrings of the terms' classes.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from scipy.spatial import ConvexHull

from wbqp import constraints, tasks
from wbqp.hqp import Level, Solver
from wbqp.tasks._kinematics import spin_axis_local

ICR_MAX = 1.0e3  # m (wbqp.control.steering.ICR_MAX)
LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


# ---------------------------------------------------------------------- the kinematics of the frame-type terms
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


def plane_basis(n: np.ndarray) -> np.ndarray:
    """(2, 3): an orthonormal basis (t_a, t_b) of the plane ⊥ n, t_a × t_b = n; t_a = world x projected when possible."""
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    ta = a - n * (n @ a)
    ta /= np.linalg.norm(ta)
    return np.vstack([ta, np.cross(n, ta)])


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





def wrap(angle):
    return (np.asarray(angle, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi


def steering_angles(twist, p, current=None, limits=None, relative_velocity=None, dead_zone=0.0):
    """ICR steering (report eq. 27–29, eq. 28's sign corrected), as wbqp.control.steering computed it in Python."""
    vx, vy, w = (float(v) for v in twist)
    n = p.shape[0]
    c = None if w == 0.0 else np.array([-vy / w, vx / w])
    if c is not None and np.hypot(*c) <= ICR_MAX:
        v = np.column_stack([-w * (p[:, 1] - c[1]), w * (p[:, 0] - c[0])])
    else:
        v = np.column_stack([vx - w * p[:, 1], vy + w * p[:, 0]])
    if relative_velocity is not None:
        v = v + relative_velocity
    speed = np.hypot(v[:, 0], v[:, 1])
    beta = np.arctan2(v[:, 1], v[:, 0])
    travel = float(np.arctan2(vy, vx)) if (vx or vy) else 0.0
    beta = travel + wrap(beta - travel)
    held = np.zeros(n) if current is None else current
    out = np.where(speed > dead_zone, beta, held)
    for i in np.flatnonzero(speed > dead_zone):
        out[i] = _best_flip(beta[i], None if current is None else current[i], None if limits is None else limits[i])
    return out


def _best_flip(beta, current, limits):
    ref = beta if current is None else current
    base = ref + wrap(beta - ref)
    k = np.arange(-4, 5)
    cands = base + np.pi * k
    tie = 1e-9 * np.abs(k)
    if limits is not None:
        inside = (cands >= limits[0]) & (cands <= limits[1])
        if not inside.any():
            return float(cands[np.argmin(np.maximum(limits[0] - cands, cands - limits[1]) + tie)])
        cands, tie = cands[inside], tie[inside]
    return float(cands[np.argmin(np.abs(cands - ref) + tie)])


def _task_rows(term, e, J, scaled=None, ff=None):
    """A = J[rows] with the masked columns zeroed, b = K·ẽ[rows] + ė_des[rows] (report eq. 17, convergent sign)."""
    idx = term.indices
    scaled = e if scaled is None else scaled
    b = term.gain * scaled[idx]
    if ff is not None:
        b = b + ff[idx]
    A = J[idx].copy()
    if term._masked is not None:
        A[:, term._masked] = 0.0
    return A, b


def _ff(term):
    v = term._velocity
    return v if v.any() else None


_P = np.array([[0.0, 1.0], [-1.0, 0.0]])


class Oracle:
    """Rows of wbqp's built-in terms in Python; ``state`` holds what a term takes at its first tick."""

    def __init__(self, robot, stack=None, dt: float = 1e-3):
        self.robot, self.stack, self.dt = robot, stack, dt
        self.state: dict = {}  # by term (held, so that a new term never takes a removed one's state)

    def _st(self, term) -> dict:
        return self.state.setdefault(term, {})

    # ------------------------------------------------------------------ tasks
    def frame(self, term):
        robot, st = self.robot, self._st(term)
        p, R, Jv, Jw = point_world(robot, term._fid, term.point if term.point.any() else None)
        if term._bid is not None:
            p, R, Jv, Jw = relative(p, R, Jv, Jw, point_world(robot, term._bid, None))
        if "p" not in st:  # a target set by set_target, else the first tick's pose (+ the hold offset)
            st["p"] = term.p_des if term.p_des is not None else p + term.hold_offset
            st["R"] = term.R_des if term.R_des is not None else R.copy()
        if term.p_des is not None:
            st["p"] = term.p_des
        if term.R_des is not None:
            st["R"] = term.R_des
        parts_e, parts_J, parts_s, parts_f = [], [], [], []
        twist = term.target_velocity
        if term.position:
            ep = st["p"] - p
            parts_e.append(ep), parts_J.append(Jv), parts_s.append(ep), parts_f.append(twist[:3])
        if term.orientation:
            eo, we = orientation_error(st["R"], R)
            parts_e.append(eo), parts_J.append(orientation_error_rate_map(eo, we) @ Jw)
            parts_s.append(we * eo), parts_f.append(target_rate_map(eo, we) @ twist[3:])
        e, J = np.concatenate(parts_e), np.vstack(parts_J)
        st["e"] = e
        ff = np.concatenate(parts_f) if twist.any() else None
        return e, _task_rows(term, e, J, np.concatenate(parts_s), ff)

    def footprint(self, term):
        robot, st = self.robot, self._st(term)
        base = None if term._bid is None else point_world(robot, term._bid, np.zeros(3))
        X, J = np.zeros(term.dim), np.zeros((term.dim, robot.nv))
        for i, fid in enumerate(term._fids):
            p, _, Jv, _ = relative(*point_world(robot, fid, np.zeros(3)), base)
            X[2 * i : 2 * i + 2], J[2 * i : 2 * i + 2] = p[:2], Jv[:2]
        if term.target is not None:
            st["target"] = term.target
        st.setdefault("target", X.copy())
        e = st["target"] - X
        return e, _task_rows(term, e, J, ff=_ff(term))

    def support_polygon(self, term):
        robot, st = self.robot, self._st(term)
        frames, offsets = term._point_set()  # wheel centres (offset 0) and contact points offset in their frames
        pts = np.array([(robot.data.oMf[f].translation + robot.data.oMf[f].rotation @ o)[:2]
                        for f, o in zip(frames, offsets)])
        order = st.get("order")
        if order is not None:
            V = pts[order]
            d = np.roll(V, -1, axis=0) - V
            turns = d[:, 0] * np.roll(d, -1, axis=0)[:, 1] - d[:, 1] * np.roll(d, -1, axis=0)[:, 0]
            nrm = d @ _P.T
            inside = (pts @ nrm.T) - np.einsum("ij,ij->i", nrm, V) <= 1e-12 * (1 + np.abs(pts).max())
            if not ((turns > 0).all() and inside.all()):
                order = None
        if order is None:
            order = st["order"] = ConvexHull(pts).vertices
        a = pts[order]
        d = np.roll(a, -1, axis=0) - a
        length = np.linalg.norm(d, axis=1)
        nrm = (d @ _P.T) / length[:, None]
        c = robot.com()[:2]
        g = np.einsum("ij,ij->i", nrm, c - a)
        Jc = robot.com_jacobian()[:2]
        Jw = []
        for f, o in zip(frames, offsets):
            J = pin.getFrameJacobian(robot.model, robot.data, f, LWA)
            Jw.append((J[:3] - pin.skew(robot.data.oMf[f].rotation @ o) @ J[3:])[:2])
        C = np.empty((len(order), robot.nv))
        for e, (i, j) in enumerate(zip(order, np.roll(order, -1))):
            r = c - pts[i]
            proj = r - nrm[e] * (nrm[e] @ r)
            C[e] = nrm[e] @ (Jc - Jw[i]) + (proj @ _P) @ (Jw[j] - Jw[i]) / length[e]
        return g, (C, np.full(len(order), -np.inf), term.gain * (-term.margin - g))

    def steering(self, term):
        robot, st, n, dt = self.robot, self._st(term), term.normal, self.dt
        T = plane_basis(n)
        ob = robot.data.oMf[term._bid]
        xb = ob.rotation[:, 0]
        xT = xb - n * (n @ xb)
        nx2 = float(xT @ xT)
        h = xT / np.sqrt(nx2)
        lat = np.cross(n, h)
        Jb = pin.getFrameJacobian(robot.model, robot.data, term._bid, LWA)[3:]
        row_b = -(np.cross(n, xT) / nx2) @ pin.skew(xb) @ Jb
        psi_b = np.arctan2(T[1] @ xb, T[0] @ xb)
        m = term.dim
        J, heading, points = np.zeros((m, robot.nv)), np.zeros(m), np.zeros((m, 2))
        steer_v = np.array([robot.v_index(w.steering_joint) for w in term.wheels])
        steer_q = np.array([robot.q_index(w.steering_joint).start for w in term.wheels])
        for i, w in enumerate(term.wheels):
            fid = robot.frame_id(w.wheel)
            oMf = robot.data.oMf[fid]
            u = oMf.rotation @ spin_axis_local(robot, w)
            d = float(w.forward_sign) * np.cross(u, n)
            Jw = pin.getFrameJacobian(robot.model, robot.data, fid, LWA)[3:]
            J[i] = float(w.forward_sign) * (np.cross(n, d) / float(d @ d)) @ pin.skew(n) @ pin.skew(u) @ Jw - row_b
            heading[i] = wrap(np.arctan2(T[1] @ d, T[0] @ d) - psi_b)
            p = oMf.translation - robot.wheel_radius * n - ob.translation
            points[i] = (h @ p, lat @ p)
        if st.get("command") is None:
            st["command"] = heading.copy()
        command = st["command"]
        if term.twist_from is None:
            twist = term._twist
        else:  # the source's target twist (world) + its K·e, in the base heading frame
            src = self.stack.task(term.twist_from)
            v6 = src.target_velocity
            e = self.state.get(src, {}).get("e")
            if term.feedback and e is not None:
                k = np.zeros(src.dim)
                k[src.indices] = src.gain
                if src.position:
                    v6[:3] += k[:3] * e[:3]
                if src.orientation:
                    o = 3 if src.position else 0
                    v6[3:] += 2.0 * k[o : o + 3] * e[o : o + 3]
            twist = np.array([h @ v6[:3], lat @ v6[:3], n @ v6[3:]])
        if term.preview is not None and max(np.hypot(twist[0], twist[1]), abs(twist[2])) < term.dead_zone:
            twist = term.preview
        if term.footprint_from is not None:
            src = self.stack.task(term.footprint_from)
            target = self.state.get(src, {}).get("target")
            if target is not None:
                names = [w.wheel for w in src.wheels]
                xy = target.reshape(-1, 2)
                st["footprint"] = np.array([xy[names.index(w.wheel)] for w in term.wheels])
        if st.get("footprint") is None:
            st["footprint"] = points.copy()
        rel = term.regulation_gain * (st["footprint"] - points)
        psi = command - wrap(command - heading)
        s = J[np.arange(m), steer_v]
        q = robot.q
        lo = robot.model.lowerPositionLimit[steer_q] + term.limit_margin - q[steer_q]
        hi = robot.model.upperPositionLimit[steer_q] - term.limit_margin - q[steer_q]
        lim = np.column_stack([np.minimum(psi + s * lo, psi + s * hi), np.maximum(psi + s * lo, psi + s * hi)])
        lim[np.abs(s) < 0.1] = [-1e3, 1e3]
        desired = steering_angles(twist, points, current=command, limits=lim, relative_velocity=rel,
                                  dead_zone=term.dead_zone)
        step = np.clip(desired - command, -term.rate_limit * dt, term.rate_limit * dt)
        st["command"] = command = command + step
        e = wrap(command - heading)
        idx = term.indices
        A = J[idx].copy()
        if term._masked is not None:
            A[:, term._masked] = 0.0
        bound = term.rate_limit * np.abs(s)[idx]
        return e, (A, np.clip(step[idx] / dt + term.gain * e[idx], -bound, bound))

    def com(self, term):
        robot, st = self.robot, self._st(term)
        c = robot.com()
        target = term.target
        if "target" not in st:
            st["target"] = c.copy() if target is None else np.where(np.isnan(target), c, target)
        elif target is not None and not np.isnan(target).any():
            st["target"] = target
        e = st["target"] - c
        return e, _task_rows(term, e, robot.com_jacobian(), ff=_ff(term))

    def posture(self, term):
        robot = self.robot
        e = pin.difference(robot.model, robot.q, term.reference)[term._v]
        S = np.zeros((term.dim, robot.nv))
        S[np.arange(term.dim), term._v] = 1.0
        return e, _task_rows(term, e, S, ff=_ff(term))

    def joint_velocity(self, term):
        robot = self.robot
        S = np.zeros((term.dim, robot.nv))
        S[np.arange(term.dim), [robot.v_index(j) for j in term.joints]] = 1.0
        e = np.zeros(term.dim)
        return e, _task_rows(term, e, S, ff=_ff(term))

    def contact(self, term, rolling: bool):
        robot, st = self.robot, self._st(term)
        r, n, T = robot.wheel_radius, term.normal, plane_basis(term.normal)
        names = [w.wheel for w in term.wheels]
        # a wheel taken out of contact loses its anchor (put back, it is anchored anew)
        anchors = st["anchors"] = {w: a for w, a in st.get("anchors", {}).items() if w in names}
        per = 3 if rolling else 5
        e, J = np.zeros(per * len(term.wheels)), np.zeros((per * len(term.wheels), robot.nv))
        for i, w in enumerate(term.wheels):
            fid = robot.frame_id(w.wheel)
            oMf = robot.data.oMf[fid]
            set_p = term._native.anchor(i)
            a = anchors.setdefault(w.wheel, [None, None])
            if set_p is not None:
                a[0] = set_p
            elif a[0] is None:
                a[0] = oMf.translation - r * n
            if a[1] is None:
                a[1] = oMf.rotation.copy()
            J6 = pin.getFrameJacobian(robot.model, robot.data, fid, LWA)
            k = per * i
            if rolling:
                J[k : k + 2] = T @ (J6[:3] + r * (pin.skew(n) @ J6[3:]))
                J[k + 2] = n @ J6[:3]
                e[k + 2] = n @ (a[0] - (oMf.translation - r * n))
                continue
            e[k : k + 3] = a[0] + r * n - oMf.translation
            J[k : k + 3] = J6[:3]
            eo, we = orientation_error(a[1], oMf.rotation)
            e[k + 3 : k + 5] = T @ eo
            J[k + 3 : k + 5] = (T @ orientation_error_rate_map(eo, we)) @ J6[3:]
        return e, _task_rows(term, e, J, ff=_ff(term))

    def camber(self, term):
        robot, n = self.robot, term.normal
        e, J = np.zeros(term.dim), np.zeros((term.dim, robot.nv))
        for i, w in enumerate(term.wheels):
            fid = robot.frame_id(w.wheel)
            u = robot.data.oMf[fid].rotation @ term._axes[i]
            e[i] = -(n @ u)
            J[i] = np.cross(u, n) @ pin.getFrameJacobian(robot.model, robot.data, fid, LWA)[3:]
        return e, _task_rows(term, e, J, ff=_ff(term))

    # ------------------------------------------------------------------ dispatch
    def rows(self, term):
        """(e or g, (A, b) or (C, lower, upper)) of ``term`` at the robot's configuration."""
        robot = self.robot
        if isinstance(term, tasks.Frame):
            return self.frame(term)
        if isinstance(term, tasks.CoM):
            return self.com(term)
        if isinstance(term, tasks.Posture):
            return self.posture(term)
        if isinstance(term, tasks.WheelFootprint):
            return self.footprint(term)
        if isinstance(term, tasks.Steering):
            return self.steering(term)
        if isinstance(term, constraints.CoMSupportPolygon):
            return self.support_polygon(term)
        if isinstance(term, tasks.JointVelocity):
            return self.joint_velocity(term)
        if isinstance(term, constraints.Contact):
            return self.contact(term, isinstance(term, constraints.RollingContact))
        if isinstance(term, constraints.Camber):
            return self.camber(term)
        if isinstance(term, constraints.JointPositionLimits):
            g = robot.q[term._q]
            C = np.zeros((len(term.joints), robot.nv))
            C[np.arange(len(term.joints)), [robot.v_index(j) for j in term.joints]] = 1.0
            v_lo, v_hi = term.speed_range()  # outside its range a joint comes back at its velocity limit
            below, above = term.q_min - g, term.q_max - g
            lower, upper = term.gain * below, term.gain * above
            under, over = below > 0, above < 0
            lower[under] = np.minimum(below[under] / self.dt, v_hi[under])
            upper[under] = np.maximum(upper[under], lower[under])
            upper[over] = np.maximum(above[over] / self.dt, v_lo[over])
            lower[over] = np.minimum(lower[over], upper[over])
            return g, (C, lower, upper)
        if isinstance(term, constraints.JointVelocityLimits):
            C = np.zeros((len(term.joints), robot.nv))
            C[np.arange(len(term.joints)), [robot.v_index(j) for j in term.joints]] = 1.0
            return None, (C, -term.scale * term.v_max, term.scale * term.v_max)
        raise TypeError(f"the oracle has no rows for {type(term).__name__}")


class OracleController:
    """IKController's tick in Python on the oracle's rows: levels as wbqp.Stack builds them, wbqp.hqp's solver."""

    def __init__(self, robot, stack, dt: float, backend: str = "native"):
        self.robot, self.stack, self.dt = robot, stack, dt
        self.oracle = Oracle(robot, stack, dt)
        self.solver = Solver(backend, on_failure="partial")
        self.rows: dict = {}

    def _level(self, terms, name, damping=(0.0, np.inf), hard=False):
        eq, ineq, w_eq, w_in = [], [], [], []
        for term in terms:
            if not term.active:
                continue
            rows = self.rows[term]
            m = rows[0].shape[0]
            w = 1.0 if hard else self.stack.weight(term.name)
            w = np.full(m, float(w)) if np.ndim(w) == 0 else np.asarray(w, dtype=float)
            own = term.row_weights()
            w = w * own if own is not None else w
            (eq if len(rows) == 2 else ineq).append(rows)
            (w_eq if len(rows) == 2 else w_in).append(w)
        if not eq and not ineq:
            return None
        A = np.vstack([r[0] for r in eq]) if eq else None
        b = np.concatenate([r[1] for r in eq]) if eq else None
        C = np.vstack([r[0] for r in ineq]) if ineq else None
        lo = np.concatenate([r[1] for r in ineq]) if ineq else None
        hi = np.concatenate([r[2] for r in ineq]) if ineq else None
        weights = None if hard else np.concatenate(w_eq + w_in)
        return Level(A, b, C, lo, hi, weights, name, damping=damping[0], step_limit=damping[1])

    def step(self, q, t: float):
        robot = self.robot
        robot.update(q)
        terms = [term for term in self.stack.tasks() + self.stack.constraints() if term.active]
        for term in terms:
            if term._trajectory is not None:
                term._follow(t)
        self.rows = {term: self.oracle.rows(term)[1] for term in sorted(terms, key=lambda term: term._late)}
        levels = []
        for k, level in enumerate(self.stack.levels):
            lvl = self._level(level, f"level {k + 1}", self.stack.damping(k + 1))
            if lvl is not None:
                levels.append(lvl)
        hard = self._level(self.stack.constraints(), "hard", hard=True)
        if not levels:
            levels = [Level(A=np.zeros((1, robot.nv)), b=np.zeros(1), name="empty")]
        x = self.solver.solve(levels, hard, costs=False).x
        return x, pin.integrate(robot.model, robot.q, x * self.dt)
