"""The benchmarks' reference tick written for the peer libraries (placo, pink, mink).

The same problem for every library (issue 8; ``tasks/bench_reference.yaml`` is wbqp's own
version): CENTAURO starts at home, dt = 1 ms, and one tick sets the targets, updates the
kinematics, builds the problem, solves it and integrates the result.

* Level 1 (hard): the four wheel contact points held in the world, 3-D each. The point is
  the *material point of the rim* that touches the ground at home (wheel centre − r·z), so
  each peer's model gets a frame/site fixed in the wheel link at that point.
* Level 2: pelvis height (world z of ``pelvis``) on
  ``z0 + 0.05·sin(2π·0.5·t)`` m, pelvis orientation held at home (3-D), CoM x, y at home.
* Level 3: both hands (``arm1_8``, ``arm2_8``) held at their home 6-D poses; the *conflict*
  variant puts both 0.40 m forward (+x world), out of reach.
* Level 4: posture to home, all actuated joints.
* Joint position and velocity limits hard, from the model's limits.

The held wheel point: a 3-D hold of the rim point leaves the wheel free to turn about that
point (roll or tilt), and then the wheel centre, hence ``robot.contact_points`` (centre −
r·z), moves: by ~5 mm over the 2000 reference ticks and ~0.1 m in the conflict variant, in
all three peers, while the rim points stay within µm. wbqp's reference stack holds the
``Contact`` rows x, y, z, whose Jacobian is the wheel centre's: the centre is held and the
wheel spins freely. ``contact="centre"`` (every class, :func:`run`) holds the wheel centres
instead, the same constraint as wbqp's; ``"rim"`` (the default) is the rim point.

The peers are weighted solvers: levels 2-4 go into one objective ``Σ_k ω_k·|e_k|²`` with
ω = 100 / 10 / 0.01, the contacts are hard equality constraints, the limits are the
libraries' own. placo's ``weight`` multiplies the squared residual (checked: two
conflicting joint tasks of weights 1 and 4 meet at 0.8), while pink's and mink's ``cost``
multiplies the residual itself (their objective is ``|cost·(J·Δq + α·e)|²``), so pink and
mink get ``cost = √ω``: the three objectives are the same function.

Task gains: wbqp's are K = 10 1/s (contacts, levels 2, 3) and 1 1/s (posture). pink and
mink take a gain α ∈ [0, 1], the fraction of the error corrected per step: α = K·dt.
placo has no task gain (its tasks ask for the whole error each step). With α = K·dt and no
feed-forward, pink and mink lag the pelvis sine by up to A·ω/K ≈ 16 mm (a first-order
response, as wbqp's with the same gain); placo follows it within 1 mm.

Each class builds its tasks once; :meth:`step` only sets the moving pelvis target, solves
and integrates, and returns the configuration in **wbqp's** order (mapped by joint name).

    python benchmarks/peers.py [--ticks 2000] [--warmup 200] [--contact rim centre] [--interleave]

logs, for each importable peer, both variants and each held point, the median and p99 step
time and the errors measured with wbqp's own kinematics (contact and rim points, pelvis
height and orientation, CoM x, y, hands, limits).
"""

from __future__ import annotations

import importlib
import logging
import math
import os
import tempfile
import time
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

log = logging.getLogger(__name__)

DT = 0.001  # s
PELVIS = "pelvis"
ARMS = ("arm1_8", "arm2_8")
PELVIS_AMPLITUDE = 0.05  # m
PELVIS_FREQUENCY = 0.5  # Hz
CONFLICT_OFFSET = np.array([0.40, 0.0, 0.0])  # m, world: out of reach
W_LEVEL2, W_LEVEL3, W_POSTURE = 100.0, 10.0, 0.01  # weights of the squared residuals
K_TASK, K_POSTURE = 10.0, 1.0  # 1/s: wbqp's gains (contacts, levels 2 and 3; posture)

_INSTALL = {"placo": "pip install placo", "pink": "pip install pin-pink", "mink": "pip install mink"}
_QP_SOLVER = "daqp"


# ---------------------------------------------------------------------- the reference problem
def pelvis_height(z0: float, t: float) -> float:
    """The moving pelvis height target [m] at time ``t`` [s]."""
    return z0 + PELVIS_AMPLITUDE * math.sin(2.0 * math.pi * PELVIS_FREQUENCY * t)


