"""RobotModel: a thin, fast wrapper around a pinocchio floating-base model.

Conventions (decided once, used everywhere):

* Joint vectors are in **pinocchio order**. The free-flyer comes first:
  q = [p_base_world (3), quat_base_world (x, y, z, w), joints...], v = [v_base_local (3),
  ω_base_local (3), joints...]. Continuous joints (the wheels) take nq = 2 (cos, sin)
  and nv = 1. The quaternion and each (cos, sin) must have norm 1 within
  :data:`UNIT_TOLERANCE`: within it they are normalised, beyond it q is refused with the
  joint's name (the compiled core applies the same rule). MuJoCo vectors are converted by joint name only
  (:class:`wbqp.mujoco_map.JointMap`).
* "world" Jacobians are pinocchio's ``LOCAL_WORLD_ALIGNED``: the velocity of the
  frame origin and the angular velocity, both in world axes, shape (6, nv).
  "local" Jacobians are in the frame's own axes.
* One kinematics pass per configuration: :meth:`RobotModel.update` runs
  ``computeJointJacobians`` and ``updateFramePlacements`` once; every query with
  the same ``q`` reuses it (the CoM and its Jacobian are computed on first use).

Wheel contact (report eq. 5, generalised): with zero camber and a known ground
normal n (unit, world), the contact point of a wheel of radius r is
``p_c = c − r·n`` with c the wheel centre. The contact Jacobian is that of the
*material point of the rim* that touches the ground,
``J_c = J_v,c + r·[n]×·J_ω,wheel`` (world axes): it includes the wheel spin
column, so ``J_c q̇ = 0`` is rolling without slip, and its ankle-yaw column
vanishes when the steering axis passes through the contact point (eq. 26).
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pinocchio as pin

from . import _paths
from .description import RobotDescription, WheelSpec, load_description
from .errors import DescriptionError, FrameNotFound, InvalidInput, JointNotFound, RobotNotFound, _cut
from .terms import MAX_POSITION

log = logging.getLogger(__name__)

_UP = (0.0, 0.0, 1.0)  # the default ground normal (world z)
_UP_ARRAY = np.array(_UP)
_UP_SKEW = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])  # [e_z]x
_UP_ARRAY.setflags(write=False)
_UP_SKEW.setflags(write=False)
#: How far from 1 the norm of a free-flyer's quaternion or a continuous joint's (cos, sin) in q
#: may be: within it q is normalised, beyond it refused (kUnitTolerance in wbqp/cpp/kinematics.hpp).
UNIT_TOLERANCE = 1e-3
_WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_LOCAL = pin.ReferenceFrame.LOCAL


class RobotModel:
    """A pinocchio model with name maps, one-pass kinematics and wheel contacts.

    Build it with :func:`load_robot`. ``model`` and ``data`` are the pinocchio
    objects; all positions are in m, in the world frame unless a name says otherwise.
    """

    def __init__(self, model: pin.Model, *, name: str | None = None, description: RobotDescription | None = None,
                 home: np.ndarray | None = None, source: Path | None = None):
        self.model = model
        self.data = model.createData()
        self.name = name or model.name
        self.description = description
        self.source = source
        self.nq, self.nv = model.nq, model.nv
        self.floating = model.njoints > 1 and model.joints[1].shortname() == "JointModelFreeFlyer"

        self._joint_ids: dict[str, int] = {model.names[i]: i for i in range(1, model.njoints)}
        self._frame_ids: dict[str, int] = {}
        for i, f in enumerate(model.frames):
            self._frame_ids.setdefault(f.name, i)  # a link and its joint may share a name: keep the first
        root = model.names[1] if self.floating else None
        #: Names of the actuated (1-DoF) joints, in pinocchio order.
        self.actuated_joint_names: list[str] = [
            n for n, i in self._joint_ids.items() if n != root and model.joints[i].nv == 1
        ]
        #: v indices of the actuated joints, aligned with ``actuated_joint_names``.
        self.actuated_v_indices = np.array([model.joints[self._joint_ids[n]].idx_v for n in self.actuated_joint_names], dtype=int)
        #: (q index of each actuated joint, whether it is continuous: nq = 2, (cos, sin))
        self._actuated_q = (np.array([model.joints[self._joint_ids[n]].idx_q for n in self.actuated_joint_names], dtype=int),
                            np.array([model.joints[self._joint_ids[n]].nq == 2 for n in self.actuated_joint_names]))
        #: q's unit blocks: (joint name, first q index, size) of the quaternion and each (cos, sin)
        self._units = [(model.names[i], j.idx_q + 3, 4) if j.nq == 7 else (model.names[i], j.idx_q, 2)
                       for i, j in enumerate(model.joints) if i > 0 and (j.nq, j.nv) in ((7, 6), (2, 1))]
        unsupported = [n for n, i in self._joint_ids.items() if n != root and model.joints[i].nv != 1]
        if unsupported:
            raise DescriptionError(source or "<model>", f"joints with nv != 1 are not supported: {unsupported}")

        self.wheels: list[WheelSpec] = list(description.wheels) if description else []
        self.wheel_radius: float | None = description.wheel_radius if description else None
        for w in self.wheels:
            self.frame_id(w.wheel)
        self._home = home.copy() if home is not None else pin.neutral(model)
        # pinocchio keeps the inertia of links welded to the universe (a fixed base's root link)
        # in model.inertias[0] and leaves it out of its mass and CoM; wbqp counts it
        self._fixed_inertia = model.inertias[0]
        self.total_mass = float(pin.computeTotalMass(model)) + float(self._fixed_inertia.mass)
        self._q = np.full(self.nq, np.nan)
        self._com_valid = False
        self._kin = None  # the compiled core's copy of the model (native_kinematics), built on first use
        self._pending = False  # the compiled tick is at _pending_q; the Python kinematics follow when asked
        self._pending_q = np.zeros(self.nq)

    # ------------------------------------------------------------------ names
    @property
    def wheel_frames(self) -> list[str]:
        """The wheel link names, legs 1..n in order."""
        return [w.wheel for w in self.wheels]

    @property
    def joint_names(self) -> list[str]:
        """All joint names but the universe, pinocchio order (the free-flyer first)."""
        return list(self._joint_ids)

    @property
    def frame_names(self) -> list[str]:
        return list(self._frame_ids)

    def frame_id(self, name: str) -> int:
        """Index of frame ``name`` in ``model.frames``; FrameNotFound lists the valid names."""
        try:
            return self._frame_ids[name]
        except (KeyError, TypeError):
            raise FrameNotFound(name, self._frame_ids, context=f"robot {self.name!r}") from None

    def joint_id(self, name: str) -> int:
        """Index of joint ``name`` in ``model.joints``; JointNotFound lists the valid names."""
        try:
            return self._joint_ids[name]
        except (KeyError, TypeError):
            raise JointNotFound(name, self._joint_ids, context=f"robot {self.name!r}") from None

    def q_index(self, name: str) -> slice:
        """Slice of joint ``name`` in q (length nq of the joint: 2 for a continuous joint)."""
        j = self.model.joints[self.joint_id(name)]
        return slice(j.idx_q, j.idx_q + j.nq)

    def v_index(self, name: str) -> int:
        """Index of a 1-DoF joint in v (the first index for the free-flyer)."""
        return self.model.joints[self.joint_id(name)].idx_v

    def wheel(self, wheel: str | int) -> WheelSpec:
        """The wheel given by link name (``"wheel_1"``) or leg number (1-based)."""
        for w in self.wheels:
            if wheel == w.wheel or (isinstance(wheel, (int, np.integer)) and not isinstance(wheel, bool) and wheel == w.leg):
                return w
        raise FrameNotFound(wheel, self.wheel_frames or ["<this robot has no wheels>"], context=f"the wheels of {self.name!r}")

    # ------------------------------------------------------------------ configurations
    def home(self) -> np.ndarray:
        """A copy of the home configuration (nq,)."""
        return self._home.copy()

    def neutral(self) -> np.ndarray:
        return pin.neutral(self.model)

    def random_configuration(self, rng: np.random.Generator, spread: float = 1.0) -> np.ndarray:
        """A random configuration: base pose near home, bounded joints uniform in their limits.

        ``spread`` (finite, ≥ 0) scales the base offset [m, rad] and the range drawn for unbounded
        joints [rad]; ``rng`` is a ``numpy.random.Generator``.
        """
        if not isinstance(rng, np.random.Generator):
            raise InvalidInput(f"rng must be a numpy.random.Generator (np.random.default_rng(seed)), got {type(rng).__name__}")
        if not _finite_number(spread) or spread < 0:
            raise InvalidInput(f"spread must be a finite number ≥ 0, got {spread!r}")
        q = self.home()
        for name in self.actuated_joint_names:
            j = self.model.joints[self._joint_ids[name]]
            if j.nq == 2:
                a = rng.uniform(-np.pi, np.pi) * spread
                q[j.idx_q : j.idx_q + 2] = (np.cos(a), np.sin(a))
            else:
                lo, hi = self.model.lowerPositionLimit[j.idx_q], self.model.upperPositionLimit[j.idx_q]
                if not (np.isfinite(lo) and np.isfinite(hi)):
                    lo, hi = -np.pi * spread, np.pi * spread
                q[j.idx_q] = rng.uniform(lo, hi)
        if self.floating:
            dv = np.zeros(self.nv)
            dv[:6] = rng.normal(scale=0.2 * spread, size=6)
            q = pin.integrate(self.model, q, dv)
        return q

    def integrate(self, q: np.ndarray, v: np.ndarray, dt: float = 1.0) -> np.ndarray:
        """q ⊕ v·dt on the configuration manifold (v in rad/s, m/s; dt in s, finite)."""
        if not _finite_number(dt):
            raise InvalidInput(f"dt must be a finite number of seconds, got {dt!r}")
        return pin.integrate(self.model, self._check_q(q), self._check_v(v) * float(dt))

    def difference(self, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
        """The tangent vector (nv,) that carries q0 to q1 in unit time: q1 = q0 ⊕ difference."""
        return pin.difference(self.model, self._check_q(q0), self._check_q(q1))

    # ------------------------------------------------------------------ kinematics
    def update(self, q: np.ndarray) -> None:
        """One kinematics pass at ``q``: joint Jacobians and frame placements.

        A no-op when ``q`` equals the configuration of the last pass.
        """
        self._pending = False
        if np.array_equal(q, self._q):
            return
        q = self._check_q(q)
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        self._q[:] = q
        self._com_valid = False

    def native_kinematics(self):
        """The compiled core's kinematics (``wbqp._core.Kinematics``), at :meth:`update`'s configuration.

        The core's own copy of :attr:`model`, taken from it joint by joint and frame by frame
        (:func:`wbqp.native.build_kinematics`), built on first use. The compiled terms compute
        their rows on it.
        """
        if self._kin is None:
            from .native import build_kinematics

            self._kin = build_kinematics(self.model, self.name)
        if not self._pending and not np.isnan(self._q[0]):
            self._kin.update(self._q)  # a no-op when the core is at this configuration already
        return self._kin

    def _moved_to(self, q: np.ndarray) -> None:
        """The compiled tick put the core's kinematics at ``q`` (checked): the Python ones follow when asked."""
        self._pending_q[:] = q
        self._pending = True

    @property
    def q(self) -> np.ndarray:
        """The configuration of the last :meth:`update` (nq,), read-only; NaN before the first."""
        if self._pending:
            self.update(self._pending_q)
        view = self._q.view()
        view.flags.writeable = False
        return view

    def _at(self, q: np.ndarray | None) -> None:
        if q is not None:
            self.update(q)
        elif self._pending:
            self.update(self._pending_q)
        elif np.isnan(self._q[0]):
            raise InvalidInput("no configuration yet: pass q, or call update(q) first")

    def frame_placement(self, frame: str, q: np.ndarray | None = None) -> pin.SE3:
        """Placement of ``frame`` in the world (a copy)."""
        fid = self.frame_id(frame)
        self._at(q)
        return pin.SE3(self.data.oMf[fid])

    def frame_position(self, frame: str, q: np.ndarray | None = None) -> np.ndarray:
        """Origin of ``frame`` in the world [m], (3,)."""
        fid = self.frame_id(frame)
        self._at(q)
        return self.data.oMf[fid].translation.copy()

    def frame_jacobian(self, frame: str, q: np.ndarray | None = None, reference: str = "world") -> np.ndarray:
        """Frame Jacobian (6, nv): rows [linear (m/s); angular (rad/s)].

        ``reference="world"``: origin velocity and angular velocity in world axes;
        ``"local"``: both in the frame's axes.
        """
        fid = self.frame_id(frame)
        if reference not in ("world", "local"):
            raise InvalidInput(f"reference must be 'world' or 'local', not {reference!r}")
        self._at(q)
        return pin.getFrameJacobian(self.model, self.data, fid, _WORLD if reference == "world" else _LOCAL)

    def _com_update(self) -> None:
        if not self._com_valid:
            pin.jacobianCenterOfMass(self.model, self.data, False)  # the kinematics of update()
            m0 = self._fixed_inertia.mass
            if m0 > 0.0:  # the links welded to the universe: fixed in the world
                moving = self.total_mass - m0
                self._com = (moving * self.data.com[0] + m0 * self._fixed_inertia.lever) / self.total_mass
                self._Jcom = (moving / self.total_mass) * self.data.Jcom
            else:
                self._com, self._Jcom = self.data.com[0], self.data.Jcom
            self._com_valid = True

    def com(self, q: np.ndarray | None = None) -> np.ndarray:
        """Whole-body centre of mass in the world [m], (3,) (links welded to the world included)."""
        self._at(q)
        self._com_update()
        return self._com.copy()

    def com_jacobian(self, q: np.ndarray | None = None) -> np.ndarray:
        """Jacobian of the CoM in world axes (3, nv): Σ_j (m_j/M)·J_com,j (report eq. 21, corrected)."""
        self._at(q)
        self._com_update()
        return self._Jcom.copy()

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Generalised gravity g(q) (nv,) [N, N m] (the left-hand side term of eq. 3)."""
        return pin.computeGeneralizedGravity(self.model, self.data, self._check_q(q)).copy()

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Joint-space inertia matrix M(q) (nv, nv), symmetric."""
        M = pin.crba(self.model, self.data, self._check_q(q))
        return np.triu(M) + np.triu(M, 1).T

    # ------------------------------------------------------------------ wheels
    def wheel_centre(self, q: np.ndarray | None, wheel: str | int) -> np.ndarray:
        """Wheel centre in the world [m], (3,)."""
        return self.frame_position(self.wheel(wheel).wheel, q)

    def contact_point(self, q: np.ndarray | None, wheel: str | int, normal=_UP) -> np.ndarray:
        """Contact point of ``wheel`` with a ground of unit normal ``normal`` (world) [m], (3,).

        Report eq. 5 with zero camber: p_c = c − r·n.
        """
        n = _unit_normal(normal)
        return self.wheel_centre(q, wheel) - self._radius() * n

    def contact_jacobian(self, q: np.ndarray | None, wheel: str | int, normal=_UP) -> np.ndarray:
        """Jacobian (3, nv) of the rim's material point at the contact, in world axes.

        ``J = J_v,centre + r·[n]×·J_ω,wheel`` (see the module docstring).
        """
        skew = _UP_SKEW if normal is _UP else pin.skew(_unit_normal(normal))
        J = self.frame_jacobian(self.wheel(wheel).wheel, q, "world")
        return J[:3] + self._radius() * (skew @ J[3:])

    def contact_points(self, q: np.ndarray | None = None, normal=_UP) -> np.ndarray:
        """All contact points, legs in order (n_wheels, 3) [m]."""
        return np.array([self.contact_point(q, w.wheel, normal) for w in self.wheels]).reshape(-1, 3)

    def support_polygon(self, q: np.ndarray | None = None, normal=_UP) -> np.ndarray:
        """Convex hull of the contact points' (x, y), counter-clockwise (k, 2) [m]."""
        pts = self.contact_points(q, normal)[:, :2]
        if len(pts) < 3:
            return pts
        from scipy.spatial import ConvexHull

        hull = ConvexHull(pts)
        return pts[hull.vertices]  # scipy gives 2-D hull vertices counter-clockwise

    def _radius(self) -> float:
        if self.wheel_radius is None:
            raise InvalidInput(f"robot {self.name!r} has no wheels in its description")
        return self.wheel_radius

    # ------------------------------------------------------------------ MuJoCo
    def mujoco_scene(self) -> str:
        """The MJCF string of the robot's MuJoCo scene (floor, free joint, servos, sites, home key)."""
        return self._require_description().to_mjcf(self.model)

    def mujoco_model(self):
        """The compiled ``mujoco.MjModel`` of :meth:`mujoco_scene`."""
        return self._require_description().to_mjspec(self.model).compile()

    def joint_map(self, mj_model):
        """A :class:`wbqp.mujoco_map.JointMap` between this model and ``mj_model``, by joint name."""
        from .mujoco_map import JointMap

        return JointMap(self, mj_model)

    def _require_description(self) -> RobotDescription:
        if self.description is None:
            raise InvalidInput(f"robot {self.name!r} was loaded from a URDF: a MuJoCo scene needs a robot.yaml description")
        return self.description

    # ------------------------------------------------------------------ checks
    def _check_q(self, q) -> np.ndarray:
        """``q`` as a float array (nq,): real, finite, within ±MAX_POSITION [m, rad], its unit blocks
        normalised (a copy then)."""
        q = _finite_vector(q, self.nq, "q", " (pinocchio order)")
        if np.abs(q).max() > MAX_POSITION:
            i = int(np.argmax(np.abs(q)))
            raise InvalidInput(f"q[{i}] ({self._q_name(i)}) = {q[i]:.3g} is beyond ±{MAX_POSITION:g} m or rad "
                               "(see docs/ik.md, bounds on inputs)")
        copied = False
        for name, at, size in self._units:
            block = q[at : at + size]
            norm = float(np.sqrt(block @ block))
            if norm == 1.0:
                continue
            if not abs(norm - 1.0) <= UNIT_TOLERANCE:
                what = "quaternion (x, y, z, w)" if size == 4 else "(cos, sin)"
                raise InvalidInput(f"q: joint {name!r}: its {what} at q[{at}:{at + size}] = "
                                   f"{np.array2string(block, precision=4)} has norm {norm:.4g}; it must be 1 "
                                   f"within {UNIT_TOLERANCE:g} (it is normalised within that)")
            if not copied:
                q, copied = q.copy(), True
            q[at : at + size] = block / norm
        return q

    def _q_name(self, i: int) -> str:
        """The joint whose q block holds entry i."""
        for j in range(1, self.model.njoints):
            joint = self.model.joints[j]
            if joint.idx_q <= i < joint.idx_q + joint.nq:
                return f"joint {self.model.names[j]!r}"
        return "no joint"  # pragma: no cover (every entry belongs to a joint)

    def _check_v(self, v) -> np.ndarray:
        return _finite_vector(v, self.nv, "v")

    def __repr__(self) -> str:
        return f"RobotModel({self.name!r}, nq={self.nq}, nv={self.nv}, actuated={len(self.actuated_joint_names)}, mass={self.total_mass:.3f} kg)"


