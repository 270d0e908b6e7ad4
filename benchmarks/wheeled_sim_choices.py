"""The wheeled scenarios' two simulation choices, measured (a study, not a test).

    python benchmarks/wheeled_sim_choices.py [--taus 0.001 0.2 1.0 0] [--duration 16] [--out benchmarks/results]

1. The planar base-pose correction (``base_feedback``) across time constants: the 2 m
   circle at 0.05 rad/s (0.1 m/s) for ``--duration`` s with each τ [s] (0.001 = the control
   period: the IK's base reset to the measured pose every tick; 0 = no correction); the
   peak-to-peak pelvis error over each 2 s window (growing: a limit cycle; steady with a
   growing mean: drift) and the final error.
2. The wheel collision shape: 6 s of the 2 m circle at 0.55 rad/s (1.1 m/s) from
   standstill with τ = 0.2 s, the description's cylinder against a sphere of the wheel
   radius: ticks off the floor per wheel, the longest loss of contact, the pelvis error.

Both on the series-elastic MuJoCo model with the centralised controller. Written, dated,
to ``--out``.
"""

from __future__ import annotations

import argparse
import logging
import sys
import tempfile
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import wbqp  # noqa: E402
from benchmarks._report import write_report  # noqa: E402
from wbqp.scenarios import run_scenario  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--taus", type=float, nargs="*", default=[0.001, 0.2, 1.0, 0.0])
    parser.add_argument("--duration", type=float, default=16.0)
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results")
    args = parser.parse_args()
    logging.getLogger("wbqp").setLevel(logging.ERROR)
    robot = wbqp.load_robot("centauro")
    command = f"python benchmarks/wheeled_sim_choices.py --taus {' '.join(map(str, args.taus))} --duration {args.duration:g}"
    lines = ["# wheeled: the simulation choices, measured", "", f"`{command}`", "",
             "## Planar base-pose correction vs its time constant", "",
             "2 m circle at 0.05 rad/s, spherical wheels.", "",
             "| τ (s) | pelvis error peak-to-peak per 2 s window (mm) | final error (mm) | ticks off the floor, wheels 1–4 |",
             "| ---: | --- | ---: | --- |"]
    for tau in args.taus:
        m, s = _run(robot, [0.1, 0.0, 0.05], args.duration, tau if tau > 0 else False, "sphere")
        e = s["pelvis_error"]
        ptp = [f"{np.ptp(e[i:i + 2000]) * 1e3:.2f}" for i in range(0, len(e), 2000)]
        lines.append(f"| {tau:g} | {' '.join(ptp)} | {e[-1] * 1e3:.2f} | {_lost(m)} |")
    lines += ["", "## Wheel collision shape", "",
              "6 s of the 2 m circle at 0.55 rad/s from standstill (0.5 s ramp), τ = 0.2 s.", "",
              "| wheel shape | ticks off the floor, wheels 1–4 | longest loss (ms) | pelvis error max (mm) | wheel error max (mm) |",
              "| --- | --- | ---: | ---: | ---: |"]
    for shape in ("cylinder", "sphere"):
        m, _ = _run(robot, [1.1, 0.0, 0.55], 6.0, True, shape)
        lines.append(f"| {shape} | {_lost(m)} | {m['longest_contact_loss_s'] * 1e3:.0f} | "
                     f"{m['pelvis_error_max_m'] * 1e3:.2f} | {m['steps'][0]['wheel_error_max_m'] * 1e3:.2f} |")
    write_report(lines, args.out, "wheeled_sim_choices")


def _run(robot, twist, duration, base_feedback, wheel_shape):
    spec = {"scenario": "wheeled", "stack": "centauro_wheeled", "ramp": 0.5, "modes": ["with_centralised"],
            "segments": [{"label": "circle", "twist": twist, "duration": duration}], "base_feedback": base_feedback,
            "sim": {"gravity_method": "force-distribution", "wheel_shape": wheel_shape}}
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "wheeled.yaml"
        path.write_text(yaml.safe_dump(spec))
        result = run_scenario(path, robot, progress=True)
    return result.metrics["with_centralised"], result.series["with_centralised"]


def _lost(m) -> str:
    return ", ".join(str(n) for n in m["contact_lost_ticks"].values())


if __name__ == "__main__":
    main()