def reference_targets(robot, conflict: bool) -> dict:
    """The home-derived targets of the reference tick, from wbqp's model.

    Keys: ``q_home`` (nq,), ``contacts`` (4, 3) [m] (the contact points under the wheel
    centres, ``robot.contact_points``), ``rim_offsets`` (4, 3) [m] (the same points in
    their wheel link's axes: the rim's material points), ``pelvis`` (pin.SE3 at home),
    ``pelvis_z0`` [m], ``com_xy`` (2,) [m], ``arm1``/``arm2`` (pin.SE3; 0.40 m forward
    when ``conflict``).
    """
    q = robot.home()
    arms = {}
    for key, frame in zip(("arm1", "arm2"), ARMS):
        M = robot.frame_placement(frame, q)
        if conflict:
            M.translation = M.translation + CONFLICT_OFFSET
        arms[key] = M
    pelvis = robot.frame_placement(PELVIS, q)
    return {
        "q_home": q,
        "contacts": robot.contact_points(q),
        "rim_offsets": np.array([o for _, o in contact_offsets(robot, "rim")]),
        "pelvis": pelvis,
        "pelvis_z0": float(pelvis.translation[2]),
        "com_xy": robot.com(q)[:2].copy(),
        **arms,
    }


CONTACTS = ("rim", "centre")


def contact_offsets(robot, contact: str = "centre") -> list[tuple[str, np.ndarray]]:
    """(wheel link, held point in the wheel link's axes [m]) for each wheel, legs in order.

    ``contact="rim"`` (the reference): the contact point at home as a point fixed in the
    (spinning) wheel link, the rim's material point. ``"centre"``: the wheel centre (the
    link origin), which is what wbqp's ``Contact`` rows x, y, z hold (p_c = c − r·z with the
    centre's Jacobian, ``tasks/bench_reference.yaml``).
    """
    if contact not in CONTACTS:
        raise ValueError(f"contact must be one of {CONTACTS}, not {contact!r}")
    q = robot.home()
    out = []
    for wheel, p in zip(robot.wheel_frames, robot.contact_points(q)):
        M = robot.frame_placement(wheel, q)
        out.append((wheel, M.rotation.T @ (p - M.translation) if contact == "rim" else np.zeros(3)))
    return out


def contact_frame_targets(robot, contact: str = "centre") -> np.ndarray:
    """World positions (4, 3) [m] of the held points of :func:`contact_offsets` at home."""
    q = robot.home()
    return np.array([robot.frame_placement(w, q).act(o) for w, o in contact_offsets(robot, contact)])


def _contact_name(contact: str, i: int) -> str:
    return f"contact_{contact}_{i + 1}"


def _urdf_velocity_limits(xml: str) -> dict[str, float]:
    """Joint name → velocity limit [rad/s, m/s] of the URDF's moving joints that have one."""
    out = {}
    for joint in ET.fromstring(xml).iter("joint"):
        limit = joint.find("limit")
        if joint.get("type") != "fixed" and limit is not None and float(limit.get("velocity", 0.0)) > 0.0:
            out[joint.get("name")] = float(limit.get("velocity"))
    return out


def _urdf_with_contact_links(robot, contact: str) -> str:
    """wbqp's URDF plus one massless link per wheel, welded to it at the held point."""
    root = ET.fromstring(robot.description.to_urdf())
    for i, (wheel, offset) in enumerate(contact_offsets(robot, contact)):
        name = _contact_name(contact, i)
        ET.SubElement(root, "link", name=name)
        joint = ET.SubElement(root, "joint", name=f"{name}_joint", type="fixed")
        ET.SubElement(joint, "parent", link=wheel)
        ET.SubElement(joint, "child", link=name)
        ET.SubElement(joint, "origin", xyz=" ".join(repr(float(x)) for x in offset), rpy="0 0 0")
    return ET.tostring(root, encoding="unicode")


