"""The benchmark suite's output: the Markdown report, ``results.csv`` and the plots (matplotlib, Agg)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from ._report import markdown_table
from ._results import VIOLATION_TOL, LimitViolation, QualityResult, RobotResult, ScalingResult, csv_rows

VARIANTS = ("reference", "conflict")
STRICT_TOL = 1e-6  # m: the level-2 error a strict hierarchy may give up (rounding and linearisation)


# ---------------------------------------------------------------------- numbers
def _us(x: float) -> str:
    return "–" if not math.isfinite(x) else f"{x:.0f}"


def _ratio(x: float) -> str:
    return "–" if not math.isfinite(x) else f"{x:.2f}"


def _e(x: float) -> str:
    return "–" if not math.isfinite(x) else f"{x:.1e}"


def _short(notes: list[str]) -> str:
    """The head of each note (the Notes section has them in full)."""
    return "; ".join(n.split(":")[0] for n in notes)


def _paths(paths: dict[str, float]) -> str:
    return ", ".join(f"{k} {v:.0%}" for k, v in paths.items()) or "–"


# ---------------------------------------------------------------------- Markdown
def machine_lines(info: dict[str, str], command: str, elapsed_s: float | None) -> list[str]:
    rows = [[k, v] for k, v in info.items()]
    if elapsed_s is not None:
        rows.append(["wall time of the run", f"{elapsed_s:.0f} s"])
    return [f"`{command}`", "", *markdown_table(["machine / software", ""], rows, "ll"), ""]


def cost_lines(results: list[RobotResult], variant: str) -> list[str]:
    rows = [[r.library, str(r.ticks), _us(r.median_us), _us(r.p99_us), _ratio(r.ratio_placo), _ratio(r.ratio_mink),
             str(r.failed_ticks) if r.kind == "wbqp" else "–", _paths(r.paths), _short(r.notes)]
            for r in results if r.variant == variant]
    return markdown_table(["library", "ticks", "median µs", "p99 µs", "× placo", "× mink", "failed ticks", "paths",
                           "note"], rows, "lrrrrrrll")


def error_lines(results: list[RobotResult], variant: str) -> list[str]:
    rows = [[r.library, _e(r.contact_drift), _e(r.pelvis_z), _e(r.pelvis_rot), _e(r.com_xy), _e(r.arm_pos),
             _e(r.arm_rot), _e(r.posture_rms), _e(r.position_violation), _e(r.velocity_violation)]
            for r in results if r.variant == variant]
    return markdown_table(["library", "contact drift m", "L2 pelvis z m", "L2 pelvis rot rad", "L2 CoM xy m",
                           "L3 hand pos m", "L3 hand rot rad", "L4 posture rms rad", "position limit viol. rad",
                           "velocity limit viol. rad/s"], rows)


def quality_lines(quality: list[QualityResult]) -> list[str]:
    rows = [[q.library, f"{_e(q.z_max)} / {_e(q.z_final)}", f"{_e(q.rot_max)} / {_e(q.rot_final)}",
             f"{_e(q.com_max)} / {_e(q.com_final)}", f"{q.arm_final:.3f}"] for q in quality]
    return markdown_table(["library", "pelvis z m (max / final)", "pelvis rot rad (max / final)",
                           "CoM xy m (max / final)", "hands' final error m"], rows)


def violation_lines(violations: list[LimitViolation], baseline: str = "pinv") -> list[str]:
    """The joints whose limits were exceeded; says so explicitly when the ``baseline`` exceeded none."""
    clean = [] if any(v.library == baseline for v in violations) else [
        f"The {baseline} baseline exceeded no joint limit by more than {VIOLATION_TOL:g} (rad, rad/s).", ""]
    if not violations:
        return clean + [f"No library exceeded a joint limit by more than {VIOLATION_TOL:g} (rad, rad/s)."]
    violations = sorted(violations, key=lambda v: v.library != baseline)  # the baseline first
    rows = [[v.library, v.variant, v.joint, v.limit, f"{v.value:.3g} {'rad/s' if v.limit == 'velocity' else 'rad'}"]
            for v in violations]
    return clean + markdown_table(["library", "variant", "joint", "limit", "exceeded by"], rows, "llllr")


def scaling_lines(results: list[ScalingResult]) -> list[str]:
    backends = list(dict.fromkeys(r.library for r in results))
    by = {(r.point, r.library): r for r in results}
    rows = []
    for point in dict.fromkeys(r.point for r in results):
        first = by[(point, backends[0])]
        cells = [first.group, point, str(first.nv), str(first.levels)]
        for b in backends:
            r = by.get((point, b))
            cells.append("–" if r is None else f"{_us(r.median_us)} / {_us(r.p99_us)}")
        default = by.get((point, "default"))
        cells += [_ratio(default.ratio_pinv) if default else "–", _paths(default.paths) if default else "–",
                  ", ".join(f"{b} {by[(point, b)].failed_ticks}" for b in backends
                            if (point, b) in by and by[(point, b)].failed_ticks) or "0"]
        rows.append(cells)
    header = ["group", "point", "nv", "levels", *[f"{b} median / p99 µs" for b in backends], "default / pinv",
              "default paths", "failed ticks"]
    return markdown_table(header, rows, "llrr" + "r" * len(backends) + "rll")


def strict_summary(quality: list[QualityResult], strict: list[str]) -> str:
    """One sentence: which strict backends gave up at most :data:`STRICT_TOL` m of level 2."""
    measured = [q for q in quality if q.library in strict and math.isfinite(q.z_max)]
    held = [q.library for q in measured if max(q.z_max, q.com_max) <= STRICT_TOL]
    missed = [q.library for q in measured if q.library not in held]
    text = f"Strict backends within {STRICT_TOL:g} m on pelvis z and CoM xy: {', '.join(held) or 'none'}."
    return text + (f" Not within it: {', '.join(missed)}." if missed else "")


# ---------------------------------------------------------------------- files
def write_csv(path: Path, sections: dict[str, list]) -> None:
    """``results.csv``: one row per section, library, variant and metric."""
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["section", "library", "variant", "metric", "value", "unit"])
        w.writeheader()
        for section, rows in sections.items():
            for row in rows:
                w.writerows(csv_rows(section, row))


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _horizontal() -> dict:
    """Horizontal boxes: ``orientation`` from matplotlib 3.10 on (``vert`` is deprecated there), ``vert`` before."""
    import matplotlib

    major, minor = (int(x) for x in matplotlib.__version__.split(".")[:2])
    return {"orientation": "horizontal"} if (major, minor) >= (3, 10) else {"vert": False}


def plot_tick_times(path: Path, times: dict[tuple[str, str], np.ndarray], budget_us: float = 1000.0) -> None:
    """Box plots of the per-tick time [µs] per library, one panel per variant (whiskers at p1 / p99)."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(VARIANTS), figsize=(13, 6), sharey=True)
    libraries = list(dict.fromkeys(lib for lib, _ in times))
    for ax, variant in zip(axes, VARIANTS):
        data = [np.asarray(times.get((lib, variant), []), float) * 1e6 for lib in libraries]
        data = [d if len(d) else np.array([np.nan]) for d in data]
        ax.boxplot(data, whis=(1, 99), showfliers=False, **_horizontal())
        ax.set_yticks(range(1, len(libraries) + 1), libraries)
        ax.set_xscale("log")
        ax.axvline(budget_us, color="r", lw=0.8, ls="--", label="1 ms (1 kHz)")
        ax.set_xlabel("time per tick [µs]")
        ax.set_title(f"{variant} tick")
        ax.grid(True, axis="x", which="both", alpha=0.3)
    axes[0].invert_yaxis()
    axes[-1].legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_given_up(path: Path, series: dict[str, np.ndarray], dt: float, floor: float = 1e-12) -> None:
    """The level-2 error each library gives up in the conflict variant, per tick (log scale; ``floor`` for zeros)."""
    plt = _pyplot()
    labels = ("pelvis z [m]", "pelvis orientation [rad]", "CoM x, y [m]")
    fig, axes = plt.subplots(len(labels), 1, figsize=(13, 10), sharex=True)
    cmap = plt.get_cmap("tab20")
    for i, (lib, g) in enumerate(series.items()):
        t = np.arange(len(g)) * dt
        for ax, col in zip(axes, g.T):
            ax.semilogy(t, np.maximum(col, floor), color=cmap(i % 20), lw=1.0, label=lib)
    for ax, label in zip(axes, labels):
        ax.set_ylabel(label)
        ax.axhline(STRICT_TOL, color="k", lw=0.8, ls=":")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_title("conflict variant: level-2 error given up (conflict − reference run, same library)")
    axes[-1].set_xlabel("t [s]")
    handles, names = axes[0].get_legend_handles_labels()
    fig.legend(handles, names, loc="center right", fontsize=8)
    fig.tight_layout(rect=(0.0, 0.0, 0.84, 1.0))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_scaling(path: Path, results: list[ScalingResult]) -> None:
    """Median tick [µs] per backend vs the number of levels, and vs nv (the wheeled stack as a lone marker)."""
    plt = _pyplot()
    fig, (ax_l, ax_n) = plt.subplots(1, 2, figsize=(15, 5.5))
    for b in dict.fromkeys(r.library for r in results):
        mine = [r for r in results if r.library == b]
        lv = sorted((r.levels, r.median_us) for r in mine if r.group == "levels")
        dof = sorted((r.nv, r.median_us) for r in mine if r.group == "dof" and "chains" in r.point)
        cent = sorted((r.nv, r.median_us) for r in mine if r.group == "dof" and "chains" not in r.point)
        line = ax_l.plot(*zip(*lv), "o-", label=b)[0] if lv else None
        color = line.get_color() if line else None
        if dof:
            ax_n.plot(*zip(*dof), "o-", color=color, label=f"{b}: synthetic chains")
        if cent:
            ax_n.plot(*zip(*cent), "s--", color=color, label=f"{b}: CENTAURO legs stack")
        for r in mine:
            if r.group == "wheeled":
                ax_n.plot(r.nv, r.median_us, "*", ms=12, color=color, label=f"{b}: wheeled stack")
    ax_l.set_xlabel("strict levels (reference tasks, CENTAURO nv = 45)")
    ax_n.set_xlabel("nv")
    for ax in (ax_l, ax_n):
        ax.set_yscale("log")
        ax.set_ylabel("median tick [µs]")
        ax.grid(True, which="both", alpha=0.3)
    ax_l.legend(fontsize=8)
    ax_n.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
