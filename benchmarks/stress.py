"""Stress: the balance stack under targets that jump, go out of reach and move fast, for a minute at 1 kHz.

    python -m benchmarks.stress [--seconds 60] [--seed 0] [--out benchmarks/results]

``tasks/centauro_balance.yaml`` (contacts / CoM + pelvis orientation / posture, joint
position and velocity limits hard) with :class:`~wbqp.IKController` in a kinematic loop
(q ← q_next, dt = 1 ms, one BLAS thread), under a seeded, deterministic schedule of
20 s cycles (:func:`schedule`), each drawn anew from the seed:

* ``hold`` (1 s): the home CoM and pelvis orientation;
* ``jumps`` (8 s): every 0.4–0.6 s the CoM target steps by 5–30 cm in a random direction
  (kept within 30 cm of home) and the pelvis orientation target jumps to a random rotation
  of up to 0.3 rad from home;
* ``CoM 2 m away`` (2 s, a random horizontal direction), ``recover`` (1 s, home),
  ``CoM 1.5 m up`` (2 s), ``pelvis 1 rad off`` (1 s, the CoM home, the pelvis pitched and
  rolled by 1 rad together), ``recover`` (1 s): out of reach;
* ``circle 0.1 m at 3 Hz`` (3 s): the CoM on a horizontal circle of 0.1 m radius at 3 Hz
  (1.9 m/s, its velocity fed forward), starting at the home CoM;
* ``recover`` (1 s): home.

Only ``IKController.step`` is timed. A twin controller (its own model and stack, the same
targets) is stepped at the same configurations right after the measured one: a tick slow
in both is the solve's cost, a tick slow in one only is the machine's noise (this machine
is shared); its q̇ is also compared bitwise with the measured one's (determinism).

Reported: the ticks with a failed level, per level (level 1: the contacts), those with no
level solved (the controller held q̇ = 0) and those with every level failed (hard rows
infeasible); median, p99 and worst tick [µs] and worst / median, of the measured
controller, of min(measured, twin) and of the measured tick's thread CPU time (which
leaves out the time other processes had the core); the CoM error at the end against the last target
[m]; the largest joint position-limit violation [rad] and contact drift from home [m];
non-finite commands and exceptions; the same per segment kind; and the slowest ticks by
the measured tick's CPU time, with both controllers' wall times, the solve (path,
iterations) and the target. Written, dated, to
``--out`` as ``stress_<date>.md``.
"""

from __future__ import annotations

import argparse
import logging
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

import wbqp

from ._long_run import DESCHEDULED_S, DT, Evaluator, GcWatch, GuardedLoop, LevelCounts, degraded_ticks, \
    one_blas_thread, percentiles_us, touched
from ._report import machine_info, markdown_table, write_report

ROOT = Path(__file__).resolve().parents[1]
STACK = "centauro_balance"
CYCLE_S = 20.0  # s, one cycle of the schedule
JUMP_STEP = (0.05, 0.30)  # m, the CoM target's step
JUMP_RANGE = 0.30  # m, the CoM jump targets' largest distance from home
JUMP_TILT = 0.30  # rad, the pelvis jump targets' largest rotation from home
JUMP_EVERY = (0.4, 0.6)  # s
FAR, UP, TILT = 2.0, 1.5, 1.0  # m, m, rad: the out-of-reach targets
CIRCLE = (0.10, 3.0)  # m, Hz
SLOWEST = 10  # ticks listed

log = logging.getLogger(__name__)


