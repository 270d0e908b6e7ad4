"""The acceptance figures of the URDF robots' shipped stacks (docs/robots.md, "Stack files for your robot").

    python -m benchmarks.urdf_robots

On the shipped ``talos_balance`` and ``solo12_balance`` (example-robot-data, the ``robots``
extra), the IK alone at 1 kHz from home:

* a 3 cm CoM circle over 2 s: the CoM error's RMS [m], the largest drift of a contact point
  (soles, feet; 3-D) [m], the largest excursion beyond a joint limit [rad];
* an out-of-reach target on level 2 (Talos: the left gripper 1 m ahead; Solo12: the base 0.3 m
  aside and 0.2 m up), 1.5 s: how far the CoM on level 1 moves [m], and the tick-to-tick RMS
  change of q̇ (per joint) over the last 0.5 s [rad/s];
* Talos's support polygon at home [m, world].

Then the three shipped scenarios (``talos_com_circle``, ``solo12_com_circle``,
``panda_reach_targets``) in both their modes, their metrics as ``wbqp run`` writes them.
Figures are physical outcomes, not timings: they are the same on any machine.
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

import wbqp  # noqa: E402
from wbqp.constraints.frame_contact import FrameContact  # noqa: E402
from wbqp.scenarios import run_scenario  # noqa: E402


def contacts(stack) -> list:
    """The stack's hard contacts on frames (PointContact, SurfaceContact)."""
    return [t for t in stack.constraints() if isinstance(t, FrameContact)]


def com_circle(stack, radius: float = 0.03, period: float = 2.0, ticks: int = 2000) -> tuple[float, float, float]:
    """The stack's ``com`` task on a circle of ``radius`` [m] and ``period`` [s] from home, ``ticks`` ticks:
    (CoM RMS error [m], worst contact drift [m], worst joint-limit excursion [rad])."""
    robot, held = stack.robot, contacts(stack)
    ctrl = wbqp.IKController(robot, stack)
    q = robot.home()
    centre = robot.com(q) - [radius, 0.0, 0.0]
    w = 2 * np.pi / period

    def circle(t):
        return (centre + radius * np.array([np.cos(w * t), np.sin(w * t), 0.0]),
                radius * w * np.array([-np.sin(w * t), np.cos(w * t), 0.0]))

    stack.task("com").set_trajectory(circle)
    anchors = {c.name: robot.frame_position(c.frame, q) for c in held}
    act = np.array([robot.q_index(n).start for n in robot.actuated_joint_names])
    lo, hi = robot.model.lowerPositionLimit[act], robot.model.upperPositionLimit[act]
    errors, drift, beyond = [], 0.0, 0.0
    for k in range(ticks):
        _, q = ctrl.step(q)
        errors.append(np.linalg.norm(robot.com(q) - circle((k + 1) * ctrl.dt)[0]))
        drift = max([drift] + [float(np.linalg.norm(robot.frame_position(c.frame, q) - anchors[c.name])) for c in held])
        beyond = max(beyond, float(np.max(lo - q[act])), float(np.max(q[act] - hi)))
    return float(np.sqrt(np.mean(np.square(errors)))), drift, beyond


def out_of_reach(stack, task: str, offset, ticks: int = 1500) -> tuple[float, float, float]:
    """The stack's Frame task ``task`` to its home pose moved by ``offset`` [m, world], ``ticks`` ticks from home:
    (how far the CoM moves [m], the last 0.5 s's RMS change of q̇ per joint [rad/s], the final distance
    to the target [m])."""
    robot = stack.robot
    ctrl = wbqp.IKController(robot, stack)
    q = robot.home()
    c0 = robot.com(q)
    frame = stack.task(task).distal_link
    target = robot.frame_placement(frame, q)
    target.translation = target.translation + np.asarray(offset, dtype=float)
    stack.task(task).set_target(target)
    moved, qdots = 0.0, []
    for _ in range(ticks):
        qdot, q = ctrl.step(q)
        qdots.append(qdot.copy())
        moved = max(moved, float(np.linalg.norm(robot.com(q) - c0)))
    change = np.diff(np.array(qdots[-500:]), axis=0)
    return moved, float(np.sqrt(np.mean(change**2))), float(np.linalg.norm(robot.frame_position(frame, q) - target.translation))


def main() -> int:
    for name in ("talos_balance", "solo12_balance"):
        rms, drift, beyond = com_circle(wbqp.load_stack(name))
        print(f"{name}: 3 cm CoM circle in 2 s: CoM RMS {rms:.2e} m, contact drift {drift:.2e} m, "
              f"beyond a joint limit {beyond:.1e} rad")
    for name, task, offset in (("talos_balance", "left_hand", [1.0, 0.0, 0.0]), ("solo12_balance", "base", [0.0, 0.3, 0.2])):
        moved, change, _ = out_of_reach(wbqp.load_stack(name), task, offset)
        print(f"{name}: {task} {offset} m away (out of reach): the CoM moves {moved:.2e} m; "
              f"RMS change of q̇ over the last 0.5 s {change:.2e} rad/s")
    talos = wbqp.load_stack("talos_balance").robot
    print("talos support polygon at home [m]:", np.round(talos.support_polygon(talos.home()), 4).tolist())
    for scenario in ("talos_com_circle", "solo12_com_circle", "panda_reach_targets"):
        result = run_scenario(scenario)
        for mode, metrics in result.metrics.items():
            if mode != "time_scale":
                print(f"{scenario} [{mode}]: {metrics}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
