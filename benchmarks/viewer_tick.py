"""The live loop's tick with and without the browser viewer attached (docs/viewer.md, "Speed").

    python -m benchmarks.viewer_tick [--seconds 4] [--rounds 3] [--no-browser] [--write]

The loop of ``wbqp view`` (:class:`wbqp.viewer.LiveLoop`, real time at dt = 1 ms) on
``tasks/centauro_reach.yaml``, the CoM moving along a 3 cm circle (1 turn per 2 s) so that every
body moves on the page, in three configurations, interleaved in rounds in one process:

* ``alone``: the loop without a viewer;
* ``viewer``: a :class:`wbqp.viewer.Viewer` attached, no page open;
* ``browser``: the same, with the page open in headless chromium (software WebGL, on the same
  two cores as the loop; skipped with ``--no-browser`` or when chromium is missing).

Per configuration, over all its rounds: the tick rate [Hz of wall time], each tick's work
(``step`` plus ``Viewer.update``) median and p99 [µs], and the ticks that started more than one
dt after their instant [% of ticks]; and the ratios of the median and p99 to ``alone``'s.
``--write`` appends the table to ``benchmarks/results/viewer_tick_<date>.md``.
"""

from __future__ import annotations

import argparse
import datetime
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

RADIUS, PERIOD = 0.03, 2.0  # m, s: the CoM circle


def controller():
    import wbqp

    stack = wbqp.load_stack("centauro_reach")
    robot = stack.robot
    com0 = robot.com(robot.home())
    centre, w = com0 - [RADIUS, 0.0, 0.0], 2 * np.pi / PERIOD
    stack.task("com").set_trajectory(lambda t: (centre + RADIUS * np.array([np.cos(w * t), np.sin(w * t), 0.0]),
                                                RADIUS * w * np.array([-np.sin(w * t), np.cos(w * t), 0.0])))
    return wbqp.IKController(robot, stack)


def browser(url: str):
    """Headless chromium showing ``url`` until terminated (None if there is no chromium)."""
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        return None
    profile = tempfile.mkdtemp(prefix="wbqp-chromium-")
    return subprocess.Popen([exe, "--headless", "--no-sandbox", "--remote-debugging-port=0", f"--user-data-dir={profile}",
                             "--window-size=1200,800", url], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def run(seconds: float, rounds: int, with_browser: bool) -> dict[str, list]:
    from wbqp.viewer import LiveLoop, Viewer

    stats: dict[str, list] = {"alone": [], "viewer": [], "browser": []}
    for _ in range(rounds):
        stats["alone"].append(LiveLoop(controller()).run(seconds))
        ctrl = controller()
        with Viewer(ctrl.robot) as viewer:
            viewer.attach(ctrl)
            stats["viewer"].append(LiveLoop(ctrl, viewer=viewer).run(seconds))
        if with_browser:
            ctrl = controller()
            with Viewer(ctrl.robot) as viewer:
                viewer.attach(ctrl)
                proc = browser(viewer.url)
                if proc is None:
                    with_browser = False
                    continue
                try:
                    end = time.monotonic() + 60
                    while not viewer.server.get_clients() and time.monotonic() < end:
                        time.sleep(0.1)
                    time.sleep(3.0)  # the page has loaded the scene
                    stats["browser"].append(LiveLoop(ctrl, viewer=viewer).run(seconds))
                finally:
                    proc.terminate()
                    proc.wait(timeout=30)
    return {k: v for k, v in stats.items() if v}


def table(stats: dict[str, list]) -> str:
    ref = np.concatenate([s.work for s in stats["alone"]])
    ref_med, ref_p99 = np.percentile(ref, [50, 99])
    lines = ["| configuration | ticks | rate [Hz] | work median [µs] | work p99 [µs] | late [%] | median / alone "
             "| p99 / alone |", "|---|---|---|---|---|---|---|---|"]
    for name, runs in stats.items():
        work = np.concatenate([s.work for s in runs])
        ticks, wall = sum(s.ticks for s in runs), sum(s.wall for s in runs)
        late = sum(s.late for s in runs)
        med, p99 = np.percentile(work, [50, 99])
        lines.append(f"| {name} | {ticks} | {ticks / wall:.1f} | {med * 1e6:.0f} | {p99 * 1e6:.0f} | "
                     f"{100.0 * late / ticks:.2f} | {med / ref_med:.2f} | {p99 / ref_p99:.2f} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=4.0, help="each run's length [s]; default 4")
    ap.add_argument("--rounds", type=int, default=3, help="rounds of the three configurations; default 3")
    ap.add_argument("--no-browser", action="store_true", help="skip the configuration with a page open")
    ap.add_argument("--write", action="store_true", help="append to benchmarks/results/viewer_tick_<date>.md")
    args = ap.parse_args(argv)
    stats = run(args.seconds, args.rounds, not args.no_browser)
    text = (f"centauro_reach, dt = 1 ms, CoM circle {RADIUS * 100:g} cm / {PERIOD:g} s; {args.rounds} rounds of "
            f"{args.seconds:g} s per configuration, interleaved\n\n" + table(stats))
    print(text)
    if args.write:
        out = ROOT / "benchmarks" / "results" / f"viewer_tick_{datetime.date.today():%Y-%m-%d}.md"
        with out.open("a") as f:
            f.write(f"## {datetime.datetime.now():%Y-%m-%d %H:%M}: python -m benchmarks.viewer_tick "
                    f"{' '.join(argv if argv is not None else sys.argv[1:])}\n\n{text}\n\n")
        print(f"appended to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
