"""The wbqp benchmark suite: the reference tick on every wbqp backend and on placo, pink and mink; scaling.

    python -m benchmarks --out DIR [--ticks 2000] [--warmup 200] [--quick]
    wbqp bench --out DIR [--ticks N] [--quick]          (the same, from a source checkout)

**Robot level.** The reference tick (``tasks/bench_reference.yaml``: CENTAURO at home,
dt = 1 ms; contact points, joint position and velocity limits hard; [pelvis height on
z0 + 5 cm·sin(2π·0.5 Hz·t) + orientation, CoM x, y] / [both hands' 6-D poses held] /
[posture]) and its conflict variant (the hands' targets 0.40 m forward, out of reach), on
every installed wbqp backend and on the peers of :mod:`benchmarks.peers` (placo,
pink+daqp, mink+daqp; weighted: 100 / 10 / 0.01). Every runner has its own model; all of
them, both variants, run interleaved in one process: tick k of every runner, in a new
random order each tick, then tick k + 1. Only each library's own tick is timed (wbqp:
setting the pelvis target and ``IKController.step``; a peer: its ``step``). One evaluator
(:class:`benchmarks._ticks.ReferenceEvaluator`, wbqp's kinematics) measures every returned
configuration. The peers hold the wheel *centres* by default (``--peer-contact centre``),
the constraint wbqp's ``Contact`` rows x, y, z hold; ``rim`` holds the rim points instead.

**Quality.** In the conflict variant, the level-2 error each library gives up: its level-2
error vector minus that of its own reference run at the same tick (the tracking lag both
share cancels). And the joints whose limits a library's configurations exceeded.

**Scaling** (:mod:`benchmarks._scaling`): the default backend, the ``pinv`` baseline and the
``weighted`` single QP, interleaved, vs the number of levels (1-6), vs nv (30-120) and on
the wheeled stack.

A runner whose median tick over its first 5 exceeds ``--max-tick-ms`` is stopped (and
said so in the report). BLAS and OpenMP run on one thread (threadpoolctl), as in a 1 kHz
control loop: on a busy 2-core machine OpenBLAS's threads made some ticks 10-80× slower.

Written to ``--out``: ``report.md``, ``results.csv`` (section, library, variant, metric,
value, unit), ``tick_times.png``, ``conflict_level2.png``, ``scaling.png``; and a dated
copy of the report to ``benchmarks/results/bench_<date>.md`` (not with ``--quick``).
"""

from __future__ import annotations

import argparse
import contextlib
import inspect
import logging
import shlex
import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

import wbqp

from . import _output as output
from ._report import machine_info, write_report
from ._results import (
    LimitViolation,
    QualityResult,
    RobotResult,
    ScalingResult,
    add_pinv_ratios,
    add_ratios,
    given_up,
    limit_violations,
    quality_result,
    robot_result,
    scaling_result,
)
from ._scaling import scaling_cases
from ._ticks import (
    DT,
    Recorder,
    ReferenceEvaluator,
    WbqpTick,
    quiet_logger,
    quiet_native_stdout,
    reference_tick,
    round_robin,
)

log = logging.getLogger(__name__)

RESULTS = Path(__file__).resolve().parent / "results"
VARIANTS = output.VARIANTS
SCALING_BACKENDS = ("default", "pinv", "weighted")
NOT_STRICT = ("pinv", "weighted")  # wbqp backends that do not keep strict priorities with inequalities


@dataclass
class SuiteConfig:
    """What to run. Ticks are counts at dt = 1 ms; ``max_tick_s`` [s] is the per-tick budget of a runner."""

    out: Path
    ticks: int = 2000  # measured ticks per runner, robot level
    warmup: int = 200  # ticks run before the measured ones
    scaling: bool = True
    scaling_ticks: int = 1000
    scaling_warmup: int = 100
    backends: list[str] | None = None  # None: every installed wbqp backend
    peers: list[str] | None = None  # None: every importable peer
    peer_contact: str = "centre"
    max_tick_s: float = 0.1
    seed: int = 0
    results_dir: Path | None = RESULTS  # where the dated copy of report.md goes (None: no copy)
    progress: bool = True
    echo: bool = False  # print the report
    command: str = "python -m benchmarks"

    @classmethod
    def quick(cls, out: Path, **changes) -> SuiteConfig:
        """The smoke test: 300 ticks after 50, no scaling, no dated copy (it would replace the day's full run)."""
        return replace(cls(Path(out), ticks=300, warmup=50, scaling=False, results_dir=None), **changes)


