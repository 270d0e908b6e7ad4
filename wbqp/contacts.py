"""Contact geometry on any frame: a foot's point or a sole's polygon, for legged robots.

A :class:`ContactGeometry` is where a robot touches the ground through one of its frames:

* a **point** contact (a quadruped's foot): one point [m, frame axes];
* a **surface** contact (a humanoid's sole): the corners of its contact polygon [m, frame
  axes], given as points or as a ``length`` × ``width`` rectangle about ``center``, along the
  frame's x and y axes.

The geometry is the robot's (``robot.contacts``, from :func:`wbqp.load_robot`'s ``contacts``,
a stack file's ``robot: {contacts: ...}`` or :meth:`wbqp.RobotModel.add_contact`), so that
the contact terms (:class:`wbqp.constraints.PointContact`,
:class:`~wbqp.constraints.SurfaceContact`), the support polygon
(:meth:`wbqp.RobotModel.support_polygon`, :class:`~wbqp.constraints.CoMSupportPolygon`)
and gravity compensation (:func:`wbqp.control.gravity_compensation`) read the same points.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from .terms import MAX_POSITION, finite_array, finite_float, finite_vector, key_error

#: The keys of a contact's description (load_robot's ``contacts``, a stack file's ``robot.contacts``).
GEOMETRY_KEYS = ("frame", "point", "points", "length", "width", "center")


@dataclass(frozen=True, eq=False)
class ContactGeometry:
    """One contact of a robot: ``points`` (k, 3) [m, ``frame`` axes] touch the ground.

    ``center`` (3,) [m, frame axes] is the point a contact term holds (a point contact's point;
    a surface's centre, the rectangle's or the corners' mean). ``surface`` tells a sole
    (k ≥ 3 corners, 6 rows held) from a point (3 rows).
    """

    name: str
    frame: str
    points: np.ndarray
    center: np.ndarray
    surface: bool

    def same_as(self, other: ContactGeometry) -> bool:
        """Whether both describe the same contact (frame, kind and points)."""
        return (self.frame == other.frame and self.surface == other.surface and self.points.shape == other.points.shape
                and bool(np.array_equal(self.points, other.points)) and bool(np.array_equal(self.center, other.center)))

    def describe(self) -> str:
        kind = f"surface of {len(self.points)} corners" if self.surface else "point"
        return f"{self.name}: {kind} on {self.frame}"


def make_geometry(robot, name: str, frame: str, *, surface: bool, point=None, points=None, length=None, width=None,
                  center=None) -> ContactGeometry:
    """A checked :class:`ContactGeometry` on ``robot``'s frame ``frame`` (FrameNotFound lists the frames).

    A point contact takes ``point`` (3,) [m, frame axes], default the frame's origin. A surface
    takes ``points`` (k, 3) or (k, 2) (z = 0) with k ≥ 3 not all on a line, or ``length`` and
    ``width`` > 0 [m] (a rectangle along the frame's x and y about ``center``, default the origin).
    """
    if not isinstance(frame, str):
        raise key_error("frame", f"contact {name!r}: frame must be a frame name, got {frame!r}")
    try:
        robot.frame_id(frame)
    except Exception as exc:  # FrameNotFound: the key names it for the stack file
        exc.key = "frame"
        raise
    owner = f"contact {name!r}"
    if not surface:
        for key, v in (("points", points), ("length", length), ("width", width), ("center", center)):
            if v is not None:
                raise key_error(key, f"{owner}: a point contact takes 'point' only, not {key!r} (a sole is a SurfaceContact)")
        p = np.zeros(3) if point is None else finite_vector(point, "point", 3, owner, MAX_POSITION, "m")
        return ContactGeometry(name, frame, p.reshape(1, 3).copy(), p.copy(), False)
    if point is not None:
        raise key_error("point", f"{owner}: a surface contact takes 'points' or 'length' and 'width', not 'point'")
    if points is not None:
        if length is not None or width is not None:
            raise key_error("points", f"{owner}: give 'points' or 'length' and 'width', not both")
        arr = np.asarray(points, dtype=object)
        if arr.ndim != 2:
            raise key_error("points", f"{owner}: points must be a list of [x, y, z] or [x, y] corners [m, frame axes]")
        pts = finite_array(points, "points", ((arr.shape[0], 3), (arr.shape[0], 2)), owner, MAX_POSITION, "m")
        if pts.shape[1] == 2:
            pts = np.column_stack([pts, np.zeros(len(pts))])
        if len(pts) < 3 or np.linalg.matrix_rank(pts - pts.mean(axis=0), tol=1e-9) < 2:
            raise key_error("points", f"{owner}: a surface needs at least 3 corners not on one line, got {pts.tolist()}")
        c = pts.mean(axis=0) if center is None else finite_vector(center, "center", 3, owner, MAX_POSITION, "m")
        return ContactGeometry(name, frame, pts, c, True)
    if length is None or width is None:
        raise key_error("length", f"{owner}: a surface contact needs 'length' and 'width' [m] (a rectangle along the "
                        "frame's x and y) or 'points' (its corners)")
    lx = finite_float(length, "length", low=0.0, high=MAX_POSITION)
    ly = finite_float(width, "width", low=0.0, high=MAX_POSITION)
    if lx <= 0.0 or ly <= 0.0:
        raise key_error("length" if lx <= 0.0 else "width", f"{owner}: length and width must be > 0 m, got {lx:g} and {ly:g}")
    c = np.zeros(3) if center is None else finite_vector(center, "center", 3, owner, MAX_POSITION, "m")
    corners = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]], dtype=float) * [lx / 2, ly / 2]
    return ContactGeometry(name, frame, np.column_stack([corners, np.zeros(4)]) + c, c.copy(), True)


def add_from_mapping(robot, name: str, spec) -> ContactGeometry:
    """Add the contact a mapping {frame, point | points | length, width, center} (or a frame name)
    describes to ``robot`` (:meth:`wbqp.RobotModel.add_contact`, which decides point or surface)."""
    if isinstance(spec, str):
        spec = {"frame": spec}
    if not isinstance(spec, Mapping):
        raise key_error("contacts", f"contact {name!r} is a mapping {{frame: ..., length: ..., width: ...}} or a frame name, "
                        f"got {spec!r}")
    bad = [k for k in spec if k not in GEOMETRY_KEYS]
    if bad:
        raise key_error(str(bad[0]), f"contact {name!r}: unknown keys {bad}; valid: {', '.join(GEOMETRY_KEYS)}")
    if "frame" not in spec:
        raise key_error("frame", f"contact {name!r} needs a 'frame'")
    return robot.add_contact(name, spec["frame"], **{k: v for k, v in spec.items() if k != "frame"})


def world_points(robot, contacts: Sequence[ContactGeometry]) -> np.ndarray:
    """The contacts' points in the world (Σk, 3) [m] at the robot's current configuration."""
    out = []
    for g in contacts:
        M = robot.frame_placement(g.frame)
        out.append(g.points @ M.rotation.T + M.translation)
    return np.vstack(out) if out else np.zeros((0, 3))


def hull_xy(points: np.ndarray) -> np.ndarray:
    """The convex hull of points (k, 2) [m], counter-clockwise; fewer than 3 points, or points on a line, as they are."""
    pts = np.asarray(points, dtype=float)
    if len(pts) < 3 or np.linalg.matrix_rank(pts - pts.mean(axis=0), tol=1e-9) < 2:
        return pts
    from scipy.spatial import ConvexHull

    return pts[ConvexHull(pts).vertices]  # scipy gives 2-D hull vertices counter-clockwise
