"""URDF robots standing in MuJoCo under their IK controller (docs/simulation.md, "URDF robots").

    python -m benchmarks.urdf_standing [--seconds 2] [--robots talos solo12 panda] [--no-gravity] [--write]

Three robots of ``example-robot-data`` (a pip package; its URDFs and meshes under
``<site-packages>/cmeel.prefix/share/example-robot-data/robots``), each loaded with its SRDF's
named state as home and its free-flyer lowered or raised so that its lowest collision point is on
the floor (:func:`wbqp.sim.urdf_scene.standing_configuration`):

==========  ==========================================  =====================  ==================
robot       URDF                                        SRDF state             contacts held
==========  ==========================================  =====================  ==================
talos       talos_data/robots/talos_reduced_box.urdf    talos.srdf             the two soles
            (box soles 0.21 × 0.13 m; talos_reduced     ``half_sitting``       (6 rows each)
            has only the ankle's mesh)
solo12      solo_description/robots/solo12.urdf         solo.srdf ``standing`` the four feet (3)
panda       panda_description/urdf/panda.urdf (fixed)   panda.srdf ``default`` —
==========  ==========================================  =====================  ==================

Stack: the contacts as hard Frame tasks (position and orientation of a sole, position of a
foot; a Frame on the hand at level 1 for the arm), then the CoM (legged robots), then the
posture; an :class:`wbqp.IKController` at 1 kHz, its q_d and q̇ sent to the position servos
of :class:`wbqp.sim.ServoSimulation` every tick (gravity compensation on, the contacts' corner
points or foot points). Printed: the figures of :class:`wbqp.sim.HoldResult`; ``--write`` also
appends to ``benchmarks/results/urdf_standing_<date>.md``.
"""

from __future__ import annotations

import argparse
import datetime
import logging
import sys
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import wbqp  # noqa: E402
from wbqp.control import PointContact  # noqa: E402

log = logging.getLogger(__name__)

#: Talos's box sole (talos_reduced_box.urdf: 0.21 × 0.13 × 0.02 m at z = −0.1 in leg_*_6_link;
#: the sole frame at z = −0.107): its corners in the sole frame [m].
TALOS_SOLE = [(sx * 0.105, sy * 0.065, -0.003) for sx in (1, -1) for sy in (1, -1)]


@dataclass(frozen=True)
class Case:
    """One robot of the benchmark: its files in example-robot-data and what it holds."""

    urdf: str
    srdf: str
    state: str
    floating: bool
    feet: tuple[str, ...] = ()  # hard Frame tasks: soles (full pose) or feet (position)
    soles: bool = False  # the feet are soles (position and orientation) rather than points
    hand: str | None = None  # a fixed-base arm's held frame
    frame: str | None = None  # the frame whose drift is measured


CASES = {
    "talos": Case("talos_data/robots/talos_reduced_box.urdf", "talos_data/srdf/talos.srdf", "half_sitting", True,
                  feet=("left_sole_link", "right_sole_link"), soles=True, frame="left_sole_link"),
    "solo12": Case("solo_description/robots/solo12.urdf", "solo_description/srdf/solo.srdf", "standing", True,
                   feet=("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT"), frame="FL_FOOT"),
    "panda": Case("panda_description/urdf/panda.urdf", "panda_description/srdf/panda.srdf", "default", False,
                  hand="panda_hand", frame="panda_hand"),
}


def robots_dir() -> Path | None:
    """``example-robot-data``'s ``robots`` folder, or None when the package is not installed."""
    from wbqp import _paths

    try:
        path = _paths.resolve_package_uri("package://example-robot-data/robots")
    except wbqp.WbqpError:
        return None
    return path if path.is_dir() else None


def load(name: str) -> wbqp.RobotModel:
    """The robot of case ``name``, home at its SRDF state and standing on the floor (floating base)."""
    from wbqp.sim.urdf_scene import standing_configuration

    case = CASES[name]
    d = robots_dir()
    if d is None:
        raise wbqp.RobotNotFound(name, [], context="example-robot-data (pip install example-robot-data)")
    robot = wbqp.load_robot(d / case.urdf, floating=case.floating, srdf=d / case.srdf, home=case.state)
    if case.floating:
        robot = wbqp.load_robot(d / case.urdf, floating=True, srdf=d / case.srdf, home=standing_configuration(robot))
    return robot


def contacts(name: str, robot) -> list:
    """The gravity compensation's contact points: a sole's 4 corners, a foot's origin."""
    case = CASES[name]
    if case.soles:
        return [PointContact(f, p) for f in case.feet for p in TALOS_SOLE]
    return list(case.feet)