@dataclass
class SuiteResult:
    """Every row the report shows, and the files written."""

    robot: list[RobotResult]
    quality: list[QualityResult]
    violations: list[LimitViolation]
    scaling: list[ScalingResult]
    files: list[Path] = field(default_factory=list)
    elapsed_s: float = 0.0


# ---------------------------------------------------------------------- runners
def _peer_classes() -> dict:
    from .peers import MinkTick, PinkTick, PlacoTick

    return {"placo": PlacoTick, "pink+daqp": PinkTick, "mink+daqp": MinkTick}


def _backends(cfg: SuiteConfig) -> list[str]:
    """The wbqp backends to run: ``cfg.backends`` (each must be installed), else every installed one."""
    available = wbqp.hqp.backends()
    unknown = [b for b in cfg.backends or [] if b not in available]
    if unknown:
        raise ValueError(f"wbqp backends {unknown} are not installed; installed: {', '.join(available)}")
    return list(cfg.backends or available)


def _peers(cfg: SuiteConfig) -> tuple[list[str], dict[str, str]]:
    """(the peers to run, {peer: why it is skipped: its library does not import})."""
    from .peers import available_peers

    status = available_peers()
    unknown = [n for n in cfg.peers or [] if n not in status]
    if unknown:
        raise ValueError(f"unknown peers {unknown}; the peers: {', '.join(status)}")
    wanted = cfg.peers if cfg.peers is not None else list(status)
    return [n for n in wanted if status[n] is None], {n: status[n] for n in wanted if status[n] is not None}


def _make_peer(name: str, conflict: bool, contact: str):
    """A peer on its own CENTAURO model; ``contact`` is passed when the peer's constructor takes it."""
    cls = _peer_classes()[name]
    kwargs = {"contact": contact} if "contact" in inspect.signature(cls).parameters else {}
    return cls(wbqp.load_robot("centauro"), conflict, DT, **kwargs)


def _robot_recorders(cfg: SuiteConfig, backends: list[str], peers: list[str]) -> list[Recorder]:
    recorders = []
    for variant in VARIANTS:
        conflict = variant == "conflict"
        evaluator = ReferenceEvaluator(conflict, DT)
        opts = {"evaluator": evaluator, "warmup": cfg.warmup, "max_tick_s": cfg.max_tick_s}
        recorders += [Recorder(reference_tick(b, conflict), b, variant, **opts) for b in backends]
        recorders += [Recorder(_make_peer(p, conflict, cfg.peer_contact), p, variant, **opts) for p in peers]
    return recorders


# ---------------------------------------------------------------------- the three parts
def robot_level(cfg: SuiteConfig, backends: list[str], peers: list[str], rng: np.random.Generator):
    """Run the reference tick and its conflict variant, interleaved; (results, quality, violations, recorders)."""
    recorders = _robot_recorders(cfg, backends, peers)
    round_robin(recorders, cfg.warmup + cfg.ticks, rng, progress=cfg.progress, desc="reference tick")
    results = [robot_result(r, "wbqp" if r.library in backends else "peer") for r in recorders]
    add_ratios(results)
    by = {(r.library, r.variant): r for r in recorders}
    libraries = list(dict.fromkeys(r.library for r in recorders))
    quality = [quality_result(by[(lib, "reference")], by[(lib, "conflict")]) for lib in libraries]
    violations = [v for r in recorders for v in limit_violations(r)]
    return results, quality, violations, recorders


def scaling(cfg: SuiteConfig, backends: list[str], rng: np.random.Generator) -> list[ScalingResult]:
    """Time the scaling backends at every scaling point, interleaved."""
    recorders, cases = [], []
    for case in scaling_cases():
        for b in [b for b in SCALING_BACKENDS if b in backends]:
            robot, stack, drive = case.make()
            recorders.append(Recorder(WbqpTick(b, robot, stack, b, drive), b, case.point, warmup=cfg.scaling_warmup,
                                      max_tick_s=cfg.max_tick_s))
            cases.append(case)
    round_robin(recorders, cfg.scaling_warmup + cfg.scaling_ticks, rng, progress=cfg.progress, desc="scaling")
    results = [scaling_result(r, c) for r, c in zip(recorders, cases)]
    add_pinv_ratios(results)
    return results


