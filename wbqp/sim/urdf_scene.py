"""The MuJoCo scene of a robot loaded from a URDF: MuJoCo's own URDF import, plus what it lacks.

:func:`urdf_mjspec` builds it; :meth:`wbqp.RobotModel.mujoco_scene` and
:meth:`~wbqp.RobotModel.mujoco_model` call it for a robot without a ``robot.yaml``.

**Why some of it is written by hand.** MuJoCo imports a URDF itself
(``mujoco.MjSpec.from_string`` on the URDF text), and that import is kept for everything it
does: bodies, joints and their ranges, inertias, joint damping, effort limits
(``actuatorfrcrange``), mimic joints (joint equalities), collision primitives and STL/OBJ
meshes. It does not do the rest, which is done here:

* ``package://NAME/...`` (and file names relative to the URDF, which MuJoCo cannot find when
  it is given the text) are rewritten to absolute paths before the import
  (:func:`wbqp._paths.resolve_package_uri`: ``ROS_PACKAGE_PATH``, ``AMENT_PREFIX_PATH``, the
  ``cmeel.prefix/share`` of pip-installed packages such as ``example-robot-data``);
* MuJoCo reads STL, OBJ and MSH meshes, not COLLADA (.dae) or others. A **collision** mesh in
  another format is read with coal (pinocchio's collision library, through assimp) and given
  to MuJoCo as a vertex-only mesh: MuJoCo collides with a mesh's convex hull anyway, so the
  contact geometry is the same as from an STL. If coal cannot read it, it is dropped, with a
  warning. **Visual** geometry is dropped by default (``visual=False``; MuJoCo then renders the
  collision geometry); with ``visual=True`` the STL/OBJ visuals are kept (no contacts) and the
  others dropped. Every drop is logged and listed in :attr:`UrdfImport.dropped`;
* no floor, no free joint, no actuators, no keyframe: added here with ``MjSpec``
  (:func:`urdf_mjspec`).

**Import options** (a ``<mujoco><compiler .../></mujoco>`` element put into the URDF text; an
existing one is kept and these attributes overwritten):

======================  =========  =============================================================
option                  value      why
======================  =========  =============================================================
``fusestatic``          false      links on fixed joints stay bodies, named as the links (soles,
                                   feet, tool frames), and the root body stays the URDF's root
``discardvisual``       not visual no duplicate geometry; visuals kept only with ``visual=True``
``balanceinertia``      true       a link inertia that breaks the triangle inequality (CAD exports)
                                   is corrected instead of refused (the three example robots have
                                   none: MuJoCo's joint-space inertia equals pinocchio's, tested)
``inertiafromgeom``     false      a link without ``<inertial>`` stays massless, as in pinocchio
                                   (MuJoCo's default would give it the geometry's mass)
``strippath``           false      keep the absolute mesh paths written here
======================  =========  =============================================================

**The scene** (:class:`UrdfSceneOptions` for every figure): option ``timestep`` 1 ms,
``implicitfast`` integrator (joint damping and the servos' kv implicit), elliptic cones,
Newton solver; a floor plane ``floor`` at z = 0 with friction (1, 0.005, 0.0001) (sliding,
torsional, rolling; the robot's geoms get the same); robot geoms collide with the floor only
(``self_collision=False``: contype 2, conaffinity 0; the floor contype 1, conaffinity 2); a
free joint named as pinocchio's root joint on the root body when the robot is floating; a
**position servo** named as its joint on every actuated joint; a keyframe ``home`` with qpos =
``robot.home()`` (by joint name, the quaternion reordered to MuJoCo's (w, x, y, z)) and ctrl =
the home joint positions.

**Servo gains** (:func:`servo_gains`), per joint j, from its composite inertia:

    I_j = M(q_home)_jj + armature     [kg m²; kg for a prismatic joint]
    kp_j = I_j ω²,  kv_j = 2 ζ I_j ω,   ω = 2π·servo_hz   [N m/rad, N m s/rad; N/m, N s/m]

M_jj (pinocchio's CRBA at home) is the inertia of the subtree beyond joint j about its axis,
so every joint, alone, is a critically damped (ζ = 1) second-order system of the same
bandwidth (``servo_hz``, default 20 Hz): the gains scale with the link inertia, from a Talos
hip pitch (2.4 kg m², kp ≈ 3.8e4 N m/rad) to a Solo12 knee (5.4e-4 kg m², kp ≈ 8.6 N m/rad). At
ω·dt = 0.13 the explicit position term is stable with a wide margin. The force is limited to
the URDF's effort limit. An effort limit would be a poor scale: Solo12's URDF says 1000 N m
for a 2.5 kg robot. The stiffness is not meant to hold the robot up against gravity alone:
:class:`wbqp.sim.ServoSimulation` adds the gravity torques as a feed-forward (optional).
``gains`` overrides (kp, kv) per joint name.

**Standing on the floor.** The keyframe is ``robot.home()`` as it is. If the robot's lowest
collision point at home is more than 5 mm from the floor, a warning says so;
:func:`standing_configuration` returns the home with the free-flyer raised (or lowered) so
that the lowest collision point is at z = 0.
"""