def stack(name: str, robot, contact_terms: bool = False) -> wbqp.Stack:
    """The standing (or holding) stack of case ``name`` (module docstring).

    ``contact_terms``: hold the feet with :class:`wbqp.constraints.SurfaceContact` (a sole and
    its corners) / :class:`~wbqp.constraints.PointContact` rather than hard Frame tasks.
    """
    from wbqp.tasks import CoM, Frame, Posture

    case = CASES[name]
    if contact_terms:
        from wbqp.constraints import PointContact as PointTerm
        from wbqp.constraints import SurfaceContact

        hard = [SurfaceContact(robot, f, points=TALOS_SOLE) if case.soles else PointTerm(robot, f) for f in case.feet]
    else:
        hard = [Frame(robot, f, orientation=case.soles, gain=10.0) for f in case.feet]
    levels: list = []
    if case.hand:
        levels.append(Frame(robot, case.hand, gain=10.0))
    if case.floating:
        levels.append(CoM(robot, gain=10.0))
    levels.append(Posture(robot, gain=1.0))
    return wbqp.Stack(levels, constraints=hard, name=f"{name}_standing")


def run(name: str, seconds: float = 2.0, gravity: bool = True, contact_terms: bool = False, **sim_options):
    """Build, simulate and measure case ``name``: (robot, sim, HoldResult). ``sim_options``: of
    :class:`wbqp.sim.ServoSimulation` (``gravity_method``, scene options such as ``servo_hz``)."""
    from wbqp.sim import ServoSimulation, hold

    robot = load(name)
    s = stack(name, robot, contact_terms)
    sim = ServoSimulation(robot, gravity_compensation=gravity, contacts=contacts(name, robot) if robot.floating else None,
                          **sim_options)
    ctrl = wbqp.IKController(robot, s, dt=sim.dt)
    return robot, sim, hold(sim, ctrl, seconds, frame=CASES[name].frame)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=2.0)
    ap.add_argument("--robots", nargs="+", default=list(CASES), choices=list(CASES))
    ap.add_argument("--no-gravity", action="store_true", help="no gravity-compensation feed-forward")
    ap.add_argument("--contact-terms", action="store_true",
                    help="hold the feet with SurfaceContact / PointContact instead of hard Frame tasks")
    ap.add_argument("--gravity-method", default="force-distribution", choices=["qr", "force-distribution"])
    ap.add_argument("--servo-hz", type=float, default=None, help="the servos' bandwidth [Hz] (default the scene's)")
    ap.add_argument("--write", action="store_true", help="append to benchmarks/results/urdf_standing_<date>.md")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    if robots_dir() is None:
        print("example-robot-data is not installed (pip install example-robot-data)")
        return 1
    opts = {"gravity_method": args.gravity_method, **({} if args.servo_hz is None else {"servo_hz": args.servo_hz})}
    lines = [f"# URDF robots standing in MuJoCo ({datetime.date.today()})", "",
             f"`python -m benchmarks.urdf_standing --seconds {args.seconds:g}"
             f"{' --no-gravity' if args.no_gravity else ''}{' --contact-terms' if args.contact_terms else ''}"
             f"{'' if args.gravity_method == 'force-distribution' else ' --gravity-method ' + args.gravity_method}"
             f"{'' if args.servo_hz is None else f' --servo-hz {args.servo_hz:g}'}`", "",
             "| robot | base height drift | base tilt | frame drift | joint error | MuJoCo warnings | wall |",
             "| --- | ---: | ---: | ---: | ---: | --- | ---: |"]
    for name in args.robots:
        robot, sim, r = run(name, args.seconds, gravity=not args.no_gravity, contact_terms=args.contact_terms, **opts)
        print(f"{name}: {robot!r}\n  {r.summary()}\n  stood: {r.stood()}")
        base = (f"{r.base_height_drift_m * 1e3:.3g} mm | {r.base_tilt_deg:.3g}°" if robot.floating else "— | —")
        lines.append(f"| {name} | {base} | "
                     f"{(r.frame_drift_m or 0.0) * 1e3:.3g} mm ({CASES[name].frame}) | {r.joint_error_rad:.2e} rad | "
                     f"{r.warnings or 'none'} | {r.wall_s:.1f} s |")
    if args.write:
        out = ROOT / "benchmarks" / "results" / f"urdf_standing_{datetime.date.today()}.md"
        if out.is_file():  # another variant of the same day: appended under its own command line
            lines = ["", *lines[2:]]
        with out.open("a") as f:
            f.write("\n".join(lines) + "\n")
        print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
