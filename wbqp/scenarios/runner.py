"""Scenario files and their runner: IK stack → q_d → series-elastic MuJoCo simulation.

Per control tick (1 kHz): the scenario sets the stack's references for time t; the
:class:`wbqp.IKController` integrates q_d (kinematically, from its own previous q_d, as the
report's IK does); :class:`wbqp.sim.SeaSimulation` applies the centralised controller
(θ_d = q_d + K_t⁻¹τ_g from the measured state, or θ_d = q_d) and the motor impedance
controllers, and steps MuJoCo. Every tick logs the references and the measured state.

A scenario file may name its robot (``robot:``, the same forms as a stack file's: a name, a
path relative to the file, or a mapping ``{urdf: ..., srdf: ..., home: ...}``); without one, and
without a robot passed to :func:`run_scenario`, it runs its stack file's robot (CENTAURO if the
stack file names none).

Scenario kinds (``scenario:``):

* ``pelvis_height`` — pelvis height steps (``steps`` [m], each held ``hold`` [s]); metrics
  per mode: ``lowest_height_held_m`` (the lowest step whose last 2 s stay within 1 cm of
  the reference with the robot upright; holds shorter than 2 s are refused), ``knee_link_error_steady_rad`` and
  ``knee_motor_error_steady_rad`` (front-left knee, signed mean over the last second of that
  hold: link q − q_d, motor θ − θ_d; ``steps`` has them for every step), ``fell``;
* ``com_circle`` — the CoM along a circle of ``radius`` [m] and ``period`` [s] at constant
  height for ``duration`` [s]; metrics: ``com_error_rms_m``, ``com_error_max_m``,
  ``contact_slip_max_m`` (the wheels' contact points, horizontal), ``upright``;
* ``wheeled`` — driving (report §3.3): ``segments`` of constant pelvis twists, or a
  ``circle`` with velocity steps; also a ``kinematic`` mode (the IK alone). See
  :mod:`wbqp.scenarios.wheeled`;
* ``reach`` — a Frame task to each of ``targets`` (offsets [m, world] from its home
  position), each held ``hold`` [s]; metrics per target (:class:`_ReachRun`).

Modes: ``with_centralised`` / ``without_centralised`` (the series-elastic model, a robot.yaml
robot), ``kinematic`` (the IK alone: com_circle, wheeled, reach) and ``simulated`` (MuJoCo with
rigid joints and position servos, :class:`wbqp.sim.ServoSimulation`, any robot: com_circle, reach).
"""

from __future__ import annotations

import json
import logging
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InvalidInput, StackFileError
from ..stackfile import load_stack

log = logging.getLogger(__name__)

MODES = ("with_centralised", "without_centralised")
KINEMATIC = "kinematic"  # the IK alone (q = q_d)
SIMULATED = "simulated"  # MuJoCo with rigid joints and position servos (wbqp.sim.ServoSimulation): any robot
_COMMON = {"scenario", "stack", "description", "modes", "sim", "robot"}
_KEYS = {
    "pelvis_height": _COMMON | {"steps", "hold", "pelvis_gain"},
    "com_circle": _COMMON | {"radius", "period", "duration"},
    "wheeled": _COMMON | {"segments", "circle", "ramp", "base_feedback"},
    "reach": _COMMON | {"task", "targets", "hold"},
}
#: the modes each scenario kind runs in (the series-elastic modes need a robot.yaml robot)
_VALID_MODES = {"pelvis_height": list(MODES), "com_circle": [*MODES, KINEMATIC, SIMULATED],
                "wheeled": [*MODES, KINEMATIC], "reach": [KINEMATIC, SIMULATED]}
_SIM_KEYS = {"gravity_method", "motor_bandwidth_hz", "damping_ratio", "integral_hz", "stiffness_scale", "wheel_shape"}


@dataclass
class Scenario:
    """A loaded scenario file (see the module docstring)."""

    path: Path
    kind: str
    stack: str
    modes: list[str]
    sim: dict
    params: dict
    #: the file's ``robot`` value (a name, a path relative to the file, or a mapping {urdf: ...}:
    #: wbqp.stackfile.robot_spec); None: the runner's default robot
    robot: object = None