from __future__ import annotations

import logging
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._paths import resolve_package_uri
from ..errors import DescriptionError, InvalidInput

log = logging.getLogger(__name__)

#: Mesh formats MuJoCo reads itself (lower-case suffixes).
MUJOCO_MESH_FORMATS = (".stl", ".obj", ".msh")
#: The compiler attributes put into the URDF's ``<mujoco>`` element before the import.
IMPORT_COMPILER = {"fusestatic": "false", "balanceinertia": "true", "inertiafromgeom": "false", "strippath": "false"}
#: How far [m] the lowest collision point at home may be from the floor before a warning.
FLOOR_TOLERANCE = 0.005
_FLOOR_BITS = (1, 2)  # floor (contype, conaffinity)
_ROBOT_BITS = {False: (2, 0), True: (2, 2)}  # robot (contype, conaffinity), by self_collision


@dataclass(frozen=True)
class UrdfSceneOptions:
    """The figures of a URDF robot's MuJoCo scene (module docstring). SI units.

    ``servo_hz`` [Hz]: the servos' bandwidth ω/2π; ``damping_ratio`` ζ; ``armature`` [kg m²]
    added to every actuated joint (the rotor's reflected inertia; 0: the URDF has none) and to
    I_j; ``min_inertia`` [kg m²]: the least I_j used for the gains (a joint whose subtree is
    massless); ``gains``: {joint name: (kp, kv)} overriding the rule; ``friction``: (sliding,
    torsional, rolling) of the floor and the robot's geoms; ``floor``: add the floor plane;
    ``self_collision``: robot geoms collide with each other too; ``visual``: keep the URDF's
    STL/OBJ visual meshes; ``package_dirs``: extra directories for ``package://``.
    """

    timestep: float = 0.001
    servo_hz: float = 20.0
    damping_ratio: float = 1.0
    armature: float = 0.0
    min_inertia: float = 1e-5
    gains: dict[str, tuple[float, float]] = field(default_factory=dict)
    friction: tuple[float, float, float] = (1.0, 0.005, 0.0001)
    floor: bool = True
    self_collision: bool = False
    visual: bool = False
    integrator: str = "implicitfast"
    cone: str = "elliptic"
    solver: str = "Newton"
    iterations: int = 100
    ls_iterations: int = 50
    package_dirs: tuple[str, ...] = ()

    def __post_init__(self):
        for name, low in (("timestep", 1e-6), ("servo_hz", 0.0), ("damping_ratio", 0.0)):
            value = getattr(self, name)
            if not _real(value) or not value > low:
                raise InvalidInput(f"UrdfSceneOptions.{name} must be a number > {low:g}, got {value!r}")
        for name in ("armature", "min_inertia"):
            value = getattr(self, name)
            if not _real(value) or not value >= 0.0:
                raise InvalidInput(f"UrdfSceneOptions.{name} must be a number ≥ 0 [kg m²], got {value!r}")
        if len(self.friction) != 3 or not all(_real(f) and f >= 0 for f in self.friction):
            raise InvalidInput(f"UrdfSceneOptions.friction is (sliding, torsional, rolling) ≥ 0, got {self.friction!r}")
        for joint, pair in self.gains.items():
            if not (isinstance(pair, (tuple, list)) and len(pair) == 2 and all(_real(g) for g in pair)
                    and pair[0] > 0 and pair[1] >= 0):
                raise InvalidInput(f"UrdfSceneOptions.gains[{joint!r}] must be (kp > 0, kv ≥ 0), got {pair!r}")

    @classmethod
    def make(cls, options: UrdfSceneOptions | None = None, **overrides: Any) -> UrdfSceneOptions:
        """``options`` (default: the defaults) with ``overrides``; an unknown name is refused with the valid ones."""
        from dataclasses import fields, replace

        valid = [f.name for f in fields(cls)]
        unknown = sorted(set(overrides) - set(valid))
        if unknown:
            raise InvalidInput(f"unknown URDF scene option(s) {unknown}; valid: {valid}")
        base = options if options is not None else cls()
        if "package_dirs" in overrides:
            overrides["package_dirs"] = tuple(str(p) for p in overrides["package_dirs"])
        return replace(base, **overrides) if overrides else base