@contextlib.contextmanager
def _single_threaded(info: dict[str, str]):
    """BLAS and OpenMP on one thread for the duration (threadpoolctl), recorded in ``info``."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        info["BLAS / OpenMP threads"] = "not limited (pip install threadpoolctl)"
        log.warning("threadpoolctl is not installed: BLAS may use several threads (pip install threadpoolctl)")
        yield
        return
    with threadpool_limits(limits=1):
        info["BLAS / OpenMP threads"] = "1 (threadpoolctl)"
        yield


# ---------------------------------------------------------------------- report
ERRORS_TEXT = ("Evaluated from each returned configuration with wbqp's kinematics: the contact points' largest "
               "distance from home; level 2 against the moving pelvis target and the home CoM; level 3 the hands; "
               "level 4 the rms joint offset from home; limits from the model (velocity: |Δq|/dt).")
QUALITY_TEXT = ("Per tick, the library's level-2 error in the conflict run minus that in its reference run (the "
                "tracking lag they share cancels); max over the run / at the last tick.")


def _method_text(cfg: SuiteConfig) -> str:
    return (f"{cfg.ticks} measured ticks after {cfg.warmup} of warm-up, dt = 1 ms, every library and both variants "
            "interleaved tick by tick in one process (a new random order each tick). Times: the library's own tick "
            "(wbqp: the pelvis target and `IKController.step`; a peer: its `step`). Ratios: the median over placo's "
            f"and mink's on the same variant. The peers hold the wheel {cfg.peer_contact}s (`--peer-contact`). "
            "`pinv` is the report's pseudo-inverse baseline, `weighted` wbqp's single weighted QP; the peers are "
            "weighted (100 / 10 / 0.01). Levels are numbered with the contacts as level 1.")


def _report_lines(cfg: SuiteConfig, info: dict, res: SuiteResult, backends: list[str], skipped: dict[str, str],
                  elapsed_s: float) -> list[str]:
    strict = [b for b in backends if b not in NOT_STRICT]
    lines = [f"# wbqp benchmark suite, {info['date'][:10]}", "", *output.machine_lines(info, cfg.command, elapsed_s)]
    lines += ["## Robot level: the reference tick", "", _method_text(cfg), ""]
    lines += [f"- skipped peer {n}: {r}" for n, r in skipped.items()] + ([""] if skipped else [])
    for variant in VARIANTS:
        lines += [f"### {variant}: per-tick cost", "", *output.cost_lines(res.robot, variant), "",
                  f"### {variant}: worst errors over the run", "", ERRORS_TEXT, "",
                  *output.error_lines(res.robot, variant), ""]
    lines += ["## Quality", "", "### Conflict variant: the level-2 error given up for the out-of-reach hands", "",
              QUALITY_TEXT, "", *output.quality_lines(res.quality), "", output.strict_summary(res.quality, strict), "",
              "### Joint limits exceeded", "", *output.violation_lines(res.violations), ""]
    if res.scaling:
        text = (f"{cfg.scaling_ticks} measured ticks after {cfg.scaling_warmup}, the backends interleaved; the "
                "stacks and models: `benchmarks/_scaling.py`. Cells: median / p99 µs per tick.")
        lines += ["## Scaling", "", text, "", *output.scaling_lines(res.scaling), ""]
    notes = [f"- {r.library} ({r.variant}): {n}" for r in [*res.robot, *res.scaling] for n in r.notes]
    lines += ["## Notes", "", *(notes or ["- none"]), ""]
    plots = "`tick_times.png`, `conflict_level2.png`" + (", `scaling.png`" if res.scaling else "")
    lines += [f"Plots: {plots}; every number: `results.csv`."]
    return lines


def _write(cfg: SuiteConfig, res: SuiteResult, recorders: list[Recorder], lines: list[str]) -> list[Path]:
    out = cfg.out
    out.mkdir(parents=True, exist_ok=True)
    files = [out / "report.md", out / "results.csv", out / "tick_times.png", out / "conflict_level2.png"]
    files[0].write_text("\n".join(lines) + "\n")
    output.write_csv(files[1], {"robot": res.robot, "quality": res.quality, "limits": res.violations,
                                "scaling": res.scaling})
    output.plot_tick_times(files[2], {(r.library, r.variant): r.measured() for r in recorders})
    by = {(r.library, r.variant): r for r in recorders}
    libs = list(dict.fromkeys(r.library for r in recorders))
    output.plot_given_up(files[3], {lib: given_up(by[(lib, "reference")], by[(lib, "conflict")]) for lib in libs}, DT)
    if res.scaling:
        files.append(out / "scaling.png")
        output.plot_scaling(files[-1], res.scaling)
    if cfg.results_dir is not None:
        files.append(write_report(lines, cfg.results_dir, "bench", echo=cfg.echo))
    elif cfg.echo:
        print("\n".join(lines))
    return files


def run_suite(cfg: SuiteConfig) -> SuiteResult:
    """Run the suite and write its files (see the module docstring); the rows and the files written."""
    t0 = time.perf_counter()
    rng = np.random.default_rng(cfg.seed)
    backends = _backends(cfg)
    peers, skipped = _peers(cfg)
    info = machine_info()
    with _single_threaded(info), quiet_logger(), quiet_native_stdout():
        robot, quality, violations, recorders = robot_level(cfg, backends, peers, rng)
        scaled = scaling(cfg, backends, rng) if cfg.scaling else []
    res = SuiteResult(robot, quality, violations, scaled)
    lines = _report_lines(cfg, info, res, backends, skipped, time.perf_counter() - t0)
    res.files = _write(cfg, res, recorders, lines)
    res.elapsed_s = time.perf_counter() - t0
    log.info("benchmark suite: %.0f s; written %s", res.elapsed_s, ", ".join(map(str, res.files)))
    return res


# ---------------------------------------------------------------------- command line
def parser(prog: str | None = None) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0],
                                epilog="See benchmarks/suite.py for what is measured.")
    p.add_argument("--out", type=Path, required=True, help="output directory (created)")
    p.add_argument("--ticks", type=int, help="measured ticks per runner (default 2000; --quick: 300)")
    p.add_argument("--warmup", type=int, help="warm-up ticks (default 200; --quick: 50)")
    p.add_argument("--quick", action="store_true", help="a smoke test: 300 ticks, no scaling, no dated copy")
    p.add_argument("--no-scaling", action="store_true", help="skip the scaling part")
    p.add_argument("--scaling-ticks", type=int, help="measured ticks per scaling runner (default 1000)")
    p.add_argument("--backends", nargs="+", help="wbqp backends (default: every installed one)")
    p.add_argument("--peers", nargs="*", help="peers (default: every importable one: placo, pink+daqp, mink+daqp)")
    p.add_argument("--peer-contact", choices=("centre", "rim"), default="centre",
                   help="the wheel point the peers hold (centre: wbqp's constraint; default)")
    p.add_argument("--max-tick-ms", type=float, default=100.0, help="per-tick budget of a runner [ms] (default 100)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--no-dated-copy", action="store_true", help="do not copy the report to benchmarks/results/")
    p.add_argument("--no-progress", action="store_true")
    return p


def config_from_args(args: argparse.Namespace, command: str) -> SuiteConfig:
    cfg = SuiteConfig.quick(args.out) if args.quick else SuiteConfig(args.out)
    changes = {k: v for k, v in (("ticks", args.ticks), ("warmup", args.warmup), ("scaling_ticks", args.scaling_ticks),
                                 ("backends", args.backends), ("peers", args.peers)) if v is not None}
    return replace(cfg, **changes, scaling=cfg.scaling and not args.no_scaling, peer_contact=args.peer_contact,
                   max_tick_s=args.max_tick_ms / 1e3, seed=args.seed, progress=not args.no_progress,
                   results_dir=None if args.no_dated_copy else cfg.results_dir, echo=True, command=command)


def main(argv: list[str] | None = None, prog: str = "python -m benchmarks") -> int:
    """Parse ``argv``, run the suite, print the report; the exit status."""
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parser(prog).parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    if args.ticks is not None and args.ticks < 1 or args.warmup is not None and args.warmup < 0:
        parser(prog).error("--ticks must be ≥ 1 and --warmup ≥ 0")
    cfg = config_from_args(args, " ".join([prog, shlex.join(argv)]).strip())
    try:  # an unknown backend or peer is a usage error
        _backends(cfg), _peers(cfg)
    except ValueError as exc:
        parser(prog).error(str(exc))
    run_suite(cfg)
    return 0