class _PinMap:
    """Gathers a q of another pinocchio model of the same robot into wbqp's order, by joint name."""

    def __init__(self, robot, model: pin.Model):
        src, dst = [], []
        for name in robot.joint_names:
            if not model.existJointName(name):
                raise KeyError(f"joint {name!r} of wbqp's model is missing from the peer's model")
            mine = robot.model.joints[robot.joint_id(name)]
            theirs = model.joints[model.getJointId(name)]
            if mine.nq != theirs.nq:
                raise ValueError(f"joint {name!r}: nq {theirs.nq} in the peer's model, {mine.nq} in wbqp's")
            src.extend(range(theirs.idx_q, theirs.idx_q + theirs.nq))
            dst.extend(range(mine.idx_q, mine.idx_q + mine.nq))
        self.nq = robot.nq
        self._src, self._dst = np.array(src, int), np.array(dst, int)
        if model.nq != robot.nq or len(set(dst)) != robot.nq:
            raise ValueError(f"the peer's model has nq = {model.nq}, wbqp's {robot.nq}")

    def to_wbqp(self, q_peer: np.ndarray) -> np.ndarray:
        q = np.empty(self.nq)
        q[self._dst] = q_peer[self._src]
        return q

    def from_wbqp(self, q: np.ndarray) -> np.ndarray:
        q_peer = np.empty(self.nq)
        q_peer[self._src] = q[self._dst]
        return q_peer


def available_peers() -> dict[str, str | None]:
    """Peer name → None when its library imports, else what to do about it."""
    out = {}
    for name, module in (("placo", "placo"), ("pink+daqp", "pink"), ("mink+daqp", "mink")):
        reason = None
        try:
            importlib.import_module(module)
            if module != "placo":
                import qpsolvers

                if _QP_SOLVER not in qpsolvers.available_solvers:
                    reason = "pip install daqp (qpsolvers does not list it)"
        except ImportError as exc:
            reason = f"{_INSTALL[module]} ({exc})"
        out[name] = reason
    return out


# ---------------------------------------------------------------------- placo
class PlacoTick:
    """placo's ``KinematicsSolver`` on the reference tick.

    Formulation: one weighted QP in the configuration displacement Δq (placo's decision
    variable). Soft tasks, each ``weight·|A·Δq − b|²``: pelvis height (a position task on
    ``pelvis`` masked to world z) and orientation (an orientation task), CoM x, y (a CoM
    task masked "xy"), weight 100 each; both hands (frame tasks, position and orientation
    weight 10); posture (a joints task on every actuated joint, weight 0.01). The four
    contacts are position tasks (3-D) on links welded to the wheels at the held points
    (``contact_rim_i`` or ``contact_centre_i``, added to the URDF), configured ``"hard"``:
    equality constraints. Limits: ``enable_joint_limits(True)`` (the URDF's position limits; the
    continuous wheels have none) and ``enable_velocity_limits(True)`` (the URDF's
    velocity limits, with ``solver.dt`` = dt). The floating base is unmasked.

    Gain: placo has none; every task asks for its whole error each step (b = the full
    error), so it behaves like gain 1 per step, not K·dt. Integration: ``solve(True)``
    applies Δq to ``robot.state.q``; the next tick's ``update_kinematics`` follows it.
    """

    name = "placo"

    def __init__(self, robot, conflict: bool, dt: float = DT, *, contact: str = "centre"):
        import placo

        self.robot, self.dt, self.contact = robot, dt, contact
        self.targets = tg = reference_targets(robot, conflict)
        xml = _urdf_with_contact_links(robot, contact)
        with tempfile.TemporaryDirectory(prefix="wbqp_peers_") as tmp:
            path = os.path.join(tmp, "robot.urdf")
            with open(path, "w") as f:
                f.write(xml)
            self.placo_robot = rw = placo.RobotWrapper(path, placo.Flags.ignore_collisions)
        self._map = _PinMap(robot, rw.model)
        rw.state.q = self._map.from_wbqp(tg["q_home"])
        rw.update_kinematics()

        self.solver = solver = placo.KinematicsSolver(rw)
        solver.mask_fbase(False)
        solver.enable_joint_limits(True)
        solver.enable_velocity_limits(True)
        solver.dt = dt

        self.contacts = []
        for i, p in enumerate(contact_frame_targets(robot, contact)):
            task = solver.add_position_task(_contact_name(contact, i), p)
            task.configure(_contact_name(contact, i), "hard", 1.0)
            self.contacts.append(task)
        self._pelvis_xyz = tg["pelvis"].translation.copy()
        self.pelvis_z = solver.add_position_task(PELVIS, self._pelvis_xyz.copy())
        self.pelvis_z.mask.set_axises("z")
        self.pelvis_z.configure("pelvis_z", "soft", W_LEVEL2)
        self.pelvis_orientation = solver.add_orientation_task(PELVIS, tg["pelvis"].rotation.copy())
        self.pelvis_orientation.configure("pelvis_orientation", "soft", W_LEVEL2)
        com = np.array([*tg["com_xy"], 0.0])
        self.com = solver.add_com_task(com)
        self.com.mask.set_axises("xy")
        self.com.configure("com_xy", "soft", W_LEVEL2)
        self.arms = []
        for key, frame in zip(("arm1", "arm2"), ARMS):
            task = solver.add_frame_task(frame, tg[key].homogeneous.copy())
            task.configure(key, "soft", W_LEVEL3, W_LEVEL3)
            self.arms.append(task)
        self.posture = solver.add_joints_task()
        q0 = tg["q_home"]
        home = {}
        for name in robot.actuated_joint_names:
            s = robot.q_index(name)
            home[name] = float(q0[s][0]) if s.stop - s.start == 1 else float(math.atan2(q0[s][1], q0[s][0]))
        self.posture.set_joints(home)
        self.posture.configure("posture", "soft", W_POSTURE)

    def step(self, t: float) -> np.ndarray:
        """One tick at time ``t`` [s]; the new configuration in wbqp's order (nq,)."""
        self._pelvis_xyz[2] = pelvis_height(self.targets["pelvis_z0"], t)
        self.pelvis_z.target_world = self._pelvis_xyz
        self.placo_robot.update_kinematics()
        self.solver.solve(True)
        return self._map.to_wbqp(self.placo_robot.state.q)