@dataclass(frozen=True)
class ServoGain:
    """One joint's position servo: kp [N m/rad or N/m], kv [N m s/rad or N s/m], the inertia
    I_j they come from [kg m² or kg] and the force limit [N m or N] (inf: none)."""

    kp: float
    kv: float
    inertia: float
    effort: float


@dataclass
class _Converted:
    """A collision mesh MuJoCo cannot read, to add from its vertices (read with coal)."""

    link: str
    file: Path
    scale: np.ndarray  # (3,)
    xyz: np.ndarray  # (3,) m, link frame
    rpy: np.ndarray  # (3,) rad


@dataclass
class UrdfImport:
    """The URDF text MuJoCo imports and what was changed on the way (:func:`prepare_urdf`).

    ``xml``: the URDF with absolute mesh paths and the ``<mujoco>`` compiler options;
    ``dropped``: one line per geometry left out (link, kind, file, why); ``converted``: the
    collision meshes that :func:`urdf_mjspec` adds from their vertices.
    """

    path: Path
    xml: str
    dropped: list[str]
    converted: list[_Converted]


# ---------------------------------------------------------------------- the URDF text
def prepare_urdf(path: str | Path, *, visual: bool = False, package_dirs=()) -> UrdfImport:
    """Read the URDF at ``path`` and make its text importable by MuJoCo (module docstring).

    Mesh file names become absolute paths (``package://``, ``file://`` and paths relative to
    the URDF's folder); visuals are removed unless ``visual``; meshes in formats MuJoCo does not
    read are removed from the text (collision ones are listed in ``converted``, visual ones in
    ``dropped``). Raises :class:`wbqp.DescriptionError` naming the file (and the link) for a
    file that is not XML, a ``<robot>`` without links, or a collision mesh that is not found.
    """
    path = Path(path)
    try:
        root = ET.parse(path).getroot()
    except OSError as exc:
        raise DescriptionError(path, f"cannot be read: {exc.strerror or exc}") from None
    except ET.ParseError as exc:
        raise DescriptionError(path, f"not valid XML: {exc}") from None
    if root.tag != "robot" or root.find("link") is None:
        raise DescriptionError(path, "not a URDF: the root element must be <robot> with at least one <link>")
    dropped: list[str] = []
    converted: list[_Converted] = []
    for link in root.findall("link"):
        name = link.get("name", "?")
        for kind in ("visual", "collision"):
            for el in list(link.findall(kind)):
                if kind == "visual" and not visual:
                    link.remove(el)
                    continue
                mesh = el.find("geometry/mesh")
                if mesh is None:
                    continue
                uri = mesh.get("filename", "")
                try:
                    file = _resolve(uri, path, package_dirs)
                except DescriptionError as exc:
                    if kind == "collision":
                        raise DescriptionError(path, f"link {name!r}: collision mesh {uri!r}: {exc}") from None
                    link.remove(el)
                    dropped.append(f"link {name!r}: visual mesh {uri!r}: not found ({exc})")
                    continue
                if file.suffix.lower() in MUJOCO_MESH_FORMATS:
                    mesh.set("filename", str(file))
                    continue
                link.remove(el)
                if kind == "collision":
                    origin = el.find("origin")
                    converted.append(_Converted(
                        link=name, file=file, scale=_floats(mesh.get("scale"), 3, 1.0, path, name),
                        xyz=_floats(None if origin is None else origin.get("xyz"), 3, 0.0, path, name),
                        rpy=_floats(None if origin is None else origin.get("rpy"), 3, 0.0, path, name)))
                else:
                    dropped.append(f"link {name!r}: visual mesh {file.name} ({file.suffix}: MuJoCo reads "
                                   f"{', '.join(MUJOCO_MESH_FORMATS)})")
    mj = root.find("mujoco")
    if mj is None:
        mj = ET.SubElement(root, "mujoco")
    compiler = mj.find("compiler")
    if compiler is None:
        compiler = ET.SubElement(mj, "compiler")
    for key, value in {**IMPORT_COMPILER, "discardvisual": "false" if visual else "true"}.items():
        if compiler.get(key) not in (None, value):
            log.info("%s: <mujoco><compiler %s=%r> replaced by %r", path, key, compiler.get(key), value)
        compiler.set(key, value)
    return UrdfImport(path=path, xml=ET.tostring(root, encoding="unicode"), dropped=dropped, converted=converted)


