"""Scenario files and their runner: IK stack → q_d → series-elastic MuJoCo simulation.

Per control tick (1 kHz): the scenario sets the stack's references for time t; the
:class:`wbqp.IKController` integrates q_d (kinematically, from its own previous q_d, as the
report's IK does); :class:`wbqp.sim.SeaSimulation` applies the centralised controller
(θ_d = q_d + K_t⁻¹τ_g from the measured state, or θ_d = q_d) and the motor impedance
controllers, and steps MuJoCo. Every tick logs the references and the measured state.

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
  :mod:`wbqp.scenarios.wheeled`.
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
KINEMATIC = "kinematic"  # the IK alone (q = q_d), for the wheeled scenarios
_COMMON = {"scenario", "stack", "description", "modes", "sim"}
_KEYS = {
    "pelvis_height": _COMMON | {"steps", "hold", "pelvis_gain"},
    "com_circle": _COMMON | {"radius", "period", "duration"},
    "wheeled": _COMMON | {"segments", "circle", "ramp", "base_feedback"},
}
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


@dataclass
class ScenarioResult:
    """Metrics per mode, and the logged time series per mode (arrays, SI units)."""

    scenario: Scenario
    metrics: dict
    series: dict = field(default_factory=dict)
    frames: dict = field(default_factory=dict)  # mode → (mujoco.MjModel, [(label, qpos)]) for rendering
    #: mode → (simulated time [s], wall time of its loop [s]): the loop's speed (not in the metrics, which repeat)
    timing: dict = field(default_factory=dict)

    def real_time(self) -> str:
        """One line per mode: simulated time, wall time and their ratio (≥ 1: faster than real time)."""
        return "\n".join(f"{mode}: {sim:.1f} s simulated in {wall:.1f} s: {sim / wall:.2f}× real time "
                         f"({'the IK alone' if mode == KINEMATIC else 'MuJoCo, the series-elastic joints and their controllers, the IK at 1 kHz'})"
                         for mode, (sim, wall) in self.timing.items())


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
    valid = [*MODES, KINEMATIC] if kind == "wheeled" else list(MODES)
    modes = data.get("modes", list(MODES))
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
    params = {k: v for k, v in data.items() if k not in ("scenario", "stack", "description", "modes", "sim")}
    required = {"pelvis_height": ("steps", "hold"), "com_circle": ("radius", "period", "duration"), "wheeled": ()}[kind]
    for key in required:
        if key not in params:
            raise StackFileError(path, f"missing {key!r} for a {kind} scenario", key=key)
    if kind == "wheeled":
        from .wheeled import check_params

        check_params(path, params)
    if kind == "pelvis_height":
        steps = params["steps"]
        if not isinstance(steps, list) or not steps or not all(_positive(z) and 0.1 < z < 1.5 for z in steps):
            raise StackFileError(path, f"steps must be a list of pelvis heights in m (0.1, 1.5), got {steps!r}", key="steps")
    for key in ("hold", "radius", "period", "duration", "pelvis_gain"):
        if key in params and not _positive(params[key]):
            raise StackFileError(path, f"{key} must be a positive number", key=key)
    return Scenario(path, kind, str(data.get("stack", "")), modes, sim, params)


def _positive(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and np.isfinite(value) and value > 0


HELD_WINDOW = 2.0  # s: a step is held when the last 2 s of its hold stay within 1 cm


def run_scenario(scenario, robot=None, out: Path | None = None, time_scale: float = 1.0,
                 progress: bool = False) -> ScenarioResult:
    """Run ``scenario`` (a :class:`Scenario` or a path) in each of its modes; write ``out`` if given.

    ``time_scale`` < 1 shortens every hold and duration (the CI's short versions).
    """
    from ..robot import load_robot

    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    if not _positive(time_scale):
        raise InvalidInput(f"time_scale must be a positive number, got {time_scale!r}")
    if sc.kind == "pelvis_height" and sc.params["hold"] * time_scale < HELD_WINDOW:
        raise InvalidInput(f"{sc.path}: hold × time_scale = {sc.params['hold'] * time_scale:g} s is shorter than the "
                           f"{HELD_WINDOW:g} s over which a step must be held")
    if sc.kind == "com_circle" and sc.params["duration"] * time_scale < 0.1:
        raise InvalidInput(f"{sc.path}: duration × time_scale must be at least 0.1 s")
    robot = robot or load_robot("centauro")
    from .wheeled import WheeledRun

    runs = {"pelvis_height": _PelvisRun, "com_circle": _CircleRun, "wheeled": WheeledRun}
    metrics, series, frames, timing = {}, {}, {}, {}
    for mode in sc.modes:
        run = runs[sc.kind](robot, sc, mode, time_scale, progress)
        start = time.perf_counter()
        metrics[mode], series[mode] = run.execute()
        wall = time.perf_counter() - start
        timing[mode] = (run.sim.time if run.sim is not None else run.ctrl.t + run.ctrl.dt, wall)
        frames[mode] = (run.sim.model if run.sim is not None else robot.mujoco_model(), run.frames)
    metrics = {"time_scale": time_scale, **metrics}
    result = ScenarioResult(sc, metrics, series, frames, timing)
    if out is not None:
        write_outputs(result, Path(out))
    return result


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
        if mode == KINEMATIC:
            from ..mujoco_map import JointMap

            self.jmap = JointMap(robot, robot.mujoco_model())
            self.dt = self.ctrl.dt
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

    def tick(self) -> None:
        qdot, self.q_d = self.ctrl.step(self.q_d)
        self.sim.step(self.q_d, qdot)

    def upright(self) -> bool:
        R = self.robot.frame_placement(self.robot.description.root, self.sim.measured_q()).rotation
        return bool(self.sim.data.qpos[2] > 0.2 and R[2, 2] > np.cos(np.radians(30)))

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
        com0 = self.robot.com(self.robot.home())
        centre = com0 - [R, 0.0, 0.0]

        def circle(t):
            return (centre + R * np.array([np.cos(w * t), np.sin(w * t), 0.0]),
                    R * w * np.array([-np.sin(w * t), np.cos(w * t), 0.0]))

        self.stack.task("com").set_trajectory(circle)
        p0 = self.robot.contact_points(self.robot.home())[:, :2]
        n = round(duration / self.sim.dt)
        upright = True
        with self.bar(n) as bar:
            for k in range(n):
                self.tick()
                bar.update()
                q = self.sim.measured_q()
                com = self.robot.com(q)
                ref = circle((k + 1) * self.sim.dt)[0]
                slip = float(np.linalg.norm(self.robot.contact_points(q)[:, :2] - p0, axis=1).max())
                self.record(t=self.sim.time, com_ref_x=ref[0], com_ref_y=ref[1], com_x=com[0], com_y=com[1],
                            com_z=com[2], com_error=float(np.linalg.norm(com - ref)), slip=slip)
                if (k + 1) % max(1, n // 4) == 0:
                    self.snapshot(f"{self.mode}, t = {self.sim.time:.1f} s")
                if k % 500 == 0 and not self.upright():
                    upright = False
                    break
        e = np.array(self.log["com_error"])
        metrics = {"com_error_rms_m": float(np.sqrt(np.mean(e**2))), "com_error_max_m": float(e.max()),
                   "contact_slip_max_m": float(np.max(self.log["slip"])), "upright": upright and self.upright()}
        return metrics, {k: np.array(v) for k, v in self.log.items()}


def write_outputs(result: ScenarioResult, out: Path) -> None:
    """``out/metrics.json`` and the plots (PNG) of a scenario result."""
    out.mkdir(parents=True, exist_ok=True)
    meta = {"scenario": str(result.scenario.path), "kind": result.scenario.kind, "stack": result.scenario.stack}
    (out / "metrics.json").write_text(json.dumps({**meta, **result.metrics}, indent=2))
    from . import plots

    plots.write(result, out)
    plots.render_frames(result, out)
    log.info("wrote %s", out)

