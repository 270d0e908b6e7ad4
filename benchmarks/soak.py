"""Soak: the balance and the wheeled stack ticked for minutes of simulated time, memory and tick time watched.

    python -m benchmarks.soak [--minutes 10] [--seed 0] [--warmup 2000] [--out benchmarks/results]

Each stack runs alone on its own CENTAURO model, ``--minutes`` of simulated time at dt = 1 ms
in a kinematic loop (q ← q_next, ``IKController.step(q, t, out=...)``), one BLAS thread,
under a seeded target schedule that moves and jumps:

* **balance** (``tasks/centauro_balance.yaml``): the CoM target on a 5 cm circle of period
  10 s about the start CoM (its velocity fed forward), plus an offset that jumps every
  2–8 s to a new value within 3 cm horizontally and 2 cm vertically (a third of the jumps
  back to zero); the pelvis orientation held;
* **wheeled** (``tasks/centauro_wheeled.yaml``): the pelvis target integrated from a commanded
  speed v ∈ [−0.2, 0.4] m/s and yaw rate ω ∈ [−0.3, 0.3] rad/s (pose and twist, as in
  ``tests/test_native_tick.py``), a new command every 2–8 s, reached at 0.5 m/s² and
  0.5 rad/s², or at once for a third of them (a jump of speed and turn rate).

Reported per stack:

* resident memory (psutil RSS, after a garbage collection) after the warm-up (``--warmup``
  ticks) and at the end, their difference and the peak of the samples taken every 10 s;
  the harness keeps running figures and arrays allocated (and written) before the
  warm-up, so it adds nothing per tick;
* median and p99 of ``step``'s duration [µs] over the first simulated minute after the
  warm-up against the last minute (half the measured run each when it is shorter than two
  minutes), and the drift of the median [%]; the same of its thread CPU time, which leaves
  out the time the shared machine took the core away, and the count of ticks that lost
  it for more than 0.5 ms (wall − CPU); the garbage collections that ran inside ``step``
  (per generation) and the longest;
* ticks with a non-finite command, ticks that raised, ticks per failed level;
* the contacts: balance: the largest distance of a wheel's contact point (``contact_points``)
  from where it started [m]; wheeled (the rolling contacts let them move): the largest
  change of a contact point's height from the ground's [m]. For both: the rim points'
  ground-plane speed under the command (the slip: zero for a held or rolling wheel) [m/s],
  its integral (the distance slipped, per wheel, the largest) [m], and the largest row
  residual of level 1 in ``report()`` sampled once per simulated second [m/s].

:func:`run` gives one stack's :class:`SoakResult` (a test runs a few seconds of it). The
report is written, dated, to ``--out`` as ``soak_<date>.md``.
"""

from __future__ import annotations

import argparse
import logging
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

import wbqp

from ._long_run import DESCHEDULED_S, DT, Evaluator, GcWatch, GuardedLoop, LevelCounts, degraded_ticks, \
    one_blas_thread, percentiles_us, rss_mb, touched
from ._report import machine_info, markdown_table, write_report

ROOT = Path(__file__).resolve().parents[1]
STACKS = ("centauro_balance", "centauro_wheeled")
LEVEL1 = {"centauro_balance": "contacts", "centauro_wheeled": "rolling"}  # the level-1 term whose residual we read
RSS_EVERY_S = 10.0  # s of simulated time between memory samples
REPORT_EVERY = 1000  # ticks between sampled report() calls
PROGRESS_EVERY_S = 60.0  # s of simulated time between progress lines
WINDOW_S = 60.0  # s: the first and last windows of tick time compared

log = logging.getLogger(__name__)