def _resolve(uri: str, urdf: Path, package_dirs) -> Path:
    """The absolute path of a URDF mesh file name: ``package://``, ``file://``, absolute or relative to the URDF."""
    if not uri:
        raise DescriptionError(urdf, "a <mesh> without a filename")
    if uri.startswith("package://"):
        file = resolve_package_uri(uri, tuple(package_dirs))
    else:
        file = Path(uri[len("file://"):] if uri.startswith("file://") else uri)
        if not file.is_absolute():
            file = urdf.resolve().parent / file
    if not file.is_file():
        raise DescriptionError(file, "mesh file not found")
    return file.resolve()


def _floats(text: str | None, n: int, default: float, path: Path, link: str) -> np.ndarray:
    if text is None:
        return np.full(n, default)
    try:
        values = np.array([float(x) for x in text.split()])
    except ValueError:
        raise DescriptionError(path, f"link {link!r}: {text!r} is not {n} numbers") from None
    if values.shape != (n,) or not np.all(np.isfinite(values)):
        raise DescriptionError(path, f"link {link!r}: {text!r} is not {n} finite numbers")
    return values


def _read_vertices(c: _Converted) -> np.ndarray | None:
    """The vertices (k, 3) [m, mesh frame, scaled] of a mesh file, read by coal (assimp); None if it cannot."""
    try:
        import coal

        mesh = coal.MeshLoader().load(str(c.file), np.asarray(c.scale, dtype=float))
        vertices = np.asarray(mesh.vertices(), dtype=float).reshape(-1, 3)
    except Exception as exc:  # noqa: BLE001 (coal raises RuntimeError, ImportError, or its own types)
        log.debug("coal could not read %s: %s", c.file, exc)
        return None
    if len(vertices) < 4 or not np.all(np.isfinite(vertices)):
        return None
    return vertices


# ---------------------------------------------------------------------- gains
def servo_gains(robot, options: UrdfSceneOptions | None = None) -> dict[str, ServoGain]:
    """The position servo of every actuated joint, by name, in ``robot.actuated_joint_names`` order.

    kp = I ω², kv = 2ζ I ω with I = M(q_home)_jj + armature (at least ``min_inertia``) and
    ω = 2π·servo_hz, unless ``options.gains`` names the joint (module docstring).
    """
    opts = options or UrdfSceneOptions()
    unknown = sorted(set(opts.gains) - set(robot.actuated_joint_names))
    if unknown:
        from ..errors import JointNotFound

        raise JointNotFound(unknown[0], robot.actuated_joint_names, context="the servo gains (UrdfSceneOptions.gains)")
    M = robot.mass_matrix(robot.home())
    w = 2.0 * math.pi * opts.servo_hz
    out: dict[str, ServoGain] = {}
    for name, iv in zip(robot.actuated_joint_names, robot.actuated_v_indices):
        inertia = max(float(M[iv, iv]) + opts.armature, opts.min_inertia)
        effort = float(robot.model.effortLimit[iv])
        effort = effort if np.isfinite(effort) and effort > 0 else math.inf
        if name in opts.gains:
            kp, kv = (float(g) for g in opts.gains[name])
        else:
            kp, kv = inertia * w * w, 2.0 * opts.damping_ratio * inertia * w
        out[name] = ServoGain(kp=kp, kv=kv, inertia=inertia, effort=effort)
    return out