# ---------------------------------------------------------------------- pink
def _pink_point_task(frame: str, target: np.ndarray, gain: float):
    """A pink task on the world position of ``frame`` (3 rows), for pink's ``constraints``.

    pink's ``constraints`` use a task's full Jacobian and error and ignore its cost, so a
    FrameTask there (even with orientation cost 0) would hold all six coordinates: the
    wheel would also be kept from turning about the contact point. This task has exactly
    the reference's three rows: e = p − p*, J = the linear rows of the frame Jacobian in
    world axes (pinocchio's LOCAL_WORLD_ALIGNED).
    """
    import pink

    class PointTask(pink.tasks.Task):
        def __init__(self):
            super().__init__(cost=1.0, gain=gain)
            self.frame, self.target, self._fid = frame, np.array(target, dtype=float), None

        def _frame_id(self, configuration):
            if self._fid is None:
                self._fid = configuration.model.getFrameId(self.frame)
            return self._fid

        def compute_error(self, configuration):
            return configuration.data.oMf[self._frame_id(configuration)].translation - self.target

        def compute_jacobian(self, configuration):
            J = pin.getFrameJacobian(configuration.model, configuration.data, self._frame_id(configuration),
                                     pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            return J[:3]

        def __repr__(self):
            return f"PointTask(frame={self.frame}, gain={self.gain})"

    return PointTask()


class PinkTick:
    """pink (``solve_ik`` with qpsolvers' ``daqp``) on the reference tick.

    Formulation: one weighted QP in Δq, objective ``Σ |cost·(J·Δq + α·e)|²`` plus pink's
    Tikhonov damping (1e-12). Costs are √ω so that the objective is wbqp's weighted one:
    pelvis a FrameTask with position cost (0, 0, 10) and orientation cost 10 (pink's frame
    errors are body twists, so the z axis is the *pelvis* z, i.e. world z while the pelvis
    stays level, and the SE(3) log couples position and orientation), CoM a ComTask with
    cost (10, 10, 0), hands FrameTasks with cost √10, posture a PostureTask with cost 0.1.
    Contacts hard: ``constraints=`` four 3-row point tasks on frames added with
    ``model.addFrame`` at the held points (see :func:`_pink_point_task` for why not
    FrameTasks), ``J·Δq = −α·e``. Gains α = K·dt:
    0.01 for contacts, levels 2 and 3, 0.001 for the posture. Limits:
    ``ConfigurationLimit`` (pink's default gain 0.5: the step may cover half the distance
    to a bound; continuous wheels unbounded) and ``VelocityLimit`` (the URDF's velocity
    limits). Integration: ``configuration.integrate_inplace(v, dt)``, which also runs the
    kinematics for the next tick.
    """

    name = "pink+daqp"

    def __init__(self, robot, conflict: bool, dt: float = DT, *, contact: str = "centre"):
        import pink
        from pink.limits import ConfigurationLimit, VelocityLimit
        from pink.tasks import ComTask, FrameTask, PostureTask

        self.robot, self.dt, self.contact = robot, dt, contact
        self.targets = tg = reference_targets(robot, conflict)
        model = pin.buildModelFromXML(robot.description.to_urdf(), pin.JointModelFreeFlyer())
        for i, (wheel, offset) in enumerate(contact_offsets(robot, contact)):
            fid = model.getFrameId(wheel)
            parent = model.frames[fid]
            placement = parent.placement * pin.SE3(np.eye(3), offset)
            model.addFrame(pin.Frame(_contact_name(contact, i), parent.parentJoint, fid, placement, pin.FrameType.OP_FRAME))
        self.model = model
        self._map = _PinMap(robot, model)
        q0 = self._map.from_wbqp(tg["q_home"])
        self.configuration = pink.Configuration(model, model.createData(), q0)

        a, a_posture = K_TASK * dt, K_POSTURE * dt
        w2, w3, w4 = math.sqrt(W_LEVEL2), math.sqrt(W_LEVEL3), math.sqrt(W_POSTURE)
        self.pelvis = FrameTask(PELVIS, position_cost=[0.0, 0.0, w2], orientation_cost=w2, gain=a)
        self._pelvis_target = tg["pelvis"].copy()
        self.pelvis.set_target(self._pelvis_target)
        self.com = ComTask(cost=[w2, w2, 0.0], gain=a)
        self.com.set_target(np.array([*tg["com_xy"], 0.0]))
        self.arms = []
        for key, frame in zip(("arm1", "arm2"), ARMS):
            task = FrameTask(frame, position_cost=w3, orientation_cost=w3, gain=a)
            task.set_target(tg[key])
            self.arms.append(task)
        self.posture = PostureTask(cost=w4, gain=a_posture)
        self.posture.set_target(q0)
        self.tasks = [self.pelvis, self.com, *self.arms, self.posture]
        self.contacts = [_pink_point_task(_contact_name(contact, i), p, a)
                         for i, p in enumerate(contact_frame_targets(robot, contact))]
        self.limits = [ConfigurationLimit(model), VelocityLimit(model)]
        self._solve_ik = pink.solve_ik

    def step(self, t: float) -> np.ndarray:
        """One tick at time ``t`` [s]; the new configuration in wbqp's order (nq,)."""
        self._pelvis_target.translation[2] = pelvis_height(self.targets["pelvis_z0"], t)
        self.pelvis.set_target(self._pelvis_target)
        c = self.configuration
        v = self._solve_ik(c, self.tasks, self.dt, solver=_QP_SOLVER, limits=self.limits, constraints=self.contacts)
        c.integrate_inplace(v, self.dt)
        return self._map.to_wbqp(c.q)


# ---------------------------------------------------------------------- mink
def _mink_point_task(model, site: str, target: np.ndarray, gain: float):
    """A mink task on the world position of ``site`` (3 rows), for mink's ``constraints``.

    As pink, mink's ``constraints`` ignore a task's cost, so a FrameTask would hold all
    six coordinates. Here e = site position − target and J = ``mj_jacSite``'s linear rows
    (world axes, MuJoCo's tangent: the free joint's linear velocity in world axes).
    """
    import mink
    import mujoco

    sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site)
    if sid < 0:
        raise KeyError(f"site {site!r} not in the MuJoCo model")

    class PointTask(mink.Task):
        def __init__(self):
            super().__init__(cost=np.ones(3), gain=gain)
            self.site, self.target = site, np.array(target, dtype=float)
            self._jac = np.zeros((3, model.nv))

        def compute_error(self, configuration):
            return configuration.data.site_xpos[sid] - self.target

        def compute_jacobian(self, configuration):
            mujoco.mj_jacSite(configuration.model, configuration.data, self._jac, None, sid)
            return self._jac.copy()

    return PointTask()


