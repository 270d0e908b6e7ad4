"""The ``wbqp`` command line: ``wbqp model NAME|PATH``, ``wbqp stack NAME|PATH``,
``wbqp run SCENARIO --out DIR [--view] [--video FILE]``, ``wbqp view STACK|RESULTS_DIR [--video FILE]``,
``wbqp bench --out DIR [--ticks N] [--quick]`` (the benchmark suite, from a source checkout)."""

from __future__ import annotations

import argparse
import logging
import sys

import numpy as np

from .errors import WbqpError


def _model_summary(target: str) -> str:
    from .robot import load_robot

    robot = load_robot(target)
    q = robot.home()
    lines = [
        f"robot {robot.name}  ({robot.source})",
        f"nq = {robot.nq}, nv = {robot.nv}"
        + ("  (free-flyer: nq 7, nv 6; continuous joints: nq 2, nv 1)" if robot.floating else ""),
        f"total mass = {robot.total_mass:.2f} kg",
    ]
    if robot.floating and robot.wheels:
        lines.append(f"home pelvis height = {q[2]:.5f} m  (base origin, world z; contact points on z = 0)")
    elif robot.description is None:
        lines.append("home = neutral configuration (a URDF has no home posture; base at the origin)")
    com = robot.com(q)
    lines.append(f"CoM at home = ({com[0]:.4f}, {com[1]:.4f}, {com[2]:.4f}) m  (world)")
    lines.append(f"{len(robot.actuated_joint_names)} actuated joints:")
    names = robot.actuated_joint_names
    for i in range(0, len(names), 6):
        lines.append("    " + ", ".join(names[i : i + 6]))
    if robot.wheels:
        lines.append(f"wheels: radius {robot.wheel_radius:.3f} m, width {robot.description.wheel_width:.3f} m")
        for w in robot.wheels:
            p = robot.contact_point(q, w.wheel)
            lines.append(
                f"    leg {w.leg}: {w.wheel:<8} spin {w.spin_joint} (forward sign {w.forward_sign:+d}), "
                f"steering {w.steering_joint}; contact at home ({p[0]:+.5f}, {p[1]:+.5f}, {p[2]:+.1e}) m"
            )
        poly = robot.support_polygon(q)
        area = 0.5 * abs(np.dot(poly[:, 0], np.roll(poly[:, 1], 1)) - np.dot(poly[:, 1], np.roll(poly[:, 0], 1)))
        lines.append(f"support polygon at home ({len(poly)} vertices, area {area:.4f} m^2, world x, y in m):")
        lines.append("    " + "  ".join(f"({x:+.4f}, {y:+.4f})" for x, y in poly))
    return "\n".join(lines)


def _stack_summary(target: str) -> str:
    """Load a stack file, run one tick at the robot's home configuration, print the stack and its status."""
    from .controller import IKController
    from .stackfile import load_stack, resolve_stack_path

    path = resolve_stack_path(target)
    stack = load_stack(path)
    robot = stack.tasks()[0].robot
    ctrl = IKController(robot, stack)
    ctrl.step(robot.home())
    return "\n".join([f"stack {stack.name}  ({path})", f"robot {robot.name}, dt = {ctrl.dt:g} s, backend {ctrl.backend}",
                      repr(stack), "", "after one tick at home:", str(ctrl.report())])


def _run_scenario(args) -> str:
    import json
    import os

    os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen frames on a headless machine (read when mujoco is imported)
    from .scenarios import run_scenario

    if args.view or args.video:
        _check_view_extra(video=bool(args.video))
    result = run_scenario(args.scenario, out=args.out, time_scale=args.time_scale, progress=True)
    text = (json.dumps(result.metrics, indent=2) + f"\nwritten to {args.out}/metrics.json, trajectory.npz and *.png\n"
            + result.real_time())
    if args.video:
        text += "\n" + _videos(result.trajectories, result.robot, args.video, args.fps)
    if args.view:
        print(text, flush=True)
        _replay(args.out, args.host, args.port, None)
        return ""
    return text


def _check_view_extra(video: bool = False) -> None:
    """Fail before a long run, not after it, when the viewer's packages are missing."""
    from .viewer import require

    require(*(("imageio_ffmpeg", "imageio") if video else ("viser",)))


def _videos(trajectories: dict, robot, target: str, fps: float) -> str:
    """One video per mode: ``target`` itself for one mode, else ``<stem>_<mode><suffix>``."""
    from pathlib import Path

    from .viewer.video import write_video

    target, lines = Path(target), []
    for mode, tr in trajectories.items():
        path = target if len(trajectories) == 1 else target.with_name(f"{target.stem}_{mode}{target.suffix}")
        write_video(tr, robot, path, fps=fps)
        lines.append(f"video of {mode}: {path} ({tr.duration:.1f} s at {fps:g} fps)")
    return "\n".join(lines)


def _replay(results: str, host: str, port: int | None, duration: float | None) -> None:
    from .viewer.replay import Replay

    replay = Replay(results, host=host, port=port)
    print(f"replay of {replay.file.path} ({', '.join(replay.file.modes)}) at {replay.url}  (Ctrl-C to stop)", flush=True)
    try:
        replay.run(duration)
    finally:
        replay.close()


