"""Map joint vectors between pinocchio and MuJoCo, by joint name.

The two libraries order joints differently and give continuous (wheel) joints a
different nq (pinocchio 2: cos, sin; MuJoCo 1: the angle). The free joint differs
too:

============  =====================================  =====================================
quantity      pinocchio free-flyer                   MuJoCo free joint
============  =====================================  =====================================
position      p_world (3), quaternion (x, y, z, w)   p_world (3), quaternion (w, x, y, z)
velocity      v_origin in **base** axes, ω in base    v_origin in **world** axes, ω in base
============  =====================================  =====================================

The maps are index arrays built once, so a conversion is a few numpy gathers.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from .errors import InvalidInput, JointNotFound


class JointMap:
    """Index maps between a :class:`wbqp.RobotModel` and a ``mujoco.MjModel``.

    Every pinocchio joint must exist in MuJoCo under the same name; the
    pinocchio free-flyer maps to the MuJoCo free joint (the first one).
    """

    def __init__(self, robot, mj_model):
        import mujoco

        self.robot = robot
        self.mj_model = mj_model
        model = robot.model
        mj_names = [mj_model.joint(i).name for i in range(mj_model.njnt)]
        free = [i for i in range(mj_model.njnt) if mj_model.jnt_type[i] == mujoco.mjtJoint.mjJNT_FREE]
        self.mj_nq, self.mj_nv = mj_model.nq, mj_model.nv
        self._free = None
        if robot.floating:
            if not free:
                raise InvalidInput("the pinocchio model has a free-flyer but the MuJoCo model has no free joint")
            self._free = (int(mj_model.jnt_qposadr[free[0]]), int(mj_model.jnt_dofadr[free[0]]))
        scalar_pin_q, scalar_mj_q, cont_pin_q, cont_mj_q, pin_v, mj_v = [], [], [], [], [], []
        for name in robot.actuated_joint_names:
            if name not in mj_names:
                raise JointNotFound(name, mj_names, context="the MuJoCo model")
            j = model.joints[robot.joint_id(name)]
            mj_id = mj_names.index(name)
            qa, va = int(mj_model.jnt_qposadr[mj_id]), int(mj_model.jnt_dofadr[mj_id])
            (cont_pin_q if j.nq == 2 else scalar_pin_q).append(j.idx_q)
            (cont_mj_q if j.nq == 2 else scalar_mj_q).append(qa)
            pin_v.append(j.idx_v)
            mj_v.append(va)
        self._sq = (np.array(scalar_pin_q, int), np.array(scalar_mj_q, int))
        self._cq = (np.array(cont_pin_q, int), np.array(cont_mj_q, int))
        self._v = (np.array(pin_v, int), np.array(mj_v, int))
        #: MuJoCo dof index of each name of ``robot.actuated_joint_names`` (for qfrc_applied, qvel).
        self.actuated_dofs = self._v[1].copy()
        #: MuJoCo actuator index for each name of ``robot.actuated_joint_names`` that has one (else -1).
        self.actuator_index = np.array(
            [_actuator_of(mj_model, name) for name in robot.actuated_joint_names], dtype=int
        )

    # ------------------------------------------------------------------ q
    def q_to_mujoco(self, q: np.ndarray) -> np.ndarray:
        """pinocchio q (nq,) → MuJoCo qpos (mj nq,)."""
        q = np.asarray(q, dtype=float)
        self._check(q, self.robot.nq, "q")
        qpos = np.zeros(self.mj_nq)
        if self._free:
            a = self._free[0]
            qpos[a : a + 3] = q[:3]
            qpos[a + 3] = q[6]
            qpos[a + 4 : a + 7] = q[3:6]
        qpos[self._sq[1]] = q[self._sq[0]]
        pc = self._cq[0]
        qpos[self._cq[1]] = np.arctan2(q[pc + 1], q[pc])
        return qpos

    def q_from_mujoco(self, qpos: np.ndarray) -> np.ndarray:
        """MuJoCo qpos (mj nq,) → pinocchio q (nq,); wheel angles become (cos, sin)."""
        qpos = np.asarray(qpos, dtype=float)
        self._check(qpos, self.mj_nq, "qpos")
        q = pin.neutral(self.robot.model)
        if self._free:
            a = self._free[0]
            q[:3] = qpos[a : a + 3]
            quat = qpos[a + 3 : a + 7] / np.linalg.norm(qpos[a + 3 : a + 7])
            q[3:6], q[6] = quat[1:], quat[0]
        q[self._sq[0]] = qpos[self._sq[1]]
        angle = qpos[self._cq[1]]
        q[self._cq[0]], q[self._cq[0] + 1] = np.cos(angle), np.sin(angle)
        return q

    # ------------------------------------------------------------------ v
    def v_to_mujoco(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """pinocchio v (nv,) at q → MuJoCo qvel (mj nv,). The base linear velocity is rotated to world axes."""
        v = np.asarray(v, dtype=float)
        self._check(v, self.robot.nv, "v")
        qvel = np.zeros(self.mj_nv)
        if self._free:
            d = self._free[1]
            R = pin.Quaternion(np.asarray(q[3:7], dtype=float)).normalized().matrix()
            qvel[d : d + 3] = R @ v[:3]
            qvel[d + 3 : d + 6] = v[3:6]
        qvel[self._v[1]] = v[self._v[0]]
        return qvel

    def v_from_mujoco(self, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
        """MuJoCo qvel (mj nv,) at qpos → pinocchio v (nv,)."""
        qvel = np.asarray(qvel, dtype=float)
        self._check(qvel, self.mj_nv, "qvel")
        v = np.zeros(self.robot.nv)
        if self._free:
            a, d = self._free
            w, x, y, z = np.asarray(qpos[a + 3 : a + 7], dtype=float)
            R = pin.Quaternion(w, x, y, z).normalized().matrix()
            v[:3] = R.T @ qvel[d : d + 3]
            v[3:6] = qvel[d + 3 : d + 6]
        v[self._v[0]] = qvel[self._v[1]]
        return v

    @staticmethod
    def _check(x: np.ndarray, n: int, name: str) -> None:
        if x.shape != (n,):
            raise InvalidInput(f"{name} has shape {x.shape}, expected ({n},)")


def _actuator_of(mj_model, joint_name: str) -> int:
    import mujoco

    jid = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_JOINT, joint_name)
    for a in range(mj_model.nu):
        if mj_model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT and mj_model.actuator_trnid[a, 0] == jid:
            return a
    return -1
