"""PNG plots of a scenario result, after the report's figures (matplotlib, Agg backend)."""

from __future__ import annotations

from pathlib import Path


def write(result, out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    modes = list(result.series)
    if result.scenario.kind == "pelvis_height":
        fig, axes = plt.subplots(2, len(modes), figsize=(6 * len(modes), 6), squeeze=False, sharex="col")
        for c, mode in enumerate(modes):
            s = result.series[mode]
            axes[0, c].plot(s["t"], s["z_ref"], "k--", label="step reference")
            axes[0, c].plot(s["t"], s["z_des"], "k:", label="desired (IK q_d)")
            axes[0, c].plot(s["t"], s["z"], label="executed")
            axes[0, c].set(title=f"pelvis height [{mode}] (report Fig. 5)", ylabel="m")
            axes[0, c].legend()
            axes[1, c].plot(s["t"], s["z"] - s["z_des"])
            axes[1, c].set(xlabel="s", ylabel="executed − desired [m]")
        paths.append(_save(fig, out / "pelvis_height.png"))
        fig, axes = plt.subplots(1, len(modes), figsize=(6 * len(modes), 3.5), squeeze=False)
        for c, mode in enumerate(modes):
            s = result.series[mode]
            axes[0, c].plot(s["t"], s["knee_motor"], "r", label="motor side θ − θ_d")
            axes[0, c].plot(s["t"], s["knee_link"], "g--", label="link side q − q_d")
            axes[0, c].set(title=f"front-left knee pitch [{mode}] (report Fig. 6)", xlabel="s", ylabel="rad")
            axes[0, c].legend()
        paths.append(_save(fig, out / "knee_errors.png"))
    else:
        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
        for mode in modes:
            s = result.series[mode]
            axes[0].plot(s["com_ref_x"], s["com_ref_y"], "k--", label="reference" if mode == modes[0] else None)
            axes[0].plot(s["com_x"], s["com_y"], label=f"executed [{mode}]")
            axes[1].plot(s["t"], s["com_error"], label=mode)
        axes[0].set(title="CoM, ground projection (report Fig. 7)", xlabel="x [m]", ylabel="y [m]", aspect="equal")
        axes[1].set(title="CoM tracking error (report Fig. 8)", xlabel="s", ylabel="m")
        axes[0].legend()
        axes[1].legend()
        paths.append(_save(fig, out / "com_circle.png"))
    return paths


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path