class MinkTick:
    """mink (``solve_ik`` with qpsolvers' ``daqp``) on the reference tick.

    The MuJoCo model is ``robot.description.to_mjspec()`` with one site per wheel body at
    the held point (``contact_rim_i`` or ``contact_centre_i``); q is MuJoCo's qpos (free joint: position, quaternion w, x, y,
    z; wheels one angle each), converted by joint name with ``robot.joint_map``.

    Formulation: as pink's (one weighted QP in Δq, ``Σ |cost·(J·Δq + α·e)|²`` plus mink's
    damping 1e-12, costs √ω): pelvis a FrameTask on body ``pelvis`` with position cost
    (0, 0, 10) (body axes, as pink) and orientation cost 10, a ComTask with cost
    (10, 10, 0) (``subtree_com`` of the root body: the whole robot), hands FrameTasks on
    bodies ``arm1_8``/``arm2_8`` with cost √10, a PostureTask with cost 0.1 (mink gives
    the free joint no posture cost). Contacts hard: ``constraints=`` four 3-row site
    tasks (:func:`_mink_point_task`). Gains α = K·dt as pink. Limits:
    ``ConfigurationLimit`` (mink's default gain 0.95; the wheel hinges are unlimited) and
    ``VelocityLimit`` with the URDF's velocity limits by joint name. Integration:
    ``configuration.integrate_inplace(v, dt)`` (``mj_integratePos`` then the kinematics).
    """

    name = "mink+daqp"

    def __init__(self, robot, conflict: bool, dt: float = DT, *, contact: str = "centre"):
        import mink

        self.robot, self.dt, self.contact = robot, dt, contact
        self.targets = tg = reference_targets(robot, conflict)
        spec = robot.description.to_mjspec(robot.model)
        for i, (wheel, offset) in enumerate(contact_offsets(robot, contact)):
            spec.body(wheel).add_site(name=_contact_name(contact, i), pos=offset.tolist(), size=[0.005, 0, 0])
        self.mj_model = mj = spec.compile()
        self.joint_map = robot.joint_map(mj)
        qpos0 = self.joint_map.q_to_mujoco(tg["q_home"])
        self.configuration = mink.Configuration(mj, qpos0)

        a, a_posture = K_TASK * dt, K_POSTURE * dt
        w2, w3, w4 = math.sqrt(W_LEVEL2), math.sqrt(W_LEVEL3), math.sqrt(W_POSTURE)
        self.pelvis = mink.FrameTask(PELVIS, "body", position_cost=[0.0, 0.0, w2], orientation_cost=w2, gain=a)
        self._pelvis_target = _mink_se3(tg["pelvis"])
        self.pelvis.set_target(self._pelvis_target)
        self.com = mink.ComTask(cost=[w2, w2, 0.0], gain=a)
        self.com.set_target(np.array([*tg["com_xy"], 0.0]))
        self.arms = []
        for key, frame in zip(("arm1", "arm2"), ARMS):
            task = mink.FrameTask(frame, "body", position_cost=w3, orientation_cost=w3, gain=a)
            task.set_target(_mink_se3(tg[key]))
            self.arms.append(task)
        self.posture = mink.PostureTask(mj, cost=w4, gain=a_posture)
        self.posture.set_target(qpos0)
        self.tasks = [self.pelvis, self.com, *self.arms, self.posture]
        self.contacts = [_mink_point_task(mj, _contact_name(contact, i), p, a)
                         for i, p in enumerate(contact_frame_targets(robot, contact))]
        velocities = {n: v for n, v in _urdf_velocity_limits(robot.description.to_urdf()).items()
                      if n in robot.actuated_joint_names}
        self.limits = [mink.ConfigurationLimit(mj), mink.VelocityLimit(mj, velocities)]
        self._solve_ik = mink.solve_ik

    def step(self, t: float) -> np.ndarray:
        """One tick at time ``t`` [s]; the new configuration in wbqp's order (nq,)."""
        self._pelvis_target.wxyz_xyz[6] = pelvis_height(self.targets["pelvis_z0"], t)  # (w, x, y, z, x, y, z)
        self.pelvis.set_target(self._pelvis_target)
        c = self.configuration
        v = self._solve_ik(c, self.tasks, self.dt, solver=_QP_SOLVER, limits=self.limits, constraints=self.contacts)
        c.integrate_inplace(v, self.dt)
        return self.joint_map.q_from_mujoco(c.q)