# ---------------------------------------------------------------------- the schedule
@dataclass(frozen=True)
class Segment:
    """One piece of the schedule on [start, end) [s]: a fixed CoM target [m, world] or the circle; a pelvis rotation."""

    kind: str
    start: float
    end: float
    com: np.ndarray  # the fixed target, or the circle's centre
    rotation: np.ndarray  # (3, 3), world
    circle: tuple[float, float] | None = None  # (radius m, frequency Hz)

    def com_target(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The CoM target at ``t`` [s]: position [m] and velocity [m/s], world."""
        if self.circle is None:
            return self.com, np.zeros(3)
        r, f = self.circle
        w = 2 * math.pi * f
        a = w * (t - self.start)
        return (self.com + r * np.array([math.cos(a), math.sin(a), 0.0]),
                r * w * np.array([-math.sin(a), math.cos(a), 0.0]))


def _random_unit(rng: np.random.Generator, dim: int) -> np.ndarray:
    v = rng.normal(size=dim)
    return v / np.linalg.norm(v)


def _jumps(rng: np.random.Generator, t0: float, t1: float, c0: np.ndarray, R0: np.ndarray) -> list[Segment]:
    """The ``jumps`` segments on [t0, t1): CoM steps of JUMP_STEP within JUMP_RANGE of ``c0``, pelvis tilts."""
    out, c, t = [], c0.copy(), t0
    while t < t1 - 1e-9:
        step = _random_unit(rng, 3) * rng.uniform(*JUMP_STEP)
        new = c + step if np.linalg.norm(c + step - c0) <= JUMP_RANGE else c - step
        if np.linalg.norm(new - c0) > JUMP_RANGE:
            new = c0 + (new - c0) * JUMP_RANGE / np.linalg.norm(new - c0)
        c = new
        R = R0 @ pin.exp3(_random_unit(rng, 3) * rng.uniform(0.0, JUMP_TILT))
        end = min(t1, t + rng.uniform(*JUMP_EVERY))
        out.append(Segment("jumps", t, end, c.copy(), R))
        t = end
    return out


def _cycle(rng: np.random.Generator, t0: float, c0: np.ndarray, R0: np.ndarray) -> list[Segment]:
    """One CYCLE_S cycle of the schedule starting at ``t0`` [s] (see the module docstring)."""
    far = np.append(_random_unit(rng, 2) * FAR, 0.0)
    tilted = R0 @ pin.utils.rpyToMatrix(TILT / math.sqrt(2), TILT / math.sqrt(2), 0.0)
    r, _ = CIRCLE
    seq: list[tuple[str, float, np.ndarray, np.ndarray, tuple[float, float] | None]] = [
        ("CoM 2 m away", 2.0, c0 + far, R0, None), ("recover", 1.0, c0, R0, None),
        ("CoM 1.5 m up", 2.0, c0 + [0.0, 0.0, UP], R0, None), ("pelvis 1 rad off", 1.0, c0, tilted, None),
        ("recover", 1.0, c0, R0, None), ("circle 0.1 m at 3 Hz", 3.0, c0 - [r, 0.0, 0.0], R0, CIRCLE),
        ("recover", 1.0, c0, R0, None)]
    out = [Segment("hold", t0, t0 + 1.0, c0, R0), *_jumps(rng, t0 + 1.0, t0 + 9.0, c0, R0)]
    t = t0 + 9.0
    for kind, length, com, R, circle in seq:
        out.append(Segment(kind, t, t + length, np.asarray(com, dtype=float), R, circle))
        t += length
    return out


def schedule(robot: wbqp.RobotModel, seconds: float, seed: int) -> list[Segment]:
    """The seeded target schedule over [0, ``seconds``) [s]: CYCLE_S cycles, the last one cut at ``seconds``."""
    rng = np.random.default_rng(seed)
    q = robot.home()
    c0, R0 = robot.com(q), robot.frame_placement("pelvis", q).rotation.copy()
    out: list[Segment] = []
    t = 0.0
    while t < seconds:
        out += _cycle(rng, t, c0, R0)
        t += CYCLE_S
    return [s for s in out if s.start < seconds]


KINDS = ("hold", "jumps", "CoM 2 m away", "CoM 1.5 m up", "pelvis 1 rad off", "circle 0.1 m at 3 Hz", "recover")


# ---------------------------------------------------------------------- the run
@dataclass
class KindStats:
    """Per segment kind: ticks, failures per level, worst limit violation [rad] and contact drift [m]."""

    failures: LevelCounts
    ticks: int = 0
    limit: float = -math.inf
    drift: float = 0.0


@dataclass
class StressResult:
    """The stress run. Times in µs, lengths in m, angles in rad."""

    seconds: float
    seed: int
    ticks: int
    wall_s: float
    times_us: tuple[float, float, float]  # the measured controller's median, p99, worst
    both_us: tuple[float, float, float]  # the same of min(measured, twin) per tick: machine noise filtered
    cpu_us: tuple[float, float, float]  # the same of the measured tick's thread CPU time
    descheduled: int  # ticks whose wall time exceeded their CPU time by more than DESCHEDULED_S
    gc_in_step: str  # the garbage collections inside the measured step: count per generation, longest pause
    failures: LevelCounts
    per_kind: dict[str, KindStats]
    kind_times: dict[str, tuple[float, float, float, float]]  # median, p99, worst (wall); worst CPU time
    nonfinite: int
    exceptions: int
    first_error: str | None
    final_com_error: float
    final_kind: str
    limit_violation_max: float
    contact_drift_max: float
    twin_differs: int  # ticks whose twin's q̇ was not bitwise the measured one's
    slowest: list[tuple[float, float, float, float, str, str, str]] = field(default_factory=list)

    @property
    def ratio(self) -> float:
        """Worst over median tick of the measured controller."""
        return self.times_us[2] / self.times_us[0]


def _describe(seg: Segment, c0: np.ndarray, R0: np.ndarray) -> str:
    """The segment's target relative to home: the CoM offset [m] and the pelvis rotation [rad]."""
    if seg.circle is not None:
        return f"circle r = {seg.circle[0]:g} m at {seg.circle[1]:g} Hz"
    d = seg.com - c0
    tilt = float(np.linalg.norm(pin.log3(R0.T @ seg.rotation)))
    return f"CoM {np.array2string(d, precision=3, suppress_small=True)} m from home, pelvis {tilt:.2f} rad"


def _set_targets(stacks: list[wbqp.Stack], seg: Segment, t: float, new: bool) -> None:
    """Each stack's CoM target at ``t`` [s] (every tick on the circle) and, on a ``new`` segment, the pelvis's."""
    if not new and seg.circle is None:
        return
    com = seg.com_target(t)
    for stack in stacks:
        stack.task("com").set_target(*com)
        if new:
            stack.task("pelvis").set_target(seg.rotation)


class _Twin:
    """A second controller on its own model and stack, stepped at the measured loop's configurations.

    Its tick time [s] against the measured one's tells solver cost (both slow) from machine
    noise (one slow); its q̇ against the measured one's checks that the tick is deterministic.
    """

    def __init__(self) -> None:
        self.robot = wbqp.load_robot("centauro")
        self.stack = wbqp.load_stack(STACK, self.robot)
        self.ctrl = wbqp.IKController(self.robot, self.stack)
        self.out = (np.zeros(self.robot.nv), np.zeros(self.robot.nq))
        self.differs = 0  # ticks whose q̇ is not bitwise the measured one's

    def tick(self, q: np.ndarray, t: float, qdot: np.ndarray) -> float:
        t0 = time.perf_counter()
        try:
            self.ctrl.step(q, t, out=self.out)
        except Exception:  # noqa: BLE001 - the measured loop counts exceptions; here only the time matters
            pass
        elapsed = time.perf_counter() - t0
        self.differs += not np.array_equal(self.out[0], qdot)
        return elapsed


class _Slowest:
    """The SLOWEST ticks by the measured tick's CPU time, with the solve's figures (constant size)."""

    def __init__(self) -> None:
        # (CPU µs, t s, wall µs, the twin's wall µs, segment kind, target, solve)
        self.rows: list[tuple[float, float, float, float, str, str, str]] = []

    def threshold(self) -> float:
        """The time [µs] a tick must exceed to enter the list."""
        return self.rows[-1][0] if len(self.rows) >= SLOWEST else -math.inf

    def add(self, t: float, cpu_us: float, a_us: float, b_us: float, kind: str, target: str, solve: str) -> None:
        self.rows.append((cpu_us, t, a_us, b_us, kind, target, solve))
        self.rows.sort(key=lambda r: -r[0])
        del self.rows[SLOWEST:]


def run(seconds: float, seed: int = 0) -> StressResult:
    """The stress run over ``seconds`` [s] of simulated time; see the module docstring."""
    n = int(round(seconds / DT))
    robot = wbqp.load_robot("centauro")
    stack = wbqp.load_stack(STACK, robot)
    segments = schedule(robot, seconds, seed)
    q0 = robot.home()
    c0, R0 = robot.com(q0), robot.frame_placement("pelvis", q0).rotation.copy()
    levels = list(range(1, len(stack.levels) + 1))
    per_kind = {k: KindStats(LevelCounts(levels)) for k in KINDS}
    times, twin_times, cpu = touched(n), touched(n), touched(n)
    kind_of = np.zeros(n, dtype=np.int8)
    ev = Evaluator()
    ev.at(q0)
    p0 = ev.contact_points().copy()
    twin, slowest = _Twin(), _Slowest()
    i = -1
    wall0 = time.perf_counter()
    with degraded_ticks() as flag, GcWatch() as gc_watch:
        loop = GuardedLoop(robot, stack, flag, gc_watch=gc_watch)
        for k in range(n):
            t = k * DT
            new = i + 1 < len(segments) and t >= segments[i + 1].start - 1e-12
            i += new
            seg = segments[i]
            _set_targets([stack, twin.stack], seg, t, new)
            times[k] = loop.tick(t)
            cpu[k] = loop.last_cpu
            twin_times[k] = twin.tick(loop.q_prev, t, loop.qdot)
            kind_of[k] = KINDS.index(seg.kind)
            stats = per_kind[seg.kind]
            stats.ticks += 1
            if loop.last_status is not None:
                stats.failures.add(loop.last_status)
            if cpu[k] * 1e6 > slowest.threshold():
                info = loop.ctrl.report().info
                slowest.add(t, cpu[k] * 1e6, times[k] * 1e6, twin_times[k] * 1e6, seg.kind, _describe(seg, c0, R0),
                            f"{info.get('path')}, {info.get('iterations')} it.")
            ev.at(loop.q)
            stats.limit = max(stats.limit, ev.limit_violation())
            stats.drift = max(stats.drift, float(np.linalg.norm(ev.contact_points() - p0, axis=1).max()))
    wall = time.perf_counter() - wall0
    ev.at(loop.q)
    last = segments[i]
    final_error = float(np.linalg.norm(ev.com() - last.com_target((n - 1) * DT)[0]))
    both = np.minimum(times, twin_times)
    return StressResult(
        seconds=seconds, seed=seed, ticks=n, wall_s=wall, times_us=percentiles_us(times),
        both_us=percentiles_us(both), cpu_us=percentiles_us(cpu),
        descheduled=int(np.count_nonzero(times - cpu > DESCHEDULED_S)), gc_in_step=gc_watch.summary(),
        failures=loop.counts, per_kind=per_kind,
        kind_times={k: (*percentiles_us(times[kind_of == j]), percentiles_us(cpu[kind_of == j])[2])
                    for j, k in enumerate(KINDS)},
        nonfinite=loop.nonfinite, exceptions=loop.exceptions, first_error=loop.first_error,
        final_com_error=final_error, final_kind=last.kind,
        limit_violation_max=max(s.limit for s in per_kind.values()),
        contact_drift_max=max(s.drift for s in per_kind.values()), twin_differs=twin.differs,
        slowest=slowest.rows)


# ---------------------------------------------------------------------- report
def report_lines(r: StressResult, argv: str, info: dict[str, str]) -> list[str]:
    """The Markdown report of :func:`run`'s result."""
    levels = r.failures.levels
    med, p99, worst = r.times_us
    b_med, b_p99, b_worst = r.both_us
    summary = [["ticks", str(r.ticks)],
               *([f"ticks with level {k} failed" + (" (contacts)" if k == 1 else ""), str(r.failures.failed[k])]
                 for k in levels),
               ["ticks with a failed level", str(r.failures.any_failed)],
               ["ticks with no level solved (q̇ held at 0)", str(r.failures.none_solved)],
               ["ticks with every level failed (hard rows infeasible)", str(r.failures.hard_infeasible)],
               ["median / p99 / worst tick [µs]", f"{med:.0f} / {p99:.0f} / {worst:.0f}"],
               ["worst / median", f"{r.ratio:.1f}"],
               ["the same, min(measured, twin) per tick [µs]", f"{b_med:.0f} / {b_p99:.0f} / {b_worst:.0f} "
                f"(worst / median {b_worst / b_med:.1f})"],
               ["the same, the measured tick's thread CPU time [µs]",
                " / ".join(f"{v:.0f}" for v in r.cpu_us) + f" (worst / median {r.cpu_us[2] / r.cpu_us[0]:.1f})"],
               ["ticks that lost the core > 0.5 ms (wall − CPU)", str(r.descheduled)],
               ["garbage collections inside step, gen 0 / 1 / 2", r.gc_in_step],
               [f"final CoM error [m] (last segment: {r.final_kind})", f"{r.final_com_error:.3g}"],
               ["max joint position-limit violation [rad]", f"{max(r.limit_violation_max, 0.0):.3g}"
                + (f" (smallest margin {-r.limit_violation_max:.3g})" if r.limit_violation_max <= 0 else "")],
               ["max contact drift from home [mm]", f"{r.contact_drift_max * 1e3:.3g}"],
               ["non-finite commands", str(r.nonfinite)],
               ["exceptions", str(r.exceptions)],
               ["ticks where the twin's q̇ differed (bitwise)", str(r.twin_differs)],
               ["wall time [s]", f"{r.wall_s:.0f}"]]
    kinds = []
    for kind in KINDS:
        s = r.per_kind[kind]
        if not s.ticks:
            continue
        k_med, k_p99, k_worst, k_cpu = r.kind_times[kind]
        kinds.append([kind, str(s.ticks), f"{k_med:.0f}", f"{k_p99:.0f}", f"{k_worst:.0f}", f"{k_cpu:.0f}",
                      *(str(s.failures.failed[k]) for k in levels), str(s.failures.none_solved),
                      f"{s.limit:.3g}", f"{s.drift * 1e3:.3g}"])
    kind_header = ["segment", "ticks", "median µs", "p99 µs", "worst µs", "worst CPU µs",
                   *(f"L{k} failed" for k in levels), "none solved", "limit viol. rad", "contact drift mm"]
    slow = [[f"{t:.3f}", f"{c:.0f}", f"{a:.0f} / {b:.0f}", solve, kind, target]
            for c, t, a, b, kind, target, solve in r.slowest]
    errors = [f"First error: {r.first_error}", ""] if r.first_error else []
    return [f"# stress — {info['date'][:10]}", "",
            f"`{argv}`: `tasks/{STACK}.yaml`, IKController, {r.seconds:g} s at 1 kHz in a kinematic loop "
            f"(q ← q_next), seed {r.seed}, one BLAS thread ({info.get('BLAS / OpenMP threads', '?')}); only "
            "`IKController.step` timed. A twin controller (own model and stack, the same targets) is stepped at "
            "the same configurations right after: min(measured, twin) per tick filters most of the machine's noise "
            "(a tick slow in both is the solve's cost); the thread CPU time (thread_time) leaves out the time "
            "other processes had the core. Times in the per-segment table are wall clock unless said. The target "
            "schedule: `benchmarks/stress.py` docstring. A failed level: status \"failed\" in `report()` (the "
            "controller then returns the solution through the level above; level 1 failed: q̇ = 0). Limit "
            "violation: ≤ 0 means within the limits.", "",
            *markdown_table(["", "value"], summary), "", *errors,
            "## Per segment kind", "", *markdown_table(kind_header, kinds), "",
            f"## The {len(slow)} slowest ticks (by the measured tick's CPU time)", "",
            *markdown_table(["t [s]", "CPU µs", "wall µs, measured / twin", "solve", "segment", "target"], slow,
                            "rrrlll"),
            "", "## Machine", "", *(f"* {k}: {v}" for k, v in info.items())]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=60.0, help="simulated seconds")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results")
    args = parser.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    info = machine_info()
    with one_blas_thread() as threads:
        info.update(threads)
        result = run(args.seconds, args.seed)
    argv = f"python -m benchmarks.stress --seconds {args.seconds:g}" + (f" --seed {args.seed}" if args.seed else "")
    write_report(report_lines(result, argv, info), args.out, "stress")


if __name__ == "__main__":
    main()