@dataclass
class ScenarioResult:
    """Metrics per mode, and the logged time series per mode (arrays, SI units)."""

    scenario: Scenario
    metrics: dict
    series: dict = field(default_factory=dict)
    frames: dict = field(default_factory=dict)  # mode → (mujoco.MjModel, [(label, qpos)]) for rendering
    #: mode → (simulated time [s], wall time of its loop [s]): the loop's speed (not in the metrics, which repeat)
    timing: dict = field(default_factory=dict)
    #: mode → :class:`wbqp.scenarios.trajectory.Trajectory`, sampled at 100 Hz (written as trajectory.npz)
    trajectories: dict = field(default_factory=dict)
    robot: object = None  # the RobotModel it ran on

    def real_time(self) -> str:
        """One line per mode: simulated time, wall time and their ratio (≥ 1: faster than real time)."""
        return "\n".join(f"{mode}: {sim:.1f} s simulated in {wall:.1f} s: {sim / wall:.2f}× real time "
                         f"({_WHAT.get(mode, 'MuJoCo, the series-elastic joints and their controllers, the IK at 1 kHz')})"
                         for mode, (sim, wall) in self.timing.items())


_WHAT = {KINEMATIC: "the IK alone", SIMULATED: "MuJoCo, rigid joints and position servos, the IK at 1 kHz"}


def load_scenario(path) -> Scenario:
    """Read and validate a scenario file (a path or the name of a shipped one)."""
    from ..stackfile import read_yaml, resolve_stack_path

    path = resolve_stack_path(path)
    data = read_yaml(path)  # the stack files' bounds: UTF-8, size, depth, no tags, no complex keys
    if not isinstance(data, dict) or "scenario" not in data:
        raise StackFileError(path, f"a scenario file has a 'scenario' key, one of {sorted(_KEYS)}", key="scenario")
    kind = data["scenario"]
    if kind not in _KEYS:
        raise StackFileError(path, f"unknown scenario {kind!r}; scenarios: {sorted(_KEYS)}", key="scenario")
    unknown = set(data) - _KEYS[kind]
    if unknown:
        raise StackFileError(path, f"unknown keys {sorted(unknown)}; valid keys: {sorted(_KEYS[kind])}", key=min(unknown))
    if not isinstance(data.get("stack"), str) or not data["stack"]:
        raise StackFileError(path, "missing 'stack': the stack file the scenario runs", key="stack")
    valid = _VALID_MODES[kind]
    modes = data.get("modes", list(MODES) if kind != "reach" else valid)
    if not isinstance(modes, list) or not modes or any(m not in valid for m in modes) or len(set(modes)) != len(modes):
        raise StackFileError(path, f"modes must be a list of distinct names among {valid}, got {modes!r}", key="modes")
    sim = data.get("sim") or {}
    if not isinstance(sim, dict) or set(sim) - _SIM_KEYS:
        raise StackFileError(path, f"sim is a mapping with keys among {sorted(_SIM_KEYS)}, got {sim!r}", key="sim")
    for key, value in sim.items():
        if key == "gravity_method":
            if value not in ("qr", "force-distribution"):
                raise StackFileError(path, f"gravity_method must be 'qr' or 'force-distribution', got {value!r}", key="sim")
        elif key == "wheel_shape":
            if value not in ("cylinder", "sphere"):
                raise StackFileError(path, f"sim.wheel_shape must be 'cylinder' or 'sphere', got {value!r}", key="sim")
        elif not _positive(value):
            raise StackFileError(path, f"sim.{key} must be a positive number, got {value!r}", key="sim")
    if "robot" in data:
        from ..stackfile import robot_spec

        robot_spec(path, data["robot"])  # the shape, as a stack file's; loaded by run_scenario
    params = {k: v for k, v in data.items() if k not in ("scenario", "stack", "description", "modes", "sim", "robot")}
    required = {"pelvis_height": ("steps", "hold"), "com_circle": ("radius", "period", "duration"), "wheeled": (),
                "reach": ("task", "targets", "hold")}[kind]
    for key in required:
        if key not in params:
            raise StackFileError(path, f"missing {key!r} for a {kind} scenario", key=key)
    if kind == "wheeled":
        from .wheeled import check_params

        check_params(path, params)
    if kind == "reach":
        targets = params["targets"]
        if not isinstance(params["task"], str) or not params["task"]:
            raise StackFileError(path, f"task is the name of the stack's Frame task to move, got {params['task']!r}", key="task")
        if not (isinstance(targets, list) and targets and all(
                isinstance(t, list) and len(t) == 3 and all(_number(x) and abs(x) <= 10.0 for x in t) for t in targets)):
            raise StackFileError(path, "targets is a list of position offsets [x, y, z] [m, world] from the task's "
                                 f"home position (each within ±10 m), got {targets!r}", key="targets")
    if kind == "pelvis_height":
        steps = params["steps"]
        if not isinstance(steps, list) or not steps or not all(_positive(z) and 0.1 < z < 1.5 for z in steps):
            raise StackFileError(path, f"steps must be a list of pelvis heights in m (0.1, 1.5), got {steps!r}", key="steps")
    for key in ("hold", "radius", "period", "duration", "pelvis_gain"):
        if key in params and not _positive(params[key]):
            raise StackFileError(path, f"{key} must be a positive number", key=key)
    stack = str(data["stack"])
    beside = Path(path).parent / stack  # a path is relative to the scenario file; a bare name is a shipped stack
    if (Path(stack).suffix or len(Path(stack).parts) > 1) and not Path(stack).is_absolute() and beside.is_file():
        stack = str(beside)
    return Scenario(path, kind, stack, modes, sim, params, data.get("robot"))


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and bool(np.isfinite(value))