# ---------------------------------------------------------------------- the scene
def urdf_mjspec(robot, options: UrdfSceneOptions | None = None, *, floor_check: bool = True, **overrides: Any):
    """The MuJoCo scene of ``robot`` (loaded from a URDF) as an uncompiled ``mujoco.MjSpec``.

    ``robot.source`` is the URDF. ``options`` / keyword ``overrides``: :class:`UrdfSceneOptions`.
    ``floor_check``: warn when the home's lowest collision point is off the floor by more than
    :data:`FLOOR_TOLERANCE`. See the module docstring for what the scene holds. Raises :class:`wbqp.DescriptionError`
    naming the file (and the joint or link) when MuJoCo cannot import the URDF or its joints
    disagree with pinocchio's.
    """
    import mujoco

    opts = UrdfSceneOptions.make(options, **overrides)
    path = _urdf_path(robot)
    imp = prepare_urdf(path, visual=opts.visual, package_dirs=(*opts.package_dirs, *getattr(robot, "package_dirs", ())))
    try:
        spec = mujoco.MjSpec.from_string(imp.xml)
    except ValueError as exc:
        raise DescriptionError(path, f"MuJoCo could not import the URDF: {exc}") from None
    spec.modelname = robot.name
    _add_converted_meshes(spec, imp, path)
    for line in imp.dropped:
        log.info("%s: dropped %s", path.name, line)
    _set_options(spec, opts, path)
    bits = _ROBOT_BITS[bool(opts.self_collision)]
    for geom in spec.geoms:
        if geom.contype == 0 and geom.conaffinity == 0:  # a visual (visual=True): drawn, never touches
            geom.group = 2
            continue
        geom.contype, geom.conaffinity = bits
        geom.friction = list(opts.friction)
    world = spec.worldbody
    if opts.floor:
        world.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[20, 20, 0.1], contype=_FLOOR_BITS[0],
                       conaffinity=_FLOOR_BITS[1], friction=list(opts.friction), rgba=[0.6, 0.65, 0.7, 1])
    world.add_light(name="sun", pos=[0, 0, 4], castshadow=False)
    root = world.first_body()
    if root is None:
        raise DescriptionError(path, "MuJoCo's import has no body")
    if robot.floating:
        _check_root(robot, root.name, path)
        root.add_freejoint(name=robot.model.names[1])
    _lock_joints(spec, robot, path)
    _check_joints(robot, spec, path)
    gains = servo_gains(robot, opts)
    for name, g in gains.items():
        if opts.armature > 0:
            spec.joint(name).armature = float(opts.armature)
        act = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        act.set_to_position(kp=g.kp, kv=g.kv)
        if math.isfinite(g.effort):
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.forcerange = [-g.effort, g.effort]
    try:
        m = spec.compile()
    except ValueError as exc:
        raise DescriptionError(path, f"MuJoCo could not compile the scene: {exc}") from None
    from ..control.sea import actuated_positions
    from ..mujoco_map import JointMap

    qpos = JointMap(robot, m).q_to_mujoco(robot.home())
    ctrl = np.zeros(m.nu)
    home = actuated_positions(robot, robot.home())
    for name, value in zip(robot.actuated_joint_names, home):
        ctrl[m.actuator(name).id] = value
    spec.add_key(name="home", qpos=qpos.tolist(), ctrl=ctrl.tolist())
    if floor_check and robot.floating and opts.floor:
        z, geom = lowest_point(m, qpos)
        if abs(z) > FLOOR_TOLERANCE:
            log.warning("%s: at home the lowest collision point (geom %r of body %r) is at z = %+.4f m, not on the "
                        "floor; wbqp.sim.urdf_scene.standing_configuration(robot) gives the home standing on it",
                        robot.name, m.geom(geom).name, m.body(m.geom_bodyid[geom]).name, z)
    return spec


def _urdf_path(robot) -> Path:
    """The URDF ``robot`` was loaded from (``robot._require_description()`` when it has no robot.yaml)."""
    source = robot._require_description() if hasattr(robot, "_require_description") else getattr(robot, "source", None)
    if not isinstance(source, Path):
        raise DescriptionError(getattr(source, "path", robot.name), "this robot has a robot.yaml: its scene is "
                               "RobotDescription.to_mjspec, not the URDF import")
    return source


