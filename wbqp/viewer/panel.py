"""``ControllerPanel``: a controller's targets as gizmos, its status table, and per-term controls.

What the page shows (made by :meth:`wbqp.viewer.Viewer.attach`):

* each Frame task's target (Pelvis included) as a transform gizmo; dragging it sets the
  task's target. A position-only task's gizmo does not rotate, an orientation-only one does
  not translate;
* the CoM (red sphere, with its ground projection) and the CoM task's target (blue sphere);
* the contact points (green: the wheels' and the active frame contacts') and the support
  polygon, their convex hull;
* the status table of :meth:`wbqp.IKController.report` (each term's level, weight, error and
  unit), refreshed at 10 Hz of the controller's time;
* per term, a checkbox for ``active`` and, for a term with a scalar gain, a slider for it [1/s]
  (up to 1/dt, the largest gain a tick takes).

**Changes go through the same API a Python user calls** (``task.set_target``, ``term.active``,
``term.gain``), and only in the control loop's thread: the page's callbacks (viser's threads)
queue them, and :meth:`ControllerPanel.sync`, called by :meth:`Viewer.update` after a tick,
applies them before the next one. A change the term refuses (an
:class:`wbqp.errors.WbqpError`) is logged and shown on the page; the loop goes on.

The markers' state is read in the loop's thread, each read on a tick of its own: the targets
at 30 Hz of the controller's time (about 190 µs for centauro_reach's three), the report without
residuals at 10 Hz (about 230 µs) and the contact points at 10 Hz (about 120 µs): with a
150–220 µs tick, each stays within the 1 ms of a 1 kHz loop. The drawing thread formats the
table, takes the points' convex hull and sends it all.
"""

from __future__ import annotations

import collections
import logging

import numpy as np
import pinocchio as pin

from ..errors import WbqpError
from .viewer import _node, pose_arrays

log = logging.getLogger(__name__)

MARKER_PERIOD = 1.0 / 30.0  # s of controller time between two reads of the targets
REPORT_PERIOD = 0.1  # s of controller time between two status tables, and between two reads of the contacts


def report_markdown(report) -> str:
    """The report as a markdown table (term, level, weight, error with units)."""
    lines = [f"**t = {report.t:.3f} s**, backend {report.backend}", "",
             "| term | level | weight | error |", "| --- | --- | --- | --- |"]
    lines += [f"| {name} | {level} | {weight} | {errors} |" for name, level, weight, errors, _ in report.rows()]
    bad = {k: v for k, v in report.status.items() if v != "optimal"}
    if bad:
        lines += ["", "**level status:** " + ", ".join(f"{k}: {v}" for k, v in bad.items())]
    return "\n".join(lines)


