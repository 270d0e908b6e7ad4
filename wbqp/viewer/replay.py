"""``Replay``: a recorded run (``trajectory.npz``) in the viewer, at real time, with a time slider.

``wbqp view RESULTS_DIR`` and ``wbqp run FILE --view`` open it. The page has:

* the robot at the recorded (measured) configuration, its Frame targets (axes), the CoM and its
  target, and the contact points and support polygon of the robot's wheels and declared
  contacts at that configuration;
* a ``mode`` choice (each mode the scenario ran), a ``time [s]`` slider, a play/pause button and
  a ``speed`` choice (0.25× to 4× real time);
* the recorded level costs and term errors at the shown time, with their units.

The robot is rebuilt from the scenario file the results name (``trajectory.npz``'s
``scenario``); a file whose robot no longer matches (another joint list) is refused.
The replay advances in wall time (``speed`` × the time since the last frame, at most
:data:`RATE_HZ` frames a second) and stops at the end; play starts again from 0.
"""

from __future__ import annotations

import logging
import threading
import time

import numpy as np
import pinocchio as pin

from ..errors import InvalidInput
from ..scenarios.trajectory import TrajectoryFile, load_trajectory
from .viewer import Viewer

log = logging.getLogger(__name__)

RATE_HZ = 30.0  # frames a second while playing
SPEEDS = ("0.25", "0.5", "1", "2", "4")


def trajectory_robot(file: TrajectoryFile):
    """The robot of a trajectory file, rebuilt from its scenario file; checked against its joint names."""
    from ..scenarios.runner import load_scenario, scenario_robot

    robot = scenario_robot(load_scenario(file.scenario))
    names = list(robot.model.names)[1:]
    if names != file.joint_names or robot.nq != file.nq:
        raise InvalidInput(f"{file.path}: the robot of {file.scenario} ({robot.name}, nq = {robot.nq}) is not the one "
                           f"recorded ({file.robot}, nq = {file.nq}): its joints differ")
    return robot


def status_markdown(tr, k: int) -> str:
    """The recorded level costs and term errors of sample ``k`` of ``tr``, as markdown."""
    lines = [f"**t = {tr.t[k]:.3f} s** ({tr.mode})", "", "| level | cost |", "| --- | --- |"]
    lines += [f"| {lvl} | {c:.3g} |" for lvl, c in zip(tr.levels, tr.level_cost[k])]
    lines += ["", "| error | value |", "| --- | --- |"]
    lines += [f"| {n} | {'-' if np.isnan(v) else f'{v:.3g} {u}'} |" for n, u, v in zip(tr.error_names, tr.error_units,
                                                                                     tr.errors[k])]
    return "\n".join(lines)


class Replay:
    """Replay ``results`` (a results folder or its ``trajectory.npz``) on ``viewer`` (default: a new one on host:port)."""

    def __init__(self, results, *, host: str = "127.0.0.1", port: int | None = None, viewer=None):
        self.file = load_trajectory(results)
        self.robot = trajectory_robot(self.file) if viewer is None else viewer.robot
        self.viewer = viewer or Viewer(self.robot, host=host, port=port, label=f"wbqp replay: {self.file.path.parent.name}")
        self.trajectory = self.file.mode()
        self.time, self.speed, self.playing = 0.0, 1.0, True
        self._lock = threading.Lock()  # time, speed, playing, trajectory
        self._show_lock = threading.Lock()  # one show() at a time: it uses the robot's pinocchio data
        self._stop = threading.Event()
        gui = self.viewer.server.gui
        self.mode_choice = gui.add_dropdown("mode", options=self.file.modes, initial_value=self.file.modes[0])
        self.slider = gui.add_slider("time [s]", min=0.0, max=max(self.trajectory.duration, 0.01), step=0.01,
                                     initial_value=0.0)
        self.play_button = gui.add_button("pause")
        self.speed_choice = gui.add_dropdown("speed", options=SPEEDS, initial_value="1", hint="× real time")
        self.status = gui.add_markdown("")
        self._moving = threading.local()  # .slider True while this thread moves the slider itself

        @self.mode_choice.on_update
        def _(_) -> None:
            with self._lock:
                self.trajectory = self.file.mode(self.mode_choice.value)
                self.slider.max = max(self.trajectory.duration, 0.01)
                self.time = min(self.time, self.trajectory.duration)
            self.show(self.time)

        @self.slider.on_update
        def _(_) -> None:  # viser calls it in the thread that set the value: a set by show() is not a seek
            if not getattr(self._moving, "slider", False):
                self.seek(float(self.slider.value))

        @self.play_button.on_click
        def _(_) -> None:
            self.toggle()

        @self.speed_choice.on_update
        def _(_) -> None:
            self.speed = float(self.speed_choice.value)

        self.show(0.0)

    @property
    def url(self) -> str:
        return self.viewer.url

    def seek(self, t: float) -> None:
        """Show time ``t`` [s] (clipped to the run)."""
        with self._lock:
            self.time = float(np.clip(t, 0.0, self.trajectory.duration))
        self.show(self.time)

    def toggle(self) -> None:
        """Play or pause (play at the end starts again from 0)."""
        with self._lock:
            self.playing = not self.playing
            if self.playing and self.time >= self.trajectory.duration:
                self.time = 0.0
        self.play_button.label = "pause" if self.playing else "play"

    def show(self, t: float) -> int:
        """Draw the sample at or before ``t`` [s]; returns its index."""
        with self._show_lock:
            return self._show(t)

    def _show(self, t: float) -> int:
        tr = self.trajectory
        k = tr.index(t)
        q = tr.q[k]
        v, robot = self.viewer, self.robot
        v.display(q)
        com_target = None
        for name, target in tr.targets.items():
            row = target[k]
            if np.isnan(row).any():
                continue
            if row.shape == (7,):
                v.show_target(name, pin.XYZQUATToSE3(row))
            else:
                com_target = row
        v.show_com(robot.com(q), com_target)
        if robot.wheels or robot.contacts:
            pts = [robot.contact_points(q)]
            if robot.contacts:
                from ..contacts import world_points

                robot.update(q)
                pts.append(world_points(robot, list(robot.contacts.values())))
            v.show_contacts(np.vstack(pts))  # the polygon from these points: not computed again
        self.status.content = status_markdown(tr, k)
        self._moving.slider = True
        try:
            self.slider.value = round(float(tr.t[k]), 2)
        finally:
            self._moving.slider = False
        return k

    def run(self, duration: float | None = None) -> None:
        """Play until :meth:`stop`, Ctrl-C or ``duration`` [s] of wall time."""
        end = None if duration is None else time.perf_counter() + duration
        last = time.perf_counter()
        try:
            while not self._stop.is_set() and (end is None or time.perf_counter() < end):
                self._stop.wait(1.0 / RATE_HZ)
                now = time.perf_counter()
                step, last = now - last, now
                if not self.playing:
                    continue
                with self._lock:
                    self.time = min(self.time + self.speed * step, self.trajectory.duration)
                    done = self.time >= self.trajectory.duration
                self.show(self.time)
                if done:
                    self.toggle()
        except KeyboardInterrupt:
            log.info("replay stopped")

    def stop(self) -> None:
        self._stop.set()

    def close(self) -> None:
        self.stop()
        self.viewer.close()
