"""The robot's geometry for the viewer: the geoms of its MuJoCo scene, as triangle meshes per body.

**Why the MuJoCo scene.** It is the one geometry every robot of the project has: CENTAURO's
comes from its parameter table (:meth:`wbqp.description.RobotDescription.to_mjspec`: wheel
cylinders, collision boxes, link capsules; the table has no meshes), a URDF robot's from
MuJoCo's URDF import with its visual STL/OBJ meshes kept (:func:`wbqp.sim.urdf_scene.urdf_mjspec`
with ``visual=True``). The video (:mod:`wbqp.viewer.video`) renders the same scene, so the page
and the video show the same robot. MuJoCo does not read COLLADA (.dae) visuals; a link whose
visuals are all COLLADA shows its collision geometry instead (Panda's links, for example).

The poses come from ``mujoco.mj_kinematics`` on the viewer's own ``MjData`` (the joint vector
mapped by name, :class:`wbqp.mujoco_map.JointMap`), so drawing never touches the controller's
pinocchio data and runs in any thread.

The primitives are tessellated by trimesh (a dependency of viser); MuJoCo's meshes are used as
compiled (``mesh_vert``, ``mesh_face``, in the geom's frame).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: MuJoCo geom types drawn (plane and height field are not: the viewer draws its own grid)
_SPHERE, _CAPSULE, _ELLIPSOID, _CYLINDER, _BOX, _MESH = 2, 3, 4, 5, 6, 7


@dataclass(frozen=True)
class GeomMesh:
    """One geom: its triangles in its body's frame, and its colour."""

    name: str
    body: int  # MuJoCo body id
    vertices: np.ndarray  # (k, 3) [m, body frame]
    faces: np.ndarray  # (f, 3) int32
    rgba: tuple[float, float, float, float]


def robot_scene(robot):
    """The compiled MuJoCo scene the viewer and the video draw: the robot's, with a URDF's visual meshes."""
    return robot.mujoco_model(visual=True) if robot.description is None else robot.mujoco_model()


class RobotGeometry:
    """The drawable geoms of ``robot``'s MuJoCo scene, and the body poses at a configuration.

    ``mj_model``: the scene to draw (default :meth:`wbqp.RobotModel.mujoco_model`, with the
    visual meshes for a URDF robot).
    """

    def __init__(self, robot, mj_model=None):
        import mujoco

        if mj_model is None:
            mj_model = robot_scene(robot)
        self.model = mj_model
        self.data = mujoco.MjData(mj_model)
        self.jmap = robot.joint_map(mj_model)
        self.geoms = _geoms(mj_model, urdf=robot.description is None)
        self.bodies = sorted({g.body for g in self.geoms})
        self.body_names = {b: mujoco.mj_id2name(mj_model, mujoco.mjtObj.mjOBJ_BODY, b) or f"body{b}" for b in self.bodies}
        self._mujoco = mujoco

    def poses(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The drawn bodies' positions (b, 3) [m, world] and orientations (b, 4) (w, x, y, z) at ``q`` (pinocchio order)."""
        self.data.qpos[:] = self.jmap.q_to_mujoco(q)
        self._mujoco.mj_kinematics(self.model, self.data)
        return self.data.xpos[self.bodies].copy(), self.data.xquat[self.bodies].copy()


def _geoms(m, urdf: bool) -> list[GeomMesh]:
    """Every drawable geom of the robot's bodies (not the world's). For a URDF, a body with visual
    geoms (contype = conaffinity = 0) draws only those, else its collision geoms."""
    import mujoco

    robot = [g for g in range(m.ngeom) if m.geom_bodyid[g] != 0 and m.geom_type[g] in (_SPHERE, _CAPSULE, _ELLIPSOID,
                                                                                          _CYLINDER, _BOX, _MESH)]
    visual = {g for g in robot if m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0}
    with_visual = {int(m.geom_bodyid[g]) for g in visual}
    out = []
    for g in robot:
        body = int(m.geom_bodyid[g])
        if urdf and body in with_visual and g not in visual:
            continue
        v, f = _triangles(m, g)
        R = np.zeros(9)
        mujoco.mju_quat2Mat(R, m.geom_quat[g])
        v = v @ R.reshape(3, 3).T + m.geom_pos[g]
        mat = m.geom_matid[g]
        rgba = m.mat_rgba[mat] if mat >= 0 else m.geom_rgba[g]
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}"
        out.append(GeomMesh(name, body, v, f.astype(np.int32), tuple(float(x) for x in rgba)))
    return out


def _triangles(m, g: int) -> tuple[np.ndarray, np.ndarray]:
    """The geom's triangles in its own frame (MuJoCo's conventions: sizes are half-lengths, axes along z)."""
    import trimesh

    kind, size = int(m.geom_type[g]), m.geom_size[g]
    if kind == _MESH:
        mid = m.geom_dataid[g]
        va, vn = m.mesh_vertadr[mid], m.mesh_vertnum[mid]
        fa, fn = m.mesh_faceadr[mid], m.mesh_facenum[mid]
        return np.array(m.mesh_vert[va : va + vn], dtype=float), np.array(m.mesh_face[fa : fa + fn])
    if kind == _BOX:
        mesh = trimesh.creation.box(extents=2.0 * size)
    elif kind == _SPHERE:
        mesh = trimesh.creation.icosphere(subdivisions=2, radius=size[0])
    elif kind == _ELLIPSOID:
        mesh = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
        mesh.apply_scale(size)
    elif kind == _CYLINDER:
        mesh = trimesh.creation.cylinder(radius=size[0], height=2.0 * size[1], sections=32)
    else:  # capsule
        mesh = trimesh.creation.capsule(height=2.0 * size[1], radius=size[0], count=[16, 16])
    return np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces)