def _finite_vector(x, n: int, name: str, hint: str = "") -> np.ndarray:
    """``x`` as a float array of shape (n,) with finite entries, or InvalidInput naming it.

    Real numbers only: strings, mappings, booleans and complex values are refused, not cast.
    """
    arr = None if isinstance(x, (str, bytes, dict)) else np.asarray(x)
    if arr is None or arr.dtype.kind not in "fiu":
        what = type(x).__name__ if arr is None else f"an array of {arr.dtype}"
        raise InvalidInput(f"{name} must be {n} real numbers{hint}, got {what}")
    x = arr.astype(float, copy=False)
    if x.shape != (n,):
        raise InvalidInput(f"{name} has shape {x.shape}, expected ({n},){hint}")
    if not np.all(np.isfinite(x)):
        raise InvalidInput(f"{name} has non-finite entries at {np.flatnonzero(~np.isfinite(x)).tolist()}")
    return x


def _finite_number(x) -> bool:
    """``x`` is a finite real number (not a bool, a string or an array)."""
    return not isinstance(x, bool) and isinstance(x, (int, float, np.floating, np.integer)) and bool(np.isfinite(x))


def _unit_normal(normal) -> np.ndarray:
    if normal is _UP:
        return _UP_ARRAY
    n = np.asarray(normal, dtype=float).reshape(-1)
    if n.shape != (3,) or not np.all(np.isfinite(n)):
        raise InvalidInput(f"normal must be 3 finite numbers, got {normal!r}")
    norm = np.linalg.norm(n)
    if norm < 1e-9:
        raise InvalidInput("normal must not be the zero vector")
    return n / norm