def _mink_se3(M: pin.SE3):
    import mink

    x, y, z, w = pin.Quaternion(M.rotation).coeffs()
    return mink.SE3(wxyz_xyz=np.array([w, x, y, z, *M.translation]))


PEERS = {"placo": PlacoTick, "pink+daqp": PinkTick, "mink+daqp": MinkTick}


# ---------------------------------------------------------------------- measuring
def tick_errors(robot, targets: dict, q: np.ndarray, t: float) -> dict[str, float]:
    """The errors of configuration ``q`` at time ``t``, with wbqp's kinematics.

    contact [m]: the largest distance of a contact point (``robot.contact_points``: centre
    − r·z) from its home position; rim [m]: the same for the rim's material points (fixed
    in the wheel links); pelvis_z [m], pelvis_rot [rad], com_xy [m], arm [m] (the larger
    hand position error), arm_rot [rad].
    """
    robot.update(q)
    pelvis = robot.frame_placement(PELVIS)
    rim = np.array([robot.frame_placement(w).act(o) for w, o in zip(robot.wheel_frames, targets["rim_offsets"])])
    out = {
        "contact": float(np.linalg.norm(robot.contact_points() - targets["contacts"], axis=1).max()),
        "rim": float(np.linalg.norm(rim - targets["contacts"], axis=1).max()),
        "pelvis_z": abs(float(pelvis.translation[2]) - pelvis_height(targets["pelvis_z0"], t)),
        "pelvis_rot": float(np.linalg.norm(pin.log3(targets["pelvis"].rotation.T @ pelvis.rotation))),
        "com_xy": float(np.linalg.norm(robot.com()[:2] - targets["com_xy"])),
    }
    arm, arm_rot = 0.0, 0.0
    for key, frame in zip(("arm1", "arm2"), ARMS):
        M = robot.frame_placement(frame)
        arm = max(arm, float(np.linalg.norm(M.translation - targets[key].translation)))
        arm_rot = max(arm_rot, float(np.linalg.norm(pin.log3(targets[key].rotation.T @ M.rotation))))
    out.update(arm=arm, arm_rot=arm_rot)
    return out


