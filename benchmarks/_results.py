"""The benchmark suite's results: one dataclass per table row, built from :class:`~benchmarks._ticks.Recorder` s.

Every numeric field carries its unit in its metadata (:func:`unit`); :func:`csv_rows`
turns any of these rows into the long form of ``results.csv`` (one row per library,
variant and metric).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

from ._ticks import Recorder, ReferenceEvaluator

VIOLATION_TOL = 1e-6  # rad, rad/s: a joint-limit violation below this is rounding, not reported per joint


def unit(u: str, default=math.nan):
    """A dataclass field with a unit (for the CSV), default NaN."""
    return field(default=default, metadata={"unit": u})


def _median_p99_us(times: np.ndarray) -> tuple[float, float]:
    if not len(times):
        return math.nan, math.nan
    us = np.asarray(times) * 1e6
    return float(np.median(us)), float(np.percentile(us, 99))


class _Row:
    """A result row: its metrics are its fields with a unit, then its path fractions (if any)."""

    def metrics(self) -> list[tuple[str, float, str]]:
        """(metric, value, unit) for the CSV."""
        out = [(f.name, getattr(self, f.name), f.metadata["unit"]) for f in fields(self) if "unit" in f.metadata]
        return out + [(f"path:{name}", frac, "fraction") for name, frac in getattr(self, "paths", {}).items()]


def _fractions(counts) -> dict[str, float]:
    total = sum(counts.values())
    return {str(k): v / total for k, v in sorted(counts.items(), key=lambda kv: -kv[1]) if k is not None} if total else {}


@dataclass
class RobotResult(_Row):
    """One library on one variant of the reference tick: per-tick cost, the worst errors over the run, limits.

    Errors by :class:`~benchmarks._ticks.ReferenceEvaluator`, maxima over every tick
    (warm-up included). ``paths``: the fraction of ticks per ``report.info["path"]`` (wbqp
    backends that report one); ``failed_ticks``: ticks with a level "failed"/"not solved".
    """

    library: str
    variant: str
    kind: str  # "wbqp" or "peer"
    ticks: int = unit("ticks", 0)
    median_us: float = unit("us")
    p99_us: float = unit("us")
    ratio_placo: float = unit("1")
    ratio_mink: float = unit("1")
    contact_drift: float = unit("m")
    pelvis_z: float = unit("m")
    pelvis_rot: float = unit("rad")
    com_xy: float = unit("m")
    arm_pos: float = unit("m")
    arm_rot: float = unit("rad")
    posture_rms: float = unit("rad")
    position_violation: float = unit("rad")
    velocity_violation: float = unit("rad/s")
    failed_ticks: int = unit("ticks", 0)
    paths: dict[str, float] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)


@dataclass
class QualityResult(_Row):
    """One library on the conflict variant: the level-2 error it gives up for the out-of-reach hands.

    *Given up* at tick k: the distance between the level-2 error vectors of the conflict and
    the reference runs of the same library at tick k, so the tracking lag both runs share
    cancels (pelvis z [m], pelvis rotation vector [rad], CoM x, y [m]); ``*_max`` over the
    run, ``*_final`` at the last tick. ``arm_final`` [m]: the hands' distance from their
    targets at the last tick (how far each library reached for them).
    """

    library: str
    variant: str = "conflict"
    z_max: float = unit("m")
    z_final: float = unit("m")
    rot_max: float = unit("rad")
    rot_final: float = unit("rad")
    com_max: float = unit("m")
    com_final: float = unit("m")
    arm_final: float = unit("m")


@dataclass
class LimitViolation(_Row):
    """A joint whose limit a library's configurations exceeded (by more than :data:`VIOLATION_TOL`)."""

    library: str
    variant: str
    joint: str
    limit: str  # "position" or "velocity"
    value: float = math.nan  # rad for a position, rad/s for a velocity (see ``limit``)

    def metrics(self) -> list[tuple[str, float, str]]:
        return [(f"{self.joint}:{self.limit}", self.value, "rad/s" if self.limit == "velocity" else "rad")]


@dataclass
class ScalingResult(_Row):
    """One backend at one scaling point: per-tick cost, its ratio to the pinv baseline, failures and paths."""

    group: str
    point: str
    library: str
    nv: int = unit("1", 0)
    levels: int = unit("1", 0)
    ticks: int = unit("ticks", 0)
    median_us: float = unit("us")
    p99_us: float = unit("us")
    ratio_pinv: float = unit("1")
    failed_ticks: int = unit("ticks", 0)
    paths: dict[str, float] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    @property
    def variant(self) -> str:
        return self.point


