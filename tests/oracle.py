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

from wbqp import constraints, tasks
from wbqp.hqp import Level, Solver
from wbqp.tasks import _kinematics as kin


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


class Oracle:
    """Rows of wbqp's built-in terms in Python; ``state`` holds what a term takes at its first tick."""

    def __init__(self, robot):
        self.robot = robot
        self.state: dict = {}  # by term (held, so that a new term never takes a removed one's state)

    def _st(self, term) -> dict:
        return self.state.setdefault(term, {})

    # ------------------------------------------------------------------ tasks
    def frame(self, term):
        robot, st = self.robot, self._st(term)
        p, R, Jv, Jw = kin.point_world(robot, term._fid, term.point if term.point.any() else None)
        if term._bid is not None:
            p, R, Jv, Jw = kin.relative(p, R, Jv, Jw, kin.point_world(robot, term._bid, None))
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
            eo, we = kin.orientation_error(st["R"], R)
            parts_e.append(eo), parts_J.append(kin.orientation_error_rate_map(eo, we) @ Jw)
            parts_s.append(we * eo), parts_f.append(kin.target_rate_map(eo, we) @ twist[3:])
        e, J = np.concatenate(parts_e), np.vstack(parts_J)
        ff = np.concatenate(parts_f) if twist.any() else None
        return e, _task_rows(term, e, J, np.concatenate(parts_s), ff)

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
        r, n, T = robot.wheel_radius, term.normal, term._T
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
            J6 = pin.getFrameJacobian(robot.model, robot.data, fid, kin.LWA)
            k = per * i
            if rolling:
                J[k : k + 2] = T @ (J6[:3] + r * (pin.skew(n) @ J6[3:]))
                J[k + 2] = n @ J6[:3]
                e[k + 2] = n @ (a[0] - (oMf.translation - r * n))
                continue
            e[k : k + 3] = a[0] + r * n - oMf.translation
            J[k : k + 3] = J6[:3]
            eo, we = kin.orientation_error(a[1], oMf.rotation)
            e[k + 3 : k + 5] = T @ eo
            J[k + 3 : k + 5] = (T @ kin.orientation_error_rate_map(eo, we)) @ J6[3:]
        return e, _task_rows(term, e, J, ff=_ff(term))

    def camber(self, term):
        robot, n = self.robot, term.normal
        e, J = np.zeros(term.dim), np.zeros((term.dim, robot.nv))
        for i, w in enumerate(term.wheels):
            fid = robot.frame_id(w.wheel)
            u = robot.data.oMf[fid].rotation @ term._axes[i]
            e[i] = -(n @ u)
            J[i] = np.cross(u, n) @ pin.getFrameJacobian(robot.model, robot.data, fid, kin.LWA)[3:]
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
            return g, (C, term.gain * (term.q_min - g), term.gain * (term.q_max - g))
        if isinstance(term, constraints.JointVelocityLimits):
            C = np.zeros((len(term.joints), robot.nv))
            C[np.arange(len(term.joints)), [robot.v_index(j) for j in term.joints]] = 1.0
            return None, (C, -term.scale * term.v_max, term.scale * term.v_max)
        raise TypeError(f"the oracle has no rows for {type(term).__name__}")


class OracleController:
    """IKController's tick in Python on the oracle's rows: levels as wbqp.Stack builds them, wbqp.hqp's solver."""

    def __init__(self, robot, stack, dt: float, backend: str = "native"):
        self.robot, self.stack, self.dt = robot, stack, dt
        self.oracle = Oracle(robot)
        self.solver = Solver(backend, on_failure="partial")

    def _level(self, terms, name, damping=(0.0, np.inf), hard=False):
        eq, ineq, w_eq, w_in = [], [], [], []
        for term in terms:
            if not term.active:
                continue
            _, rows = self.oracle.rows(term)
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
        for term in self.stack.tasks() + self.stack.constraints():
            if term._trajectory is not None:
                term._follow(t)
        levels = []
        for k, terms in enumerate(self.stack.levels):
            lvl = self._level(terms, f"level {k + 1}", self.stack.damping(k + 1))
            if lvl is not None:
                levels.append(lvl)
        hard = self._level(self.stack.constraints(), "hard", hard=True)
        if not levels:
            levels = [Level(A=np.zeros((1, robot.nv)), b=np.zeros(1), name="empty")]
        x = self.solver.solve(levels, hard, costs=False).x
        return x, pin.integrate(robot.model, robot.q, x * self.dt)