class _Stats:
    """The running step times and errors of one peer (see :func:`run`)."""

    def __init__(self, robot, peer, ticks: int, warmup: int):
        self.robot, self.peer, self.ticks, self.warmup = robot, peer, ticks, warmup
        self.times, self.worst, self.tail, self.last = [], {}, {}, {}
        self.finite, self.violation, self.speed_ratio = True, 0.0, 0.0
        self.q_prev = peer.targets["q_home"]
        self._scalar = np.array([robot.q_index(n).start for n in robot.actuated_joint_names
                                 if robot.q_index(n).stop - robot.q_index(n).start == 1], int)
        self._vmax = robot.model.velocityLimit[robot.actuated_v_indices]

    def tick(self, k: int, dt: float) -> None:
        if not self.finite:
            return
        t = k * dt
        t0 = time.perf_counter()
        q = self.peer.step(t)
        elapsed = time.perf_counter() - t0
        if k >= self.warmup:
            self.times.append(elapsed)
        if not np.all(np.isfinite(q)):
            self.finite = False
            return
        robot, s = self.robot, self._scalar
        self.last = tick_errors(robot, self.peer.targets, q, t)
        for key, value in self.last.items():
            self.worst[key] = max(self.worst.get(key, 0.0), value)
            if k >= self.ticks // 2:
                self.tail[key] = max(self.tail.get(key, 0.0), value)
        lo, hi = robot.model.lowerPositionLimit[s], robot.model.upperPositionLimit[s]
        self.violation = max(self.violation, float(np.max(np.maximum(lo - q[s], q[s] - hi))))
        v = robot.difference(self.q_prev, q)[robot.actuated_v_indices] / dt
        self.speed_ratio = max(self.speed_ratio, float(np.max(np.abs(v) / self._vmax)))
        self.q_prev = q

    def result(self) -> dict:
        us = np.array(self.times) * 1e6
        return {
            "name": self.peer.name, "ticks": self.ticks, "finite": self.finite,
            "median_us": float(np.median(us)) if len(us) else float("nan"),
            "p99_us": float(np.percentile(us, 99)) if len(us) else float("nan"),
            **{f"{k}_max": v for k, v in self.worst.items()}, **{f"{k}_tail": v for k, v in self.tail.items()},
            **{f"{k}_last": v for k, v in self.last.items()},
            "limit_violation": max(self.violation, 0.0), "speed_ratio": self.speed_ratio,
        }