def load_robot(name_or_path: str | Path, floating: bool = True) -> RobotModel:
    """Load a robot by name (``robots/<name>/robot.yaml``), a ``robot.yaml`` path, or a URDF path.

    A URDF gives a model without wheel information or MuJoCo scene; its home is the
    neutral configuration. ``floating`` adds a free-flyer root joint (default).
    """
    if not isinstance(name_or_path, (str, Path)):
        raise InvalidInput(f"a robot is a name or a path, got {type(name_or_path).__name__}")
    text = str(name_or_path)
    path = Path(text)
    if "\0" in text or len(text) > 4096 or any(len(part) > 255 for part in path.parts):
        raise RobotNotFound(text, _paths.available_robots() or ["<none found>"], context="the robot descriptions "
                            "(not a usable file name either)")
    try:
        is_dir = path.is_dir()
        if path.suffix in (".yaml", ".yml") or is_dir:
            f = path / "robot.yaml" if is_dir else path
            return _from_description(load_description(f), floating)
        if path.suffix == ".urdf" or path.suffix == ".xml":
            return _from_urdf(path, floating)
    except OSError as exc:  # a path the file system refuses (too long, too deep)
        raise DescriptionError(_cut(text, 160), f"cannot be read: {exc.strerror or exc}") from None
    found = _paths.find_robot(text)
    if found is None:
        raise RobotNotFound(text, _paths.available_robots() or ["<none found>"], context="the robot descriptions")
    return _from_description(load_description(found), floating)


def _from_description(desc: RobotDescription, floating: bool) -> RobotModel:
    model = desc.to_pinocchio(floating)
    return RobotModel(model, name=desc.name, description=desc, home=desc.home_configuration(model), source=desc.path)


def _from_urdf(path: Path, floating: bool) -> RobotModel:
    if not path.is_file():
        raise DescriptionError(path, "URDF file not found")
    try:
        import xml.etree.ElementTree as ET

        ET.parse(path)
    except ET.ParseError as exc:
        raise DescriptionError(path, f"not valid XML: {exc}") from exc
    try:
        model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer()) if floating else pin.buildModelFromUrdf(str(path))
    except (RuntimeError, ValueError) as exc:
        raise DescriptionError(path, f"pinocchio could not parse the URDF: {exc}") from exc
    return RobotModel(model, name=model.name, source=path)