class ControllerPanel:
    """The page's view of ``controller`` on ``viewer`` (see the module docstring)."""

    def __init__(self, viewer, controller):
        from ..constraints.frame_contact import FrameContact
        from ..tasks.com import CoM
        from ..tasks.frame import Frame

        self.viewer, self.controller = viewer, controller
        self.robot, self.stack = controller.robot, controller.stack
        terms = self.stack.tasks() + self.stack.constraints()
        self._frames = [t for t in terms if isinstance(t, Frame) and not isinstance(t, FrameContact)]
        self._coms = [t for t in terms if isinstance(t, CoM)]
        self._contacts = [t for t in terms if isinstance(t, FrameContact)]
        self._pending: collections.deque = collections.deque()  # callables, applied by sync() in the loop's thread
        self._dragging: set[str] = set()
        self.gizmos: dict[str, object] = {}  # task name → viser TransformControlsHandle (made when first drawn)
        self._next_marker = self._next_report = self._next_contacts = -np.inf
        self._markers: dict = {}
        self.errors: collections.deque[str] = collections.deque(maxlen=100)  # the last refused changes, newest last
        gui = self.viewer.server.gui
        self.status = gui.add_markdown("(no tick yet)")
        self.controls: dict[str, dict[str, object]] = {}
        with gui.add_folder("terms"):
            for term in terms:
                self.controls[term.name] = self._term_controls(gui, term)

    def _term_controls(self, gui, term) -> dict:
        out = {}
        with gui.add_folder(term.name, expand_by_default=False):
            box = gui.add_checkbox("active", initial_value=bool(term.active), hint=f"{term.name}.active")
            box.on_update(lambda ev, t=term, b=box: self.queue(lambda: setattr(t, "active", bool(b.value)),
                                                               f"{t.name}.active = {b.value}"))
            out["active"] = box
            g = getattr(term, "gain", None)
            if isinstance(g, float) and g > 0:
                top = float(min(1.0 / self.controller.dt, max(10.0 * g, 10.0)))
                slider = gui.add_slider("gain [1/s]", min=0.0, max=top, step=top / 200.0, initial_value=g,
                                        hint=f"{term.name}.gain, 1/s (at most 1/dt = {1.0 / self.controller.dt:g})")
                slider.on_update(lambda ev, t=term, s=slider: self.queue(lambda: setattr(t, "gain", float(s.value)),
                                                                         f"{t.name}.gain = {s.value}"))
                out["gain"] = slider
        return out

    # ------------------------------------------------------------------ the loop's side
    def queue(self, change, what: str) -> None:
        """Queue ``change`` (a callable of no argument) for the next :meth:`sync` (any thread)."""
        self._pending.append((change, what))

    def sync(self, q: np.ndarray) -> dict | None:
        """In the loop's thread, after a tick at ``q``: apply the queued changes; read the markers' state when due."""
        while self._pending:
            change, what = self._pending.popleft()
            try:
                change()
                log.info("viewer: %s", what)
            except WbqpError as exc:
                self.errors.append(f"{what}: {exc}")
                log.warning("viewer: %s refused: %s", what, exc)
                for client in self.viewer.server.get_clients().values():
                    client.add_notification("refused", f"{what}: {exc}", color="red", auto_close_seconds=6.0)
        t = self.controller.t
        if not self.controller._ticked:
            return None
        # one read a tick at most, so that no tick carries two of them
        if t >= self._next_report:  # the report object is not changed after it is made: the drawing thread formats it
            self._next_report = t + REPORT_PERIOD
            com_target = next((np.array(c.target) for c in self._coms if c.active and c.target is not None), None)
            return {"report": self.controller.report(residuals=False), "com_target": com_target}
        if t >= self._next_contacts:
            self._next_contacts = t + REPORT_PERIOD
            return {"contacts": self._contact_points(q)}
        if t >= self._next_marker:
            self._next_marker = t + MARKER_PERIOD
            return {"targets": self._targets(q)}
        return None

    def _targets(self, q) -> dict:
        """Each Frame task's target pose in the world: (position (3,) [m], (w, x, y, z))."""
        poses = ((t.name, t.target_in_world(q)) for t in self._frames)
        return {name: pose_arrays(T) for name, T in poses if T is not None}

    def _contact_points(self, q) -> np.ndarray:
        pts = [self.robot.contact_points(q)]
        self.robot.update(q)
        pts += [c.contact_points() for c in self._contacts if c.active]
        return np.vstack(pts)

    def move_target(self, name: str, position, wxyz) -> None:
        """Queue a new target for Frame task ``name``: the gizmo's pose (position [m], (w, x, y, z)) in the world."""
        task = next(t for t in self._frames if t.name == name)
        T_world = pin.SE3(pin.Quaternion(float(wxyz[0]), *map(float, wxyz[1:])).normalized().toRotationMatrix(),
                          np.array(position, dtype=float))

        def change():
            base = (pin.SE3.Identity() if task.base_link == "world"
                    else self.robot.frame_placement(task.base_link, self.controller.robot.q))
            T = base.inverse() * T_world
            if task.position and task.orientation:
                task.set_target(T)
            elif task.position:
                task.set_target(T.translation.copy())
            else:
                task.set_target(T.rotation.copy())

        self.queue(change, f"{name}.set_target({np.round(T_world.translation, 4).tolist()} m)")

    # ------------------------------------------------------------------ the drawing thread's side
    def draw(self, extras: dict, com: np.ndarray) -> None:
        """Send the state read by :meth:`sync` since the last frame (the drawing thread)."""
        v = self.viewer
        if extras:
            self._markers.update(extras)
            for name, (p, w) in extras.get("targets", {}).items():
                self._gizmo(name, p, w)
            if "report" in extras:
                self.status.content = report_markdown(extras["report"])
            if "contacts" in extras:
                v.show_contacts(extras["contacts"])
        v.show_com(com, self._markers.get("com_target"))

    def _gizmo(self, name: str, p, w) -> None:
        h = self.gizmos.get(name)
        if h is None:
            task = next(t for t in self._frames if t.name == name)
            rows = task.indices.tolist()
            rows = [r + (0 if task.position else 3) for r in rows]  # rows 0-2 translate, 3-5 rotate
            translate, rotate = any(r < 3 for r in rows), any(r >= 3 for r in rows)
            h = self.viewer.server.scene.add_transform_controls(
                f"/gizmos/{_node(name)}", scale=0.25, position=p, wxyz=w, disable_axes=not translate,
                disable_sliders=not translate, disable_rotations=not rotate, depth_test=False)

            @h.on_update
            async def _(event, name=name) -> None:  # async: viser awaits it on its loop, in phase order
                if event.phase == "start":
                    self._dragging.add(name)
                elif event.phase == "end":
                    self._dragging.discard(name)
                self.move_target(name, event.target.position, event.target.wxyz)

            self.gizmos[name] = h
        elif name not in self._dragging:  # the target may move by itself (a trajectory, a script)
            h.position, h.wxyz = p, w