# ---------------------------------------------------------------------- target schedules
class BalanceTargets:
    """The balance stack's CoM target: a circle about the start CoM plus an offset that jumps at random times.

    ``radius`` [m], ``period`` [s] of the circle (it starts at the start CoM, its velocity fed
    forward); every ``interval`` [s] (uniform in the range) the offset jumps to a new value
    uniform in ±``jump_xy`` [m] (x, y) and ±``jump_z`` [m] (z), or back to zero with
    probability ``p_zero``. The pelvis orientation keeps the first tick's target.
    """

    def __init__(self, robot: wbqp.RobotModel, stack: wbqp.Stack, rng: np.random.Generator, *,
                 radius: float = 0.05, period: float = 10.0, jump_xy: float = 0.03, jump_z: float = 0.02,
                 interval: tuple[float, float] = (2.0, 8.0), p_zero: float = 1 / 3):
        self.task = stack.task("com")
        self.rng, self.radius, self.omega = rng, radius, 2 * math.pi / period
        self.jump = np.array([jump_xy, jump_xy, jump_z])
        self.interval, self.p_zero = interval, p_zero
        self.centre = robot.com(robot.home()) - np.array([radius, 0.0, 0.0])
        self.offset = np.zeros(3)
        self.next_jump = float(rng.uniform(*interval))
        self.jumps = 0

    def __call__(self, t: float) -> None:
        """Set the CoM target (position [m], velocity [m/s], world) for time ``t`` [s]."""
        if t >= self.next_jump:
            self.offset = np.zeros(3) if self.rng.random() < self.p_zero else self.rng.uniform(-self.jump, self.jump)
            self.next_jump = t + float(self.rng.uniform(*self.interval))
            self.jumps += 1
        c, s = math.cos(self.omega * t), math.sin(self.omega * t)
        self.task.set_target(self.centre + self.offset + self.radius * np.array([c, s, 0.0]),
                             self.radius * self.omega * np.array([-s, c, 0.0]))


class WheeledTargets:
    """The wheeled stack's pelvis target: a planar drive integrated from a commanded speed and yaw rate.

    Every ``interval`` [s] a new command v ∈ ``speed`` [m/s] (along the pelvis heading),
    ω ∈ ``turn`` [rad/s]; the current (v, ω) moves towards it at ``accel`` [m/s²] and
    ``alpha`` [rad/s²], or takes it at once with probability ``p_jump`` (never the first,
    which starts from standstill). The target pose is the start pose moved by the integrated
    path and turned by the integrated yaw; its twist (world) is fed forward.
    """

    def __init__(self, robot: wbqp.RobotModel, stack: wbqp.Stack, rng: np.random.Generator, *,
                 speed: tuple[float, float] = (-0.2, 0.4), turn: tuple[float, float] = (-0.3, 0.3),
                 interval: tuple[float, float] = (2.0, 8.0), accel: float = 0.5, alpha: float = 0.5,
                 p_jump: float = 1 / 3):
        self.task = stack.task("pelvis")
        self.rng, self.speed, self.turn, self.interval = rng, speed, turn, interval
        self.accel, self.alpha, self.p_jump = accel, alpha, p_jump
        self.start = robot.frame_placement("pelvis", robot.home())
        self.v = self.w = self.v_cmd = self.w_cmd = 0.0
        self.yaw = 0.0
        self.xy = np.zeros(2)
        self.next_change = 0.0
        self.changes = self.jumps = 0
        self.travelled = 0.0  # m, along the target's path

    def _new_command(self, t: float) -> None:
        self.v_cmd = float(self.rng.uniform(*self.speed))
        self.w_cmd = float(self.rng.uniform(*self.turn))
        if self.changes and self.rng.random() < self.p_jump:
            self.v, self.w = self.v_cmd, self.w_cmd
            self.jumps += 1
        self.changes += 1
        self.next_change = t + float(self.rng.uniform(*self.interval))

    def __call__(self, t: float) -> None:
        """Advance the drive by one tick and set the pelvis target (pose; twist [m/s, rad/s], world) for ``t`` [s]."""
        if t >= self.next_change:
            self._new_command(t)
        self.v += float(np.clip(self.v_cmd - self.v, -self.accel * DT, self.accel * DT))
        self.w += float(np.clip(self.w_cmd - self.w, -self.alpha * DT, self.alpha * DT))
        mid = self.yaw + 0.5 * self.w * DT
        self.xy += self.v * DT * np.array([math.cos(mid), math.sin(mid)])
        self.yaw += self.w * DT
        self.travelled += abs(self.v) * DT
        target = pin.SE3(self.start.rotation @ pin.utils.rpyToMatrix(0.0, 0.0, self.yaw),
                         self.start.translation + np.array([self.xy[0], self.xy[1], 0.0]))
        twist = np.array([self.v * math.cos(self.yaw), self.v * math.sin(self.yaw), 0.0, 0.0, 0.0, self.w])
        self.task.set_target(target, twist)


TARGETS = {"centauro_balance": BalanceTargets, "centauro_wheeled": WheeledTargets}