def _positive(value) -> bool:
    return _number(value) and value > 0


HELD_WINDOW = 2.0  # s: a step is held when the last 2 s of its hold stay within 1 cm


def run_scenario(scenario, robot=None, out: Path | None = None, time_scale: float = 1.0,
                 progress: bool = False) -> ScenarioResult:
    """Run ``scenario`` (a :class:`Scenario` or a path) in each of its modes; write ``out`` if given.

    ``robot``: a :class:`wbqp.RobotModel`; None loads the file's ``robot``, or CENTAURO without one.
    ``time_scale`` < 1 shortens every hold and duration (the CI's short versions).
    """
    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    if not _positive(time_scale):
        raise InvalidInput(f"time_scale must be a positive number, got {time_scale!r}")
    if sc.kind == "pelvis_height" and sc.params["hold"] * time_scale < HELD_WINDOW:
        raise InvalidInput(f"{sc.path}: hold × time_scale = {sc.params['hold'] * time_scale:g} s is shorter than the "
                           f"{HELD_WINDOW:g} s over which a step must be held")
    if sc.kind == "com_circle" and sc.params["duration"] * time_scale < 0.1:
        raise InvalidInput(f"{sc.path}: duration × time_scale must be at least 0.1 s")
    if robot is None:
        robot = scenario_robot(sc)
    from .wheeled import WheeledRun

    series_elastic = [m for m in sc.modes if m in MODES]
    if series_elastic and robot.description is None:
        raise InvalidInput(f"{sc.path}: modes {series_elastic} simulate series-elastic joints, which need a robot.yaml "
                           f"description; robot {robot.name!r} (a URDF) runs the modes {KINEMATIC!r} and {SIMULATED!r}")
    runs = {"pelvis_height": _PelvisRun, "com_circle": _CircleRun, "wheeled": WheeledRun, "reach": _ReachRun}
    metrics, series, frames, timing, trajectories = {}, {}, {}, {}, {}
    for mode in sc.modes:
        run = runs[sc.kind](robot, sc, mode, time_scale, progress)
        start = time.perf_counter()
        metrics[mode], series[mode] = run.execute()
        wall = time.perf_counter() - start
        run.recorder.after_tick(last=True)  # the last tick's state, whatever the sampling left
        trajectories[mode] = run.recorder.trajectory(mode)
        timing[mode] = (run.sim.time if run.sim is not None else run.ctrl.t + run.ctrl.dt, wall)
        frames[mode] = (run.sim.model if run.sim is not None else robot.mujoco_model(), run.frames)
    metrics = {"time_scale": time_scale, **metrics}
    result = ScenarioResult(sc, metrics, series, frames, timing, trajectories, robot)
    if out is not None:
        write_outputs(result, Path(out))
    return result


