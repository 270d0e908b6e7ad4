"""``Viewer``: the robot, its targets, its CoM and its support polygon in the browser, over viser.

**Why viser directly, not ``pinocchio.visualize.ViserVisualizer``.** Pinocchio 3.8's adapter
draws URDF meshes 1000 times too large (it applies the mesh scale twice), ignores the port it
is given, and knows only pinocchio's visual models, which CENTAURO (a parameter table, no
meshes) does not have. The scene here is the robot's MuJoCo scene
(:mod:`wbqp.viewer.geometry`), the same for every robot and the same as the video's, and the
server is viser's own, with its transform gizmos and GUI.

Threads. Drawing happens in the viewer's own thread, at most ``rate_hz`` times a second
(default 30): :meth:`Viewer.update` (the call of a control loop) only stores the newest state
and returns, so the loop is never held up by the page. :meth:`Viewer.display` draws at once in
the caller's thread (a notebook, a script without a loop). The viewer reads the configuration
with its own pinocchio and MuJoCo data, never the controller's.

Frames and units: positions in m in the world frame, orientations as (w, x, y, z) quaternions
(viser's convention) or rotation matrices; a target's pose is world-to-target.
"""

from __future__ import annotations

import logging
import socket
import threading

import numpy as np
import pinocchio as pin

from ..contacts import hull_xy
from ..errors import InvalidInput
from .geometry import RobotGeometry

log = logging.getLogger(__name__)

_COM_RGB = (0.85, 0.1, 0.1)
_TARGET_RGB = (0.1, 0.5, 0.95)
_CONTACT_RGB = (0.1, 0.7, 0.2)


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port the OS says is free on ``host`` now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


def pose_arrays(pose) -> tuple[np.ndarray, np.ndarray | None]:
    """(position (3,) [m], orientation (w, x, y, z) or None) of a pin.SE3, a 4×4 transform or a position (3,)."""
    if isinstance(pose, pin.SE3):
        return np.array(pose.translation, dtype=float), _wxyz(pose.rotation)
    a = np.asarray(pose, dtype=float)
    if a.shape == (4, 4):
        return a[:3, 3].copy(), _wxyz(a[:3, :3])
    if a.shape == (3,):
        return a.copy(), None
    raise InvalidInput(f"a pose is a pin.SE3, a 4x4 transform or a position (3,) [m, world]; got an array of shape {a.shape}")


def _wxyz(R) -> np.ndarray:
    x, y, z, w = pin.Quaternion(np.asarray(R, dtype=float)).coeffs()
    return np.array([w, x, y, z])