# ---------------------------------------------------------------------- one run
@dataclass
class WindowTimes:
    """Tick durations [µs]: median and p99 over the first and the last window, the worst after the warm-up."""

    window_s: float  # the length of each window [s]
    first_median: float
    first_p99: float
    last_median: float
    last_p99: float
    worst: float

    @classmethod
    def of(cls, times_s: np.ndarray, warmup: int) -> WindowTimes:
        """From every tick's duration [s]: the first window after ``warmup`` ticks, and the last one."""
        n = len(times_s)
        w = min(int(round(WINDOW_S / DT)), max(1, (n - warmup) // 2))
        f_med, f_p99, _ = percentiles_us(times_s[warmup:warmup + w])
        l_med, l_p99, _ = percentiles_us(times_s[n - w:])
        return cls(w * DT, f_med, f_p99, l_med, l_p99, percentiles_us(times_s[warmup:])[2])

    @property
    def drift_pct(self) -> float:
        """The last window's median against the first's [%]."""
        return 100.0 * (self.last_median - self.first_median) / self.first_median


class _Memory:
    """RSS readings [MB]: after the warm-up, every RSS_EVERY_S of simulated time (preallocated), at the end."""

    def __init__(self, seconds: float):
        self.samples = touched(int(seconds // RSS_EVERY_S) + 2)
        self.count = 0
        self.warm = self.end = math.nan

    def sample(self) -> None:
        if self.count < len(self.samples):
            self.samples[self.count], self.count = rss_mb(), self.count + 1

    @property
    def peak(self) -> float:
        return float(np.nanmax(np.append(self.samples, [self.warm, self.end])))


class _Contacts:
    """Running contact figures of one run: drift from the start, slip speed and distance per wheel, joint limits."""

    def __init__(self, evaluator: Evaluator, stack_name: str, q0: np.ndarray):
        self.ev = evaluator
        self.height_only = stack_name == "centauro_wheeled"
        evaluator.at(q0)
        self.p0 = evaluator.contact_points().copy()
        self.drift = 0.0  # m
        self.slip_speed = 0.0  # m/s
        self.slip_distance = np.zeros(len(self.p0))  # m, per wheel
        self.limit = -math.inf  # rad

    def add(self, q: np.ndarray, qdot: np.ndarray) -> None:
        """The configuration ``q`` a tick started from and its command ``qdot``."""
        self.ev.at(q)
        d = self.ev.contact_points() - self.p0
        self.drift = max(self.drift, float(np.abs(d[:, 2]).max() if self.height_only
                                           else np.linalg.norm(d, axis=1).max()))
        speed = self.ev.rim_speed(qdot)
        self.slip_speed = max(self.slip_speed, float(speed.max()))
        self.slip_distance += speed * DT
        self.limit = max(self.limit, self.ev.limit_violation())


@dataclass
class SoakResult:
    """One stack's soak. Memory in MB (10⁶ bytes), lengths in m, speeds in m/s, angles in rad."""

    stack: str
    seconds: float  # simulated
    seed: int
    ticks: int
    warmup: int
    wall_s: float  # the run's wall-clock time
    rss_warm_mb: float
    rss_end_mb: float
    rss_peak_mb: float
    rss_samples_mb: np.ndarray  # every RSS_EVERY_S of simulated time (NaN: not taken)
    wall: WindowTimes  # step's wall-clock time (perf_counter)
    cpu: WindowTimes  # step's thread CPU time (thread_time)
    descheduled: int  # ticks whose wall time exceeded their CPU time by more than DESCHEDULED_S
    gc_in_step: str  # the garbage collections inside step: count per generation, longest pause
    nonfinite: int
    exceptions: int
    first_error: str | None
    failures: LevelCounts
    contact_drift_m: float  # balance: |p − p0| max; wheeled: |z − z0| max
    contact_drift_kind: str  # "distance" or "height"
    slip_speed_max: float
    slip_distance_max: float  # the largest per wheel
    level1_residual_max: float  # m/s, sampled every REPORT_EVERY ticks
    limit_violation_max: float  # ≤ 0: within the limits, the smallest margin
    events: int  # target jumps (balance) or command jumps (wheeled)
    travelled_m: float  # the wheeled target's path length (balance: 0)

    @property
    def growth_mb(self) -> float:
        return self.rss_end_mb - self.rss_warm_mb

    @property
    def rss_trend_kb_per_min(self) -> float:
        """The least-squares slope of the RSS samples [kB per simulated minute] (NaN with fewer than 3)."""
        y = self.rss_samples_mb[np.isfinite(self.rss_samples_mb)]
        if len(y) < 3:
            return math.nan
        x = (np.arange(len(y)) + 1) * RSS_EVERY_S / 60.0
        return float(np.polyfit(x, y, 1)[0] * 1e3)

    @property
    def clean(self) -> bool:
        """No non-finite command, no exception, no failed level."""
        return self.nonfinite == 0 and self.exceptions == 0 and self.failures.any_failed == 0


def _every(k: int, stride: int) -> bool:
    """Whether tick ``k`` (0-based) ends a block of ``stride`` ticks."""
    return (k + 1) % stride == 0


def run(stack_name: str, seconds: float, seed: int = 0, warmup: int = 2000) -> SoakResult:
    """Soak ``stack_name`` (one of :data:`STACKS`) for ``seconds`` of simulated time [s]; see the module docstring.

    ``warmup`` [ticks] (at most half the run) ends with the first memory reading and is left
    out of the tick-time windows.
    """
    n = int(round(seconds / DT))
    warmup = min(warmup, n // 2)
    robot = wbqp.load_robot("centauro")
    stack = wbqp.load_stack(stack_name, robot)
    drive = TARGETS[stack_name](robot, stack, np.random.default_rng(seed))
    times, cpu = touched(n), touched(n)
    memory = _Memory(seconds)
    contacts = _Contacts(Evaluator(), stack_name, robot.home())
    residual = 0.0
    rss_stride, progress_stride = int(round(RSS_EVERY_S / DT)), int(round(PROGRESS_EVERY_S / DT))
    wall0 = time.perf_counter()
    with degraded_ticks() as flag, GcWatch() as gc_watch:
        loop = GuardedLoop(robot, stack, flag, gc_watch=gc_watch)
        for k in range(n):
            t = k * DT
            drive(t)
            times[k] = loop.tick(t)
            cpu[k] = loop.last_cpu
            contacts.add(loop.q_prev, loop.qdot)
            if _every(k, REPORT_EVERY) and not loop.exceptions:
                residual = max(residual, loop.ctrl.report().term(LEVEL1[stack_name]).residual)
            if k + 1 == warmup:
                memory.warm = rss_mb()
                log.info("%s: warm-up done (%d ticks), RSS %.1f MB, %.0f µs per loop iteration", stack_name, warmup,
                         memory.warm, (time.perf_counter() - wall0) / warmup * 1e6)
            if _every(k, rss_stride):
                memory.sample()
            if _every(k, progress_stride):
                log.info("%s: %.0f of %.0f s simulated, %.0f s wall", stack_name, (k + 1) * DT, seconds,
                         time.perf_counter() - wall0)
    wall = time.perf_counter() - wall0
    memory.end = rss_mb()
    contacts.add(loop.q, np.zeros(robot.nv))  # the final configuration (no command)
    return SoakResult(
        stack=stack_name, seconds=seconds, seed=seed, ticks=n, warmup=warmup, wall_s=wall,
        rss_warm_mb=memory.warm, rss_end_mb=memory.end, rss_peak_mb=memory.peak,
        rss_samples_mb=memory.samples[:memory.count].copy(),
        wall=WindowTimes.of(times, warmup), cpu=WindowTimes.of(cpu, warmup),
        descheduled=int(np.count_nonzero(times[warmup:] - cpu[warmup:] > DESCHEDULED_S)), gc_in_step=gc_watch.summary(),
        nonfinite=loop.nonfinite, exceptions=loop.exceptions, first_error=loop.first_error, failures=loop.counts,
        contact_drift_m=contacts.drift, contact_drift_kind="height" if contacts.height_only else "distance",
        slip_speed_max=contacts.slip_speed, slip_distance_max=float(contacts.slip_distance.max()),
        level1_residual_max=residual, limit_violation_max=contacts.limit, events=drive.jumps,
        travelled_m=getattr(drive, "travelled", 0.0))


# ---------------------------------------------------------------------- report
def _short(name: str) -> str:
    return name.removeprefix("centauro_")


def _timing_rows(row, label: str, of) -> list[list[str]]:
    """The tick-time rows of one clock (``of(result)`` its :class:`WindowTimes`)."""
    return [row(f"{label}: first window, median / p99 [µs]",
                lambda r: f"{of(r).first_median:.0f} / {of(r).first_p99:.0f}"),
            row(f"{label}: last window, median / p99 [µs]",
                lambda r: f"{of(r).last_median:.0f} / {of(r).last_p99:.0f}"),
            row(f"{label}: median drift [%]", lambda r: f"{of(r).drift_pct:+.1f}"),
            row(f"{label}: worst tick after warm-up [µs]", lambda r: f"{of(r).worst:.0f}")]


def report_lines(results: list[SoakResult], minutes: float, argv: str, info: dict[str, str]) -> list[str]:
    """The Markdown report of :func:`run`'s results."""
    cols = [_short(r.stack) for r in results]
    levels = sorted({k for r in results for k in r.failures.levels})

    def row(label: str, fmt) -> list[str]:
        return [label, *(fmt(r) for r in results)]

    memory = [row("RSS after warm-up [MB]", lambda r: f"{r.rss_warm_mb:.1f}"),
              row("RSS at the end [MB]", lambda r: f"{r.rss_end_mb:.1f}"),
              row("growth [MB]", lambda r: f"{r.growth_mb:+.2f}"),
              row("peak of the 10 s samples [MB]", lambda r: f"{r.rss_peak_mb:.1f}"),
              row("trend of the 10 s samples [kB / simulated min]", lambda r: f"{r.rss_trend_kb_per_min:+.1f}"),
              row("growth per tick after warm-up [bytes]",
                  lambda r: f"{r.growth_mb * 1e6 / max(1, r.ticks - r.warmup):.2f}")]
    timing = [row("window compared [s]", lambda r: f"{r.wall.window_s:.0f}"),
              *_timing_rows(row, "wall", lambda r: r.wall), *_timing_rows(row, "CPU", lambda r: r.cpu),
              row("ticks that lost the core > 0.5 ms (wall − CPU)",
                  lambda r: f"{r.descheduled} of {r.ticks - r.warmup}"),
              row("garbage collections inside step, gen 0 / 1 / 2", lambda r: r.gc_in_step)]
    health = [row("non-finite commands", lambda r: str(r.nonfinite)),
              row("exceptions", lambda r: str(r.exceptions)),
              row("ticks with a failed level", lambda r: str(r.failures.any_failed)),
              *(row(f"  level {k} failed", lambda r, k=k: str(r.failures.failed.get(k, "-"))) for k in levels),
              row("ticks with no level solved (q̇ held)", lambda r: str(r.failures.none_solved))]
    contact = [row("contact drift [mm]", lambda r: f"{r.contact_drift_m * 1e3:.3g} ({r.contact_drift_kind})"),
               row("rim slip speed, max [mm/s]", lambda r: f"{r.slip_speed_max * 1e3:.3g}"),
               row("distance slipped, worst wheel [mm]", lambda r: f"{r.slip_distance_max * 1e3:.3g}"),
               row("level-1 row residual, max of 1 Hz samples [m/s]", lambda r: f"{r.level1_residual_max:.2g}"),
               row("joint position limit: max violation [rad]", lambda r: f"{r.limit_violation_max:.3g}"),
               row("target jumps", lambda r: str(r.events)),
               row("pelvis target path [m]", lambda r: f"{r.travelled_m:.1f}" if r.travelled_m else "-"),
               row("wall time [s]", lambda r: f"{r.wall_s:.0f}")]
    header = ["", *cols]
    errors = [f"* {_short(r.stack)}: first error: {r.first_error}" for r in results if r.first_error]
    lines = [f"# soak — {info['date'][:10]}", "",
             f"`{argv}`: {minutes:g} simulated minutes per stack at dt = 1 ms (kinematic loop, q ← q_next), seed "
             f"{results[0].seed}, one BLAS thread ({info.get('BLAS / OpenMP threads', '?')}), each stack alone in "
             "turn. Times: `IKController.step(q, t, out=...)` only: wall clock (perf_counter) and the thread's CPU "
             "time (thread_time: without the time other processes had the core on this shared 2-core machine). "
             "Drift in mm, distance: a contact point from its "
             "start (balance); height: a contact point's height from the ground's (wheeled, rolling contacts). "
             "Slip: the rim point's ground-plane speed under the command. Targets: `benchmarks/soak.py` docstring.",
             "", "## Memory", "", *markdown_table(header, memory), "",
             "## Tick time", "", *markdown_table(header, timing), "",
             "## Failures", "", *markdown_table(header, health), *([""] + errors if errors else []), "",
             "## Contacts, limits, targets", "", *markdown_table(header, contact), "",
             "## Machine", "", *(f"* {k}: {v}" for k, v in info.items())]
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--minutes", type=float, default=10.0, help="simulated minutes per stack")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--warmup", type=int, default=2000, help="ticks before the first memory reading")
    parser.add_argument("--stacks", nargs="+", default=list(STACKS), choices=STACKS)
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results")
    args = parser.parse_args()
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    info = machine_info()
    with one_blas_thread() as threads:
        info.update(threads)
        results = [run(name, args.minutes * 60.0, args.seed, args.warmup) for name in args.stacks]
    argv = f"python -m benchmarks.soak --minutes {args.minutes:g}" + (f" --seed {args.seed}" if args.seed else "")
    write_report(report_lines(results, args.minutes, argv, info), args.out, "soak")


if __name__ == "__main__":
    main()