def scenario_robot(sc: Scenario):
    """The robot a scenario runs on: the file's ``robot``, else its stack file's, else CENTAURO."""
    from ..robot import load_robot
    from ..stackfile import load_robot_spec, read_yaml, resolve_stack_path

    if sc.robot is not None:
        return load_robot_spec(sc.path, sc.robot)
    stack_path = resolve_stack_path(sc.stack)
    spec = read_yaml(stack_path)
    named = spec.get("robot") if isinstance(spec, dict) else None
    return load_robot_spec(stack_path, named) if named is not None else load_robot("centauro")


class _Run:
    """One mode of a scenario: the stack, the controller, the simulation and the log."""

    def __init__(self, robot, sc: Scenario, mode: str, time_scale: float, progress: bool):
        from ..controller import IKController
        from ..sim import SeaSimulation

        self.robot, self.sc, self.mode, self.scale, self.progress = robot, sc, mode, time_scale, progress
        self.stack = load_stack(sc.stack, robot)
        self.ctrl = IKController(robot, self.stack)
        self.q_d = robot.home()
        self.log: dict[str, list] = {}
        self.frames: list[tuple[str, np.ndarray]] = []  # (label, MuJoCo qpos) snapshots
        self.sim = None
        from .trajectory import Recorder

        self.recorder = Recorder(self)  # trajectory.npz: sampled at 100 Hz by after_tick()
        if mode == KINEMATIC:
            from ..mujoco_map import JointMap

            self.jmap = JointMap(robot, robot.mujoco_model())
            self.dt = self.ctrl.dt
            return
        if mode == SIMULATED:
            from ..sim import ServoSimulation

            bad = sorted(set(sc.sim) - {"gravity_method"})
            if bad:
                raise InvalidInput(f"{sc.path}: sim options {bad} are the series-elastic simulation's; "
                                   f"the {SIMULATED!r} mode takes gravity_method only")
            self.sim = ServoSimulation(robot, **sc.sim)
            if robot.floating and robot.description is None:  # a URDF's home: its lowest collision point on the floor
                from ..sim.urdf_scene import standing_configuration

                self.q_d = standing_configuration(robot, self.q_d)
            self.sim.reset(self.q_d)
            self.dt = self.sim.dt
            return
        sim_opts = {k: v for k, v in sc.sim.items() if k != "stiffness_scale"}
        transmission = None
        if "stiffness_scale" in sc.sim:
            from dataclasses import replace

            from ..control.sea import SeriesElastic

            base = SeriesElastic.from_robot(robot)
            transmission = replace(base, stiffness=base.stiffness * float(sc.sim["stiffness_scale"]))
        self.sim = SeaSimulation(robot, centralised=(mode == "with_centralised"), transmission=transmission, **sim_opts)
        self.dt = self.sim.dt

    def snapshot(self, label: str) -> None:
        qpos = self.jmap.q_to_mujoco(self.q_d) if self.sim is None else self.sim.data.qpos
        self.frames.append((label, np.array(qpos)))

    def record(self, **values) -> None:
        for k, v in values.items():
            self.log.setdefault(k, []).append(v)

    def tick(self) -> np.ndarray:
        """One control tick (and simulation step); returns q̇ [rad/s, m/s]."""
        qdot, self.q_d = self.ctrl.step(self.q_d)
        if self.sim is not None:
            self.sim.step(self.q_d, qdot)
        self.recorder.after_tick()
        return qdot

    def measured(self) -> np.ndarray:
        """The configuration (nq,): the simulation's, or q_d for the IK alone."""
        return self.q_d if self.sim is None else self.sim.measured_q()

    def upright(self) -> bool:
        """The base above 60 % of its home height and tilted less than 30° (a fixed base always is)."""
        if not self.robot.floating:
            return True
        q = self.measured()
        x, y = q[3], q[4]  # the base quaternion (x, y, z, w): its z axis's z component is 1 − 2(x² + y²)
        height = 0.2 if self.robot.description is not None else 0.6 * float(self.robot.home()[2])
        return bool(q[2] > height and 1.0 - 2.0 * (x * x + y * y) > np.cos(np.radians(30)))

    def contact_points(self, q: np.ndarray) -> np.ndarray:
        """The wheels' contact points and the stack's contacts on frames (k, 3) [m, world] at q."""
        from ..constraints.frame_contact import FrameContact

        pts = [self.robot.contact_points(q)]
        self.robot.update(q)
        pts += [t.contact_points() for t in self.stack.tasks() + self.stack.constraints() if isinstance(t, FrameContact)]
        return np.vstack(pts)

    def bar(self, total: int):
        from tqdm import tqdm

        return tqdm(total=total, desc=f"{self.sc.kind} [{self.mode}]", unit="tick", disable=not self.progress, leave=False)