def robot_result(rec: Recorder, kind: str) -> RobotResult:
    """The table row of one reference-tick recorder (ratios are filled by :func:`add_ratios`)."""
    err = rec.errors
    worst = np.abs(err).max(axis=0) if len(err) else np.full(len(ReferenceEvaluator.COLUMNS), math.nan)
    col = {c: i for i, c in enumerate(ReferenceEvaluator.COLUMNS)}
    rot = np.linalg.norm(err[:, col["rx"]:col["rz"] + 1], axis=1).max() if len(err) else math.nan
    com = np.linalg.norm(err[:, col["cx"]:col["cy"] + 1], axis=1).max() if len(err) else math.nan
    median, p99 = _median_p99_us(rec.measured())
    return RobotResult(
        rec.library, rec.variant, kind, len(rec.measured()), median, p99,
        contact_drift=float(worst[col["contact"]]), pelvis_z=float(worst[col["dz"]]), pelvis_rot=float(rot),
        com_xy=float(com), arm_pos=float(worst[col["arm_pos"]]), arm_rot=float(worst[col["arm_rot"]]),
        posture_rms=float(worst[col["posture"]]),
        position_violation=max(float(rec.position_violation.max(initial=-math.inf)), 0.0),
        velocity_violation=max(float(rec.velocity_violation.max(initial=-math.inf)), 0.0),
        failed_ticks=rec.failed, paths=_fractions(rec.paths), notes=_notes(rec))


def _notes(rec: Recorder) -> list[str]:
    """How the run departs from the problem (the runner's ``note``) and why it stopped early (``retired``)."""
    return [n for n in (getattr(rec.runner, "note", ""), rec.retired) if n]


def add_ratios(results: list[RobotResult]) -> None:
    """Fill ``ratio_placo`` / ``ratio_mink``: each median over placo's / mink's on the same variant."""
    base = {(r.library, r.variant): r.median_us for r in results}
    for r in results:
        r.ratio_placo = r.median_us / base.get(("placo", r.variant), math.nan)
        r.ratio_mink = r.median_us / base.get(("mink+daqp", r.variant), math.nan)


def given_up(reference: Recorder, conflict: Recorder) -> np.ndarray:
    """Per tick (n, 3): |Δ pelvis z| [m], |Δ pelvis rotation vector| [rad], |Δ CoM x, y| [m] of the level-2
    errors, conflict run minus reference run of the same library (n: the ticks both ran)."""
    n = min(len(reference.rows), len(conflict.rows))
    d = conflict.errors[:n, ReferenceEvaluator.LEVEL2] - reference.errors[:n, ReferenceEvaluator.LEVEL2]
    return np.column_stack([np.abs(d[:, 0]), np.linalg.norm(d[:, 1:4], axis=1), np.linalg.norm(d[:, 4:6], axis=1)])


def quality_result(reference: Recorder, conflict: Recorder) -> QualityResult:
    """What ``conflict`` gives up on level 2 against ``reference`` (the same library), tick by tick."""
    g = given_up(reference, conflict)
    if not len(g):
        return QualityResult(conflict.library)
    (z, rot, com), (z1, rot1, com1) = g.max(axis=0), g[-1]
    arm = conflict.errors[len(g) - 1, ReferenceEvaluator.COLUMNS.index("arm_pos")]
    return QualityResult(conflict.library, z_max=float(z), z_final=float(z1), rot_max=float(rot), rot_final=float(rot1),
                         com_max=float(com), com_final=float(com1), arm_final=float(arm))


def limit_violations(rec: Recorder) -> list[LimitViolation]:
    """The joints whose position or velocity limit ``rec``'s run exceeded, worst first."""
    ev = rec.evaluator
    out = [LimitViolation(rec.library, rec.variant, j, "position", float(v))
           for j, v in zip(ev.limited_joints, rec.position_violation) if v > VIOLATION_TOL]
    out += [LimitViolation(rec.library, rec.variant, j, "velocity", float(v))
            for j, v in zip(ev.actuated_joints, rec.velocity_violation) if v > VIOLATION_TOL]
    return sorted(out, key=lambda x: (x.limit, -x.value))


def scaling_result(rec: Recorder, case) -> ScalingResult:
    """The row of one scaling recorder (``ratio_pinv`` is filled by :func:`add_pinv_ratios`)."""
    median, p99 = _median_p99_us(rec.measured())
    return ScalingResult(case.group, case.point, rec.library, case.nv, case.levels, len(rec.measured()), median, p99,
                         failed_ticks=rec.failed, paths=_fractions(rec.paths), notes=_notes(rec))


def add_pinv_ratios(results: list[ScalingResult]) -> None:
    """Fill ``ratio_pinv``: each median over the pinv baseline's at the same point."""
    base = {r.point: r.median_us for r in results if r.library == "pinv"}
    for r in results:
        r.ratio_pinv = r.median_us / base.get(r.point, math.nan)


def csv_rows(section: str, row: _Row) -> list[dict]:
    """The long-form CSV rows of one result: section, library, variant, metric, value, unit."""
    return [{"section": section, "library": row.library, "variant": row.variant, "metric": m, "value": v, "unit": u}
            for m, v, u in row.metrics()]