def _view(args) -> str:
    """``wbqp view``: a results folder (or trajectory.npz) is replayed or rendered; anything else is a stack, run live."""
    import os
    from pathlib import Path

    os.environ.setdefault("MUJOCO_GL", "egl")
    target = Path(args.target)
    recorded = target.is_dir() or target.suffix == ".npz"
    if args.video:
        if not recorded:
            raise WbqpError(f"--video renders a recorded run: give a results folder of `wbqp run FILE --out DIR` "
                            f"(it holds trajectory.npz), not {args.target!r}")
        _check_view_extra(video=True)
        from .scenarios.trajectory import load_trajectory
        from .viewer.replay import trajectory_robot

        file = load_trajectory(target)
        trajectories = file.trajectories if args.mode is None else {args.mode: file.mode(args.mode)}
        return _videos(trajectories, trajectory_robot(file), args.video, args.fps)
    _check_view_extra()
    if recorded:
        _replay(args.target, args.host, args.port, args.duration)
        return ""
    from .viewer.live import serve

    def ready(viewer) -> None:
        print(f"live view of {args.target} at {viewer.url}  (Ctrl-C to stop)", flush=True)

    _, stats = serve(args.target, host=args.host, port=args.port, duration=args.duration, ready=ready)
    return f"live loop: {stats.summary()}"


def _bench(argv: list[str]) -> int:
    """``wbqp bench ...``: :func:`benchmarks.suite.main`, which lives in a source checkout, not in the package."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    if not (root / "benchmarks" / "suite.py").is_file():
        raise WbqpError("wbqp bench runs the benchmark suite in benchmarks/, which is not installed with the package: "
                        "run it from a source checkout (git clone the project, pip install -e . there, then "
                        "`wbqp bench --out DIR` or `python -m benchmarks --out DIR` in it)")
    if str(root) not in sys.path:
        sys.path.insert(0, str(root))
    from benchmarks.suite import main as bench_main

    return bench_main(argv, prog="wbqp bench")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="wbqp", description=__doc__)
    parser.add_argument("-v", "--verbose", action="store_true", help="log at INFO level")
    sub = parser.add_subparsers(dest="command", required=True)
    p_model = sub.add_parser("model", help="print a summary of a robot model")
    p_model.add_argument("robot", help="robot name (robots/<name>), robot.yaml path or URDF path")
    p_stack = sub.add_parser("stack", help="check a stack file: load it, run one tick at home, print its status")
    p_stack.add_argument("stack", help="stack-file name (tasks/<name>.yaml) or path")
    p_run = sub.add_parser("run", help="run a scenario on the series-elastic MuJoCo model; write metrics.json and plots")
    p_run.add_argument("scenario", help="scenario-file name (tasks/<name>.yaml) or path")
    p_run.add_argument("--out", required=True, help="output directory (created)")
    p_run.add_argument("--time-scale", type=float, default=1.0,
                       help="scale every hold and duration (e.g. 0.25 for a quick look); default 1")
    p_run.add_argument("--view", action="store_true", help="then replay the run in the browser (wbqp[view])")
    p_run.add_argument("--video", metavar="FILE", help="also write a video (.mp4 or .gif; one per mode: FILE_<mode>)")
    p_view = sub.add_parser("view", help="the browser viewer: a stack live, or a results folder replayed (wbqp[view])")
    p_view.add_argument("target", help="a stack-file name or path (live), or a results folder / trajectory.npz (replay)")
    p_view.add_argument("--video", metavar="FILE", help="render a results folder to a video (.mp4 or .gif) instead")
    p_view.add_argument("--mode", help="with --video: only this mode of the run")
    p_view.add_argument("--duration", type=float, help="stop after this many seconds (default: Ctrl-C)")
    for p in (p_run, p_view):
        p.add_argument("--host", default="127.0.0.1", help="the address the page is served on; default 127.0.0.1")
        p.add_argument("--port", type=int, help="the page's port; default: a free one")
        p.add_argument("--fps", type=float, default=30.0, help="video frames per second; default 30")
    # the suite parses its own options (benchmarks/suite.py): `wbqp bench --help` lists them
    sub.add_parser("bench", add_help=False, help="the benchmark suite (from a source checkout): "
                   "wbqp bench --out DIR [--ticks N] [--quick]; --help for its options")
    args, rest = parser.parse_known_args(argv)
    if rest and args.command != "bench":
        parser.error(f"unrecognized arguments: {' '.join(rest)}")
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    try:
        if args.command == "model":
            print(_model_summary(args.robot))
        elif args.command == "stack":
            print(_stack_summary(args.stack))
        elif args.command in ("run", "view"):
            text = _run_scenario(args) if args.command == "run" else _view(args)
            if text:
                print(text)
        elif args.command == "bench":
            return _bench(rest)
    except WbqpError as exc:
        print(f"wbqp: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