class _PelvisRun(_Run):
    def execute(self):
        p = self.sc.params
        if "pelvis_gain" in p:
            self.stack.task("pelvis").gain = float(p["pelvis_gain"])
        hold = float(p["hold"]) * self.scale
        n_hold = round(hold / self.sim.dt)
        knee_e = self.sim.scene.joints.index("knee_pitch_1")

        steps, held, fell = [float(z) for z in p["steps"]], [], False
        with self.bar(n_hold * len(steps)) as bar:
            for z in steps:
                target = self.robot.frame_placement("pelvis", self.robot.home())
                target.translation[2] = z
                self.stack.task("pelvis").set_target(target)
                zs, link, motor = [], [], []
                for _ in range(n_hold):
                    self.tick()
                    bar.update()
                    zm = float(self.sim.data.qpos[2])
                    le = self.sim.link_positions()[knee_e] - self.sim.q_d_elastic[knee_e]
                    me = self.sim.motor_positions()[knee_e] - self.sim.theta_d[knee_e]
                    zs.append(zm), link.append(le), motor.append(me)
                    self.record(t=self.sim.time, z_ref=z, z_des=float(self.q_d[2]), z=zm, knee_link=le, knee_motor=me)
                self.snapshot(f"{self.mode}, pelvis reference {z:.2f} m, t = {self.sim.time:.1f} s")
                up = self.upright()
                fell = fell or not up
                last2 = np.array(zs[-round(HELD_WINDOW / self.sim.dt):])
                last1 = slice(-round(min(1.0, hold) / self.sim.dt), None)
                ok = up and bool(np.all(np.abs(last2 - z) < 0.01))
                held.append((z, ok, float(np.mean(link[last1])), float(np.mean(motor[last1]))))
                if not up:
                    break
        good = [h for h in held if h[1]]
        lowest = min(good, key=lambda h: h[0]) if good else None
        metrics = {
            "lowest_height_held_m": lowest[0] if lowest else None,
            "knee_link_error_steady_rad": lowest[2] if lowest else None,
            "knee_motor_error_steady_rad": lowest[3] if lowest else None,
            "fell": fell,
            "steps": [{"height_m": h[0], "held": h[1], "knee_link_error_rad": h[2], "knee_motor_error_rad": h[3]}
                      for h in held],
        }
        return metrics, {k: np.array(v) for k, v in self.log.items()}