class Viewer:
    """A browser view of ``robot`` (a :class:`wbqp.RobotModel`), served by viser on ``host:port``.

    ``port`` None takes a free one; :attr:`url` is the page's address. ``mj_model``: the MuJoCo
    scene to draw (default: the robot's, :mod:`wbqp.viewer.geometry`). ``rate_hz``: the most
    frames a second the drawing thread sends for :meth:`update`.
    """

    def __init__(self, robot, *, host: str = "127.0.0.1", port: int | None = None, mj_model=None,
                 rate_hz: float = 30.0, label: str | None = None):
        import viser

        if not (isinstance(rate_hz, (int, float)) and 0 < rate_hz <= 240):
            raise InvalidInput(f"rate_hz must be a number in (0, 240] frames per second, got {rate_hz!r}")
        self.robot = robot
        self.geometry = RobotGeometry(robot, mj_model)
        port = free_port(host) if port is None else port
        self.server = viser.ViserServer(host=host, port=port, label=label or f"wbqp: {robot.name}", verbose=False)
        self.url = f"http://{host}:{self.server.get_port()}"
        self.rate_hz = float(rate_hz)
        self._pin_data = robot.model.createData()  # the viewer's own: drawing runs beside the controller
        self._lock = threading.Lock()  # one drawer at a time (the thread, display, the markers)
        scene = self.server.scene
        scene.set_up_direction("+z")
        scene.add_grid("/grid", width=6.0, height=6.0, cell_size=0.25, plane="xy", position=(0.0, 0.0, 0.0))
        self._frames = []
        for b in self.geometry.bodies:
            self._frames.append(scene.add_frame(f"/robot/{_node(self.geometry.body_names[b])}", show_axes=False))
        for g in self.geometry.geoms:
            r, gr, bl, a = g.rgba
            scene.add_mesh_simple(f"/robot/{_node(self.geometry.body_names[g.body])}/{_node(g.name)}", g.vertices, g.faces,
                                  color=(r, gr, bl), opacity=None if a >= 1.0 else a, flat_shading=False)
        nb = len(self.geometry.bodies)
        self._shown = (np.full((nb, 3), np.inf), np.full((nb, 4), np.inf))  # the poses on the page
        self._markers: dict[str, object] = {}
        self._handed = np.zeros(robot.nq)  # the newest q handed over by update(), not drawn yet if _fresh
        self._fresh = False
        self._extras: dict = {}  # the panel's reads not drawn yet
        self._handover = threading.Lock()
        self._wake = threading.Event()
        self._closed = threading.Event()
        self._thread: threading.Thread | None = None
        self.panel = None  # the ControllerPanel of attach()
        self.q: np.ndarray = robot.home()
        self.display(self.q)
        home = self.q[:3] if robot.floating else np.zeros(3)
        self.server.initial_camera.position = tuple(float(x) for x in home + [1.7, -1.7, 0.9])
        self.server.initial_camera.look_at = tuple(float(x) for x in home)
        log.info("viewer of %s at %s", robot.name, self.url)

    # ------------------------------------------------------------------ drawing
    def display(self, q: np.ndarray) -> None:
        """Draw the robot at ``q`` (nq,) (pinocchio order) now, in the caller's thread."""
        q = self.robot._check_q(q).copy()
        with self._lock:
            self._draw_robot(q)

    def _draw_robot(self, q: np.ndarray) -> None:
        pos, quat = self.geometry.poses(q)
        # only the bodies that moved (by 1 µm or 1e-6 in a quaternion entry): a message each costs about 50 µs
        moved = np.flatnonzero((np.abs(pos - self._shown[0]).max(axis=1) > 1e-6)
                               | (np.abs(quat - self._shown[1]).max(axis=1) > 1e-6))
        with self.server.atomic():
            for i in moved:
                self._frames[i].position = pos[i]
                self._frames[i].wxyz = quat[i]
        self._shown[0][moved], self._shown[1][moved] = pos[moved], quat[moved]
        self.q = q

    def show_target(self, name: str, pose, *, axes_length: float = 0.12):
        """A target marker ``name``: axes at a pose (pin.SE3 or 4×4 [m, world]), or a sphere at a position (3,) [m, world]."""
        p, w = pose_arrays(pose)
        node = f"/targets/{_node(name)}"
        with self._lock:
            h = self._markers.get(node)
            if h is None:
                if w is None:
                    h = self.server.scene.add_icosphere(node, radius=0.025, color=_TARGET_RGB, position=p)
                else:
                    h = self.server.scene.add_frame(node, axes_length=axes_length, axes_radius=axes_length / 20,
                                                    position=p, wxyz=w)
                self._markers[node] = h
            else:
                h.position = p
                if w is not None:
                    h.wxyz = w
        return h

    def show_points(self, name: str, points, *, color=_CONTACT_RGB, size: float = 0.03):
        """Points (k, 3) [m, world] drawn as a cloud ``name`` (contact points, for instance)."""
        pts = _points3(points, name)
        node = f"/markers/{_node(name)}"
        with self._lock:
            old = self._markers.pop(node, None)
            if old is not None and len(pts) == len(getattr(old, "points", ())):
                old.points = pts.astype(np.float32)
                self._markers[node] = old
                return old
            if old is not None:
                old.remove()
            h = self.server.scene.add_point_cloud(node, points=pts.astype(np.float32), colors=color, point_size=size,
                                                  point_shape="circle")
            self._markers[node] = h
        return h

    def show_polygon(self, points, name: str = "support_polygon", *, color=_CONTACT_RGB, height: float = 0.002):
        """A closed polygon through ``points``: (k, 2) [m, world x, y] drawn at z = ``height``, or (k, 3) [m, world]."""
        pts = np.asarray(points, dtype=float)
        if pts.ndim == 2 and pts.shape[1] == 2:
            pts = np.column_stack([pts, np.full(len(pts), height)])
        pts = _points3(pts, name)
        node = f"/markers/{_node(name)}"
        with self._lock:
            old = self._markers.pop(node, None)
            if old is not None:
                old.remove()
            if len(pts) >= 2:
                segments = np.stack([pts, np.roll(pts, -1, axis=0)], axis=1).astype(np.float32)
                self._markers[node] = self.server.scene.add_line_segments(node, segments, colors=color, thickness=0.008)
        return self._markers.get(node)

    def show_contacts(self, points) -> None:
        """Contact points (k, 3) [m, world] and their support polygon (the convex hull of their x, y)."""
        pts = _points3(points, "contacts")
        if len(pts):
            self.show_points("contacts", pts)
            self.show_polygon(hull_xy(pts[:, :2]))

    def show_com(self, com, target=None) -> None:
        """The CoM (3,) [m, world] as a red sphere with its ground projection, and its target (3,) if given."""
        c = _points3(np.asarray(com, dtype=float).reshape(1, 3), "com")[0]
        with self._lock:
            for node, p, rgb, r in (("/markers/com", c, _COM_RGB, 0.035),
                                    ("/markers/com_ground", np.array([c[0], c[1], 0.003]), _COM_RGB, 0.02)):
                h = self._markers.get(node)
                if h is None:
                    self._markers[node] = self.server.scene.add_icosphere(node, radius=r, color=rgb, position=p)
                else:
                    h.position = p
        if target is not None:
            self.show_target("com_target", np.asarray(target, dtype=float).reshape(3))

    # ------------------------------------------------------------------ a control loop
    def attach(self, controller):
        """Show ``controller``'s targets as gizmos and its status in a panel, with per-term controls.

        Returns the :class:`wbqp.viewer.panel.ControllerPanel`. In the loop, call
        :meth:`update` after each ``controller.step``: it applies the page's changes (in the
        loop's thread, between ticks, through the same API a Python user calls) and hands the
        new state to the drawing thread.
        """
        from .panel import ControllerPanel

        if self.panel is not None:
            raise InvalidInput("this viewer is already attached to a controller")
        if controller.robot is not self.robot:
            raise InvalidInput("the controller's robot is not the viewer's: make the Viewer with controller.robot")
        self.panel = ControllerPanel(self, controller)
        return self.panel

    def update(self, q: np.ndarray) -> None:
        """Hand ``q`` (nq,) [pinocchio order] to the drawing thread and return; with a controller attached,
        first apply the page's pending changes and take the markers' state (call it after each tick)."""
        if getattr(q, "shape", None) != (self.robot.nq,):
            raise InvalidInput(f"q must be an array of shape ({self.robot.nq},), got {np.shape(q)}")
        extras = self.panel.sync(q) if self.panel is not None else None
        with self._handover:  # a copy into a buffer of the viewer's: the tick allocates nothing here
            self._handed[:] = q
            self._fresh = True
            if extras:  # kept until drawn: a later tick's update must not drop them
                self._extras.update(extras)
        self._wake.set()
        if self._thread is None:
            self._thread = threading.Thread(target=self._run, name="wbqp-viewer", daemon=True)
            self._thread.start()

    def _run(self) -> None:
        period = 1.0 / self.rate_hz
        while not self._closed.is_set():
            if not self._wake.wait(timeout=0.5):
                continue
            self._wake.clear()
            with self._handover:
                if not self._fresh:
                    continue
                q, self._fresh = self._handed.copy(), False
                extras, self._extras = self._extras, {}
            try:
                with self._lock:
                    self._draw_robot(q)
                if self.panel is not None:
                    self.panel.draw(extras, pin.centerOfMass(self.robot.model, self._pin_data, q))
            except Exception:  # the page must not take the loop down; say what failed, once a frame
                log.exception("viewer: drawing failed")
            self._closed.wait(period)

    # ------------------------------------------------------------------ lifetime
    def close(self) -> None:
        """Stop the drawing thread and the server."""
        self._closed.set()
        self._wake.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
        self.server.stop()

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _repr_html_(self) -> str:
        """In a notebook: the page in an iframe, and its link."""
        return (f'<iframe src="{self.url}" style="width:100%;height:520px;border:none"></iframe>'
                f'<div><a href="{self.url}" target="_blank">{self.url}</a></div>')

    def __repr__(self) -> str:
        return f"Viewer({self.robot.name!r}, {self.url})"


def _node(name: str) -> str:
    """A name safe as one level of viser's scene tree."""
    return "".join(c if c.isalnum() or c in "_-." else "_" for c in str(name)) or "_"


def _points3(points, name: str) -> np.ndarray:
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 3 or not np.isfinite(pts).all():
        raise InvalidInput(f"{name}: points are a finite array of shape (k, 3) [m, world], got shape {pts.shape}")
    return pts