def _lock_joints(spec, robot, path: Path) -> None:
    """Weld the joints ``load_robot(..., locked_joints=...)`` removed from pinocchio, at their locked values.

    The child body is moved by the joint's motion at the locked value (a rotation about the
    hinge's axis through its anchor, or a translation along the slide), then the joint is
    deleted; a joint equality (a URDF mimic) naming it is deleted too, with a log line.
    """
    import mujoco

    locked = getattr(robot, "locked_joints", None) or {}
    for name, entries in locked.items():
        joint = spec.joint(name)
        if joint is None:
            log.warning("%s: locked joint %r is not in MuJoCo's import", path.name, name)
            continue
        entries = np.asarray(entries, dtype=float).reshape(-1)
        value = float(np.arctan2(entries[1], entries[0])) if entries.size == 2 else float(entries[0])
        body = joint.parent
        quat = np.array(body.quat, dtype=float)
        quat /= np.linalg.norm(quat)
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, quat)
        R = R.reshape(3, 3)
        axis = np.array(joint.axis, dtype=float)
        axis /= np.linalg.norm(axis)
        if joint.type == mujoco.mjtJoint.mjJNT_SLIDE:
            body.pos = (np.array(body.pos) + R @ (axis * value)).tolist()
        elif joint.type == mujoco.mjtJoint.mjJNT_HINGE:
            dq = np.zeros(4)
            mujoco.mju_axisAngle2Quat(dq, axis, value)
            Rj = np.zeros(9)
            mujoco.mju_quat2Mat(Rj, dq)
            anchor = np.array(joint.pos, dtype=float)
            body.pos = (np.array(body.pos) + R @ (anchor - Rj.reshape(3, 3) @ anchor)).tolist()
            out = np.zeros(4)
            mujoco.mju_mulQuat(out, quat, dq)
            body.quat = out.tolist()
        else:  # pragma: no cover (pinocchio locks 1-DoF joints only here)
            raise DescriptionError(path, f"locked joint {name!r} is neither a hinge nor a slide in MuJoCo's import")
        for eq in list(spec.equalities):
            if eq.type == mujoco.mjtEq.mjEQ_JOINT and name in (eq.name1, eq.name2):
                log.info("%s: the joint equality between %r and %r removed (joint %r locked)", path.name, eq.name1,
                         eq.name2, name)
                spec.delete(eq)
        spec.delete(joint)


def _set_options(spec, opts: UrdfSceneOptions, path: Path) -> None:
    import mujoco

    from ..description import _enum

    o = spec.option
    o.timestep = float(opts.timestep)
    o.integrator = _enum(mujoco.mjtIntegrator, "mjINT_", opts.integrator, path, "integrator")
    o.cone = _enum(mujoco.mjtCone, "mjCONE_", opts.cone, path, "cone")
    o.solver = _enum(mujoco.mjtSolver, "mjSOL_", opts.solver, path, "solver")
    o.iterations = int(opts.iterations)
    o.ls_iterations = int(opts.ls_iterations)


def _add_converted_meshes(spec, imp: UrdfImport, path: Path) -> None:
    """Add the collision meshes MuJoCo cannot read, from their vertices (MuJoCo takes their convex hull)."""
    import mujoco

    from ..description import _rpy_quat

    for i, c in enumerate(imp.converted):
        body = spec.body(c.link)
        if body is None:  # pragma: no cover (fusestatic=false keeps every link a body)
            imp.dropped.append(f"link {c.link!r}: collision mesh {c.file.name} (no body {c.link!r} in MuJoCo's import)")
            continue
        vertices = _read_vertices(c)
        if vertices is None:
            imp.dropped.append(f"link {c.link!r}: collision mesh {c.file.name} ({c.file.suffix}: neither MuJoCo nor "
                               "coal could read it)")
            log.warning("%s: link %r: collision mesh %s dropped: neither MuJoCo nor coal could read it",
                        path.name, c.link, c.file)
            continue
        name = f"{c.link}_collision_{i}"
        spec.add_mesh(name=name, uservert=vertices.reshape(-1).tolist())
        body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_MESH, meshname=name, pos=c.xyz.tolist(),
                      quat=_rpy_quat(c.rpy))
        log.info("%s: link %r: collision mesh %s (%s) read with coal: %d vertices, convex hull", path.name, c.link,
                 c.file.name, c.file.suffix, len(vertices))


def _check_root(robot, body: str, path: Path) -> None:
    """The free joint goes on MuJoCo's root body: it must be pinocchio's root link."""
    model = robot.model
    links = [f.name for f in model.frames if f.parentJoint == 1 and f.name == body]
    if not links:
        raise DescriptionError(path, f"MuJoCo's root body {body!r} is not a link of pinocchio's root joint "
                               f"{model.names[1]!r}")