def run(robot, peer_classes, conflict: bool, ticks: int = 2000, warmup: int = 200, dt: float = DT, *,
        contact: str = "centre", interleave: bool = False) -> list[dict]:
    """Run ``ticks`` ticks of each peer: one after the other, or one tick of each in turn.

    ``interleave`` spreads machine drift over all peers alike, but each library then runs
    with caches the others have evicted (measured here: +30-100 % on the medians), so the
    default runs each peer's ticks back to back, as a controller would.

    Per peer: ``median_us``/``p99_us`` of :meth:`step` after ``warmup`` ticks; for each
    error of :func:`tick_errors` (wbqp's kinematics, outside the timed step, the returned
    configuration against the targets it was solved for) its worst value over the run
    (``*_max``), over the second half (``*_tail``, past the conflict's transient) and on
    the last tick (``*_last``); ``finite`` (every q finite); the worst joint position limit
    violation [rad] (0 when within) and the largest joint speed as a fraction of its limit
    (``speed_ratio``, ≤ 1 when the velocity limits hold).
    """
    stats = [_Stats(robot, cls(robot, conflict, dt, contact=contact), ticks, warmup) for cls in peer_classes]
    if interleave:
        for k in range(ticks):
            for st in stats:
                st.tick(k, dt)
    else:
        for st in stats:
            for k in range(ticks):
                st.tick(k, dt)
    return [{**st.result(), "conflict": conflict, "contact": contact} for st in stats]


def main(argv=None) -> None:
    import argparse
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    import wbqp

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=2000)
    parser.add_argument("--warmup", type=int, default=200)
    parser.add_argument("--contact", choices=CONTACTS, nargs="+", default=list(CONTACTS),
                        help="the held wheel point(s): rim (the reference) and/or centre (wbqp's rows)")
    parser.add_argument("--interleave", action="store_true", help="one tick of each peer in turn")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    robot = wbqp.load_robot("centauro")
    log.info("| peer | variant | contact held | median µs | p99 µs | contact pt max [mm] | rim pt max [mm] "
             "| pelvis z max [mm] | pelvis rot max / tail [mrad] | CoM xy max / tail [mm] | hand max / tail [mm] "
             "| limit viol. [rad] | max speed / limit | finite |")
    log.info("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    names = []
    for name, reason in available_peers().items():
        if reason is None:
            names.append(name)
        else:
            log.info("| %s | skipped: %s |", name, reason)
    for contact in args.contact:
        for conflict in (False, True):
            for r in run(robot, [PEERS[n] for n in names], conflict, args.ticks, args.warmup, contact=contact,
                         interleave=args.interleave):
                log.info("| %s | %s | %s | %.0f | %.0f | %.4f | %.4f | %.3f | %.3f / %.3f | %.4f / %.4f "
                         "| %.1f / %.1f | %.1e | %.3f | %s |",
                         r["name"], "conflict" if conflict else "reference", contact, r["median_us"], r["p99_us"],
                         1e3 * r["contact_max"], 1e3 * r["rim_max"], 1e3 * r["pelvis_z_max"],
                         1e3 * r["pelvis_rot_max"], 1e3 * r["pelvis_rot_tail"], 1e3 * r["com_xy_max"],
                         1e3 * r["com_xy_tail"], 1e3 * r["arm_max"], 1e3 * r["arm_tail"],
                         r["limit_violation"], r["speed_ratio"], r["finite"])

if __name__ == "__main__":
    main()
