"""The wheeled scenarios' planar base-pose correction across time constants (a study, not a test).

    python benchmarks/wheeled_base_feedback.py [--taus 0.001 0.2 1.0 0] [--duration 16] [--out benchmarks/results]

Drives the 2 m circle at 0.05 rad/s (0.1 m/s) on the series-elastic MuJoCo model for
``--duration`` s with ``base_feedback`` = each time constant τ [s] (0.001 = the control
period: the IK's base reset to the measured pose every tick; 0 = no correction), and
tabulates the peak-to-peak pelvis error over each 2 s window (a growing value is a limit
cycle; a steady one with a growing mean, drift) and the final error. Written, dated, to ``--out``.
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
    command = f"python benchmarks/wheeled_base_feedback.py --taus {' '.join(map(str, args.taus))} --duration {args.duration:g}"
    lines = ["# wheeled: planar base-pose correction vs its time constant", "",
             f"`{command}`: 2 m circle at 0.05 rad/s, series-elastic MuJoCo model, spherical wheels.", "",
             "| τ (s) | pelvis error peak-to-peak per 2 s window (mm) | final error (mm) | wheel contact lost (ticks) |",
             "| ---: | --- | ---: | --- |"]
    for tau in args.taus:
        spec = {"scenario": "wheeled", "stack": "centauro_wheeled", "ramp": 0.5, "modes": ["with_centralised"],
                "segments": [{"label": "slow circle", "twist": [0.1, 0.0, 0.05], "duration": args.duration}],
                "base_feedback": tau if tau > 0 else False,
                "sim": {"gravity_method": "force-distribution", "wheel_shape": "sphere"}}
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "wheeled_base_feedback.yaml"
            path.write_text(yaml.safe_dump(spec))
            result = run_scenario(path, robot, progress=True)
        m, e = result.metrics["with_centralised"], result.series["with_centralised"]["pelvis_error"]
        ptp = [f"{np.ptp(e[i:i + 2000]) * 1e3:.2f}" for i in range(0, len(e), 2000)]
        lines.append(f"| {tau:g} | {' '.join(ptp)} | {e[-1] * 1e3:.2f} | {m['contact_lost_ticks']} |")
    write_report(lines, args.out, "wheeled_base_feedback")


if __name__ == "__main__":
    main()