class _CircleRun(_Run):
    def execute(self):
        p = self.sc.params
        R, period = float(p["radius"]), float(p["period"])
        duration = float(p["duration"]) * self.scale
        w = 2 * np.pi / period
        com0 = self.robot.com(self.q_d)
        centre = com0 - [R, 0.0, 0.0]

        def circle(t):
            return (centre + R * np.array([np.cos(w * t), np.sin(w * t), 0.0]),
                    R * w * np.array([-np.sin(w * t), np.cos(w * t), 0.0]))

        self.stack.task("com").set_trajectory(circle)
        p0 = self.contact_points(self.q_d)
        n = round(duration / self.dt)
        upright, limits = True, _LimitWatch(self.robot)
        with self.bar(n) as bar:
            for k in range(n):
                self.tick()
                bar.update()
                t = (k + 1) * self.dt
                q = self.measured()
                com = self.robot.com(q)
                ref = circle(t)[0]
                p = self.contact_points(q)
                slip = float(np.linalg.norm(p[:, :2] - p0[:, :2], axis=1).max(initial=0.0))
                limits.see(q)
                self.record(t=t, com_ref_x=ref[0], com_ref_y=ref[1], com_x=com[0], com_y=com[1],
                            com_z=com[2], com_error=float(np.linalg.norm(com - ref)), slip=slip,
                            contact_drift=float(np.linalg.norm(p - p0, axis=1).max(initial=0.0)))
                if (k + 1) % max(1, n // 4) == 0:
                    self.snapshot(f"{self.mode}, t = {t:.1f} s")
                if k % 500 == 0 and not self.upright():
                    upright = False
                    break
        e = np.array(self.log["com_error"])
        metrics = {"com_error_rms_m": float(np.sqrt(np.mean(e**2))), "com_error_max_m": float(e.max()),
                   "contact_slip_max_m": float(np.max(self.log["slip"])),
                   "contact_drift_max_m": float(np.max(self.log["contact_drift"])),
                   "joint_limit_violation_max_rad": limits.worst, "upright": upright and self.upright()}
        return metrics, {k: np.array(v) for k, v in self.log.items()}


class _LimitWatch:
    """The worst excursion of the actuated joints beyond their position limits [rad, m]."""

    def __init__(self, robot):
        idx = [robot.q_index(n) for n in robot.actuated_joint_names]
        self.q = np.array([i.start for i in idx if i.stop - i.start == 1], dtype=int)  # continuous joints have none
        self.lo, self.hi = robot.model.lowerPositionLimit[self.q], robot.model.upperPositionLimit[self.q]
        self.worst = 0.0

    def see(self, q: np.ndarray) -> None:
        if self.q.size:
            self.worst = max(self.worst, float(np.max(self.lo - q[self.q])), float(np.max(q[self.q] - self.hi)))


class _ReachRun(_Run):
    """The stack's Frame task ``task`` to each of ``targets`` (offsets [m, world] from its home position,
    orientation kept), each held ``hold`` [s]. Metrics per target: the final position error, whether it
    was reached (within 1e-6 m), the tick-to-tick RMS change of q̇ (per joint) over the hold's last 0.5 s
    [rad/s] (a target out of reach must settle, not chatter)."""

    def execute(self):
        p = self.sc.params
        task = self.stack.task(p["task"])
        frame = getattr(task, "distal_link", None)
        if frame is None:
            raise InvalidInput(f"{self.sc.path}: task {p['task']!r} is a {type(task).__name__}, not a Frame task")
        home = self.robot.frame_placement(frame, self.robot.home())
        n = round(float(p["hold"]) * self.scale / self.dt)
        last = max(2, min(n, round(0.5 / self.dt)))
        limits, results = _LimitWatch(self.robot), []
        with self.bar(n * len(p["targets"])) as bar:
            for i, offset in enumerate(p["targets"]):
                target = home.copy()
                target.translation = home.translation + np.asarray(offset, dtype=float)
                task.set_target(target)
                qdots = []
                for k in range(n):
                    qdots.append(self.tick().copy())
                    bar.update()
                    q = self.measured()
                    limits.see(q)
                    err = float(np.linalg.norm(self.robot.frame_position(frame, q) - target.translation))
                    self.record(t=(i * n + k + 1) * self.dt, error=err, target=i)
                self.snapshot(f"{self.mode}, target {i + 1}, t = {(i + 1) * n * self.dt:.1f} s")
                dq = np.diff(np.array(qdots[-last:]), axis=0)
                results.append({"offset_m": [float(x) for x in offset], "error_m": err, "reached": err <= 1e-6,
                                "qdot_change_rms_rad_s": float(np.sqrt(np.mean(dq**2)))})
        metrics = {"targets": results, "joint_limit_violation_max_rad": limits.worst}
        return metrics, {k: np.array(v) for k, v in self.log.items()}


def write_outputs(result: ScenarioResult, out: Path) -> None:
    """``out/metrics.json``, ``out/trajectory.npz`` (:mod:`wbqp.scenarios.trajectory`) and the plots (PNG)."""
    out.mkdir(parents=True, exist_ok=True)
    meta = {"scenario": str(result.scenario.path), "kind": result.scenario.kind, "stack": result.scenario.stack}
    (out / "metrics.json").write_text(json.dumps({**meta, **result.metrics}, indent=2))
    if result.trajectories:
        from .trajectory import FILE, save_trajectory

        save_trajectory(out / FILE, result.scenario, result.robot, result.trajectories)
    from . import plots

    plots.write(result, out)
    plots.render_frames(result, out)
    log.info("wrote %s", out)

