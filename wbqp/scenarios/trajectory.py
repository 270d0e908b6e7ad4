"""A run's trajectory, ``trajectory.npz`` in the results folder: what the replay and the video read.

``wbqp run`` writes it beside ``metrics.json``. Every mode of the scenario is sampled at
:data:`RATE_HZ` (100 Hz) of controller time: every 10th tick at 1 kHz, and the last tick.
The file is a NumPy ``.npz`` archive (``numpy.load``) with these keys:

==========================  ==========  =====================================================
key                         shape       what
==========================  ==========  =====================================================
``format``                  ()          ``"wbqp-trajectory-1"``
``scenario``, ``stack``     ()          the scenario file's and the stack file's paths
``robot``                   ()          the robot's name; ``joint_names`` (j,) its joints,
                                        pinocchio order (the free-flyer first)
``nq``                      ()          the configuration's size
``modes``                   (m,)        the modes, in the order they ran
``<mode>/t``                (n,)        time [s] (the controller's)
``<mode>/q``                (n, nq)     the measured configuration (pinocchio order: base
                                        position [m, world], base quaternion (x, y, z, w),
                                        joints [rad, m]); the IK's own for a kinematic run
``<mode>/q_des``            (n, nq)     the IK's output q_d
``<mode>/target/<task>``    (n, 7)      a Frame (or Pelvis) task's target pose in the world:
                                        position [m] and quaternion (x, y, z, w) (a part
                                        the task leaves free is the frame's own); NaN
                                        while it has none
``<mode>/target/<task>``    (n, 3)      a CoM task's target [m, world]; NaN while none
``<mode>/levels``           (L,)        the level numbers
``<mode>/level_cost``       (n, L)      each level's cost ½‖A q̇ − b‖² at the sample
                                        (:attr:`wbqp.controller.Report.level_costs`)
``<mode>/error_names``      (e,)        ``"<term>"`` or ``"<term>: <label>"``, one per
                                        error the report gives (:meth:`Term.errors`)
``<mode>/error_units``      (e,)        each error's unit (m, rad, rad/s, …)
``<mode>/errors``           (n, e)      the errors; NaN where the term gave none (inactive)
==========================  ==========  =====================================================

:func:`load_trajectory` reads it back into :class:`Trajectory` objects, one per mode.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..errors import InvalidInput

FORMAT = "wbqp-trajectory-1"
RATE_HZ = 100.0  # samples per second of controller time
FILE = "trajectory.npz"


@dataclass
class Trajectory:
    """One mode's samples (see the module docstring for units and frames)."""

    mode: str
    t: np.ndarray
    q: np.ndarray
    q_des: np.ndarray
    targets: dict[str, np.ndarray] = field(default_factory=dict)
    levels: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    level_cost: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    error_names: list[str] = field(default_factory=list)
    error_units: list[str] = field(default_factory=list)
    errors: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))

    @property
    def duration(self) -> float:
        """The last sample's time [s] (the first is at one tick)."""
        return float(self.t[-1]) if len(self.t) else 0.0

    def index(self, time: float) -> int:
        """The last sample at or before ``time`` [s] (the first sample before it starts)."""
        return int(max(0, np.searchsorted(self.t, time, side="right") - 1))


@dataclass
class TrajectoryFile:
    """A ``trajectory.npz``: its metadata and its modes' :class:`Trajectory`."""

    path: Path
    scenario: str
    stack: str
    robot: str
    joint_names: list[str]
    nq: int
    trajectories: dict[str, Trajectory]

    @property
    def modes(self) -> list[str]:
        return list(self.trajectories)

    def mode(self, name: str | None = None) -> Trajectory:
        """The trajectory of mode ``name`` (None: the first)."""
        if name is None:
            return next(iter(self.trajectories.values()))
        if name not in self.trajectories:
            raise InvalidInput(f"{self.path}: no mode {name!r}; modes: {self.modes}")
        return self.trajectories[name]