def _check_joints(robot, spec, path: Path) -> None:
    """Every actuated pinocchio joint is a MuJoCo joint of the same name and kind; extra MuJoCo joints are logged."""
    import mujoco

    kinds = {mujoco.mjtJoint.mjJNT_HINGE: "hinge", mujoco.mjtJoint.mjJNT_SLIDE: "slide"}
    mj = {j.name: j for j in spec.joints}
    for name in robot.actuated_joint_names:
        joint = mj.get(name)
        if joint is None:
            from ..errors import JointNotFound

            raise JointNotFound(name, [n for n in mj if n], context=f"MuJoCo's import of {path}")
        shortname = robot.model.joints[robot.joint_id(name)].shortname()
        want = "slide" if shortname.startswith("JointModelP") else "hinge"
        got = kinds.get(joint.type, str(joint.type))
        if got != want:
            raise DescriptionError(path, f"joint {name!r} is a {got} in MuJoCo's import but a {shortname} in pinocchio")
    extra = sorted(set(mj) - set(robot.actuated_joint_names) - {robot.model.names[1] if robot.floating else ""})
    if extra:
        log.warning("%s: MuJoCo joints unknown to pinocchio (unactuated, not mapped): %s", path.name, extra)


# ---------------------------------------------------------------------- standing on the floor
def lowest_point(mj_model, qpos: np.ndarray) -> tuple[float, int]:
    """(z [m, world], geom id) of the lowest point of the robot's collision geometry at ``qpos``.

    The robot's geoms are those that can touch something (contype or conaffinity non-zero)
    other than the floor plane; meshes count by their vertices, primitives exactly.
    """
    import mujoco

    data = mujoco.MjData(mj_model)
    data.qpos[:] = qpos
    mujoco.mj_kinematics(mj_model, data)
    T = mujoco.mjtGeom
    best, best_id = math.inf, -1
    for g in range(mj_model.ngeom):
        kind = mj_model.geom_type[g]
        if kind in (T.mjGEOM_PLANE, T.mjGEOM_HFIELD) or (mj_model.geom_contype[g] == 0 and mj_model.geom_conaffinity[g] == 0):
            continue
        c, R, s = data.geom_xpos[g], data.geom_xmat[g].reshape(3, 3), mj_model.geom_size[g]
        if kind == T.mjGEOM_MESH:
            mid = mj_model.geom_dataid[g]
            a, n = mj_model.mesh_vertadr[mid], mj_model.mesh_vertnum[mid]
            z = float((c[2] + mj_model.mesh_vert[a : a + n] @ R[2]).min())
        elif kind == T.mjGEOM_BOX:
            z = c[2] - float(np.abs(R[2]) @ s)
        elif kind == T.mjGEOM_SPHERE:
            z = c[2] - s[0]
        elif kind == T.mjGEOM_CAPSULE:
            z = c[2] - s[1] * abs(R[2, 2]) - s[0]
        elif kind == T.mjGEOM_CYLINDER:
            z = c[2] - s[1] * abs(R[2, 2]) - s[0] * math.sqrt(max(0.0, 1.0 - R[2, 2] ** 2))
        elif kind == T.mjGEOM_ELLIPSOID:
            z = c[2] - float(np.sqrt(((R[2] * s) ** 2).sum()))
        else:  # pragma: no cover (an SDF or a flex)
            continue
        if z < best:
            best, best_id = float(z), g
    if best_id < 0:
        raise InvalidInput("the MuJoCo model has no robot collision geometry")
    return best, best_id


def standing_configuration(robot, q: np.ndarray | None = None, clearance: float = 0.0) -> np.ndarray:
    """``q`` (default ``robot.home()``) with the free-flyer's height changed so that the robot's lowest
    collision point in its MuJoCo scene is ``clearance`` [m] above the floor (z = 0). (nq,), pinocchio order."""
    if not robot.floating:
        raise InvalidInput(f"robot {robot.name!r} has a fixed base: its height is the URDF's")
    from ..mujoco_map import JointMap

    q = robot.home() if q is None else np.array(robot._check_q(q), dtype=float)
    m = robot.mujoco_model() if robot.description is not None else urdf_mjspec(robot, floor_check=False).compile()
    z, _ = lowest_point(m, JointMap(robot, m).q_to_mujoco(q))
    q[2] += float(clearance) - z
    return q


def _real(x) -> bool:
    return not isinstance(x, bool) and isinstance(x, (int, float, np.integer, np.floating)) and math.isfinite(x)