class Recorder:
    """Samples a run (:class:`wbqp.scenarios.runner._Run`) at :data:`RATE_HZ` of its controller's time."""

    def __init__(self, run):
        from ..constraints.frame_contact import FrameContact
        from ..tasks.com import CoM
        from ..tasks.frame import Frame

        self.run = run
        self.every = max(1, round(1.0 / (RATE_HZ * run.ctrl.dt)))
        self.k = 0
        terms = run.stack.tasks()
        self.frames = [t for t in terms if isinstance(t, Frame) and not isinstance(t, FrameContact)]
        self.coms = [t for t in terms if isinstance(t, CoM)]
        self.rows: list[dict] = []
        self.columns: dict[str, str] = {}  # error name → unit, in first-seen order

    def after_tick(self, q_measured=None, last: bool = False) -> None:
        """Call after every tick (``q_measured``: the simulation's configuration, or None for the run's own);
        ``last``: the run ended (its last tick is sampled if it was not)."""
        run = self.run
        if last:  # the run's end: its last tick, unless already sampled
            if not run.ctrl._ticked or (self.rows and self.rows[-1]["t"] == run.ctrl.t):
                return
        else:
            self.k += 1
            if self.k % self.every:
                return
        q = np.array(run.measured() if q_measured is None else q_measured, dtype=float)
        row = {"t": run.ctrl.t, "q": q, "q_des": np.array(run.q_d, dtype=float)}
        for task in self.frames:
            T = task.target_in_world(run.q_d)
            row[task.name] = np.full(7, np.nan) if T is None else pin.SE3ToXYZQUAT(T)
        for task in self.coms:
            row[task.name] = np.full(3, np.nan) if task.target is None else np.array(task.target, dtype=float)
        report = run.ctrl.report(residuals=False)  # the errors and costs: residuals are not kept
        row["levels"] = report.level_costs
        errs = {}
        for term in report.terms:
            for label, value, unit in term.errors:
                name = f"{term.name}: {label}" if label else term.name
                self.columns.setdefault(name, unit)
                errs[name] = value
        row["errors"] = errs
        self.rows.append(row)

    def trajectory(self, mode: str) -> Trajectory:
        rows, n, nq = self.rows, len(self.rows), self.run.robot.nq
        levels = sorted({k for r in rows for k in r["levels"]})
        names = list(self.columns)
        targets = {t.name: np.array([r[t.name] for r in rows]).reshape(n, 7) for t in self.frames}
        targets.update({t.name: np.array([r[t.name] for r in rows]).reshape(n, 3) for t in self.coms})
        return Trajectory(
            mode, np.array([r["t"] for r in rows]), np.array([r["q"] for r in rows]).reshape(n, nq),
            np.array([r["q_des"] for r in rows]).reshape(n, nq), targets, np.array(levels, dtype=int),
            np.array([[r["levels"].get(k, np.nan) for k in levels] for r in rows]).reshape(n, len(levels)),
            names, [self.columns[c] for c in names],
            np.array([[r["errors"].get(c, np.nan) for c in names] for r in rows]).reshape(n, len(names)))


def save_trajectory(path: Path, scenario, robot, trajectories: dict[str, Trajectory]) -> Path:
    """Write ``trajectories`` (mode → :class:`Trajectory`) of ``scenario`` on ``robot`` to ``path``."""
    arrays = {"format": np.array(FORMAT), "scenario": np.array(str(scenario.path)), "stack": np.array(str(scenario.stack)),
              "robot": np.array(robot.name), "joint_names": np.array(list(robot.model.names)[1:]),
              "nq": np.array(robot.nq), "modes": np.array(list(trajectories))}
    for mode, tr in trajectories.items():
        arrays.update({f"{mode}/t": tr.t, f"{mode}/q": tr.q, f"{mode}/q_des": tr.q_des, f"{mode}/levels": tr.levels,
                       f"{mode}/level_cost": tr.level_cost, f"{mode}/error_names": np.array(tr.error_names, dtype=str),
                       f"{mode}/error_units": np.array(tr.error_units, dtype=str), f"{mode}/errors": tr.errors})
        arrays.update({f"{mode}/target/{name}": v for name, v in tr.targets.items()})
    np.savez_compressed(path, **arrays)
    return path


def load_trajectory(path) -> TrajectoryFile:
    """Read a ``trajectory.npz`` (or the results folder holding one)."""
    path = Path(path)
    if path.is_dir():
        path = path / FILE
    if not path.is_file():
        raise InvalidInput(f"{path}: no trajectory file: a results folder of `wbqp run FILE --out DIR` holds {FILE}")
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
    except (OSError, ValueError) as exc:
        raise InvalidInput(f"{path}: not a trajectory file ({exc})") from None
    if str(data.get("format", "")) != FORMAT:
        raise InvalidInput(f"{path}: not a {FORMAT} file (format {str(data.get('format', 'missing'))!r})")
    trajectories = {}
    for mode in [str(m) for m in data["modes"]]:
        prefix = f"{mode}/target/"
        targets = {k[len(prefix):]: v for k, v in data.items() if k.startswith(prefix)}
        trajectories[mode] = Trajectory(mode, data[f"{mode}/t"], data[f"{mode}/q"], data[f"{mode}/q_des"], targets,
                                        data[f"{mode}/levels"], data[f"{mode}/level_cost"],
                                        [str(s) for s in data[f"{mode}/error_names"]],
                                        [str(s) for s in data[f"{mode}/error_units"]], data[f"{mode}/errors"])
    return TrajectoryFile(path, str(data["scenario"]), str(data["stack"]), str(data["robot"]),
                          [str(s) for s in data["joint_names"]], int(data["nq"]), trajectories)
