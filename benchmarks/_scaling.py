"""The scaling points of the benchmark suite: stacks with 1-6 levels, models of 30-120 DoF, the wheeled stack.

Each :class:`ScalingCase` builds, on every call of ``make``, a fresh (robot, stack, drive)
so that every backend timed on it has its own model and kinematics cache.

* **levels** (CENTAURO, nv = 45): the reference tick's tasks (pelvis z, pelvis orientation,
  CoM x, y, both hands, posture; contacts and limits hard) split into 1 to 6 strict levels
  (:data:`LEVEL_SPLITS`); the 3-level split is the reference tick itself (its hands level
  damped the same way).
* **dof**: the stack [pelvis z + orientation, CoM x, y] / [posture] (contacts, limits hard) on
  the lower body alone (:func:`lower_body_robot`: the torso and arms locked at home,
  nv = 30) and on the whole robot (nv = 45); then synthetic robots (:func:`chain_robot`):
  a free-flying base carrying 6 serial chains of revolute joints, nv = 60, 90, 120, with
  the stack [base pose (6-D, height on the sine)] / [the 6 chain tips' 6-D poses held] /
  [posture], joint position and velocity limits hard.
* **wheeled**: ``tasks/centauro_wheeled.yaml`` (rolling contacts + camber / pelvis,
  footprint, steering / posture) with the pelvis driven forward at 0.2 m/s, as in
  ``tests/test_wheeled.py``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

import wbqp
from wbqp.constraints import Contact, JointPositionLimits, JointVelocityLimits
from wbqp.tasks import CoM, Frame, Pelvis, Posture

from ._ticks import ARMS, PelvisSine

#: Task groups per level for 1..6 levels; the indices name the tasks of :func:`_reference_terms`
#: (0 pelvis z, 1 pelvis orientation, 2 CoM x, y, 3 arm1, 4 arm2, 5 posture).
LEVEL_SPLITS = {
    1: [[0, 1, 2, 3, 4, 5]],
    2: [[0, 1, 2], [3, 4, 5]],
    3: [[0, 1, 2], [3, 4], [5]],
    4: [[0, 1], [2], [3, 4], [5]],
    5: [[0, 1], [2], [3], [4], [5]],
    6: [[0], [1], [2], [3], [4], [5]],
}
CHAINS = 6  # serial chains of the synthetic robots
CHAIN_NV = (60, 90, 120)  # their nv: 6 + CHAINS·joints per chain
WHEELED_SPEED = 0.2  # m/s, forward
K_TASK, K_POSTURE, K_LIMITS = 10.0, 1.0, 20.0  # 1/s: the reference tick's gains
HANDS, HANDS_LEVEL = {3, 4}, 2  # the hands' task indices; their level in tasks/bench_reference.yaml

Built = tuple[wbqp.RobotModel, wbqp.Stack, Callable[[wbqp.Stack, float], None] | None]


@dataclass(frozen=True)
class ScalingCase:
    """One scaling point: ``group`` ("levels", "dof", "wheeled"), a label, nv, the number of levels, a builder."""

    group: str
    point: str
    nv: int
    levels: int
    make: Callable[[], Built]


def _contact_hard(robot: wbqp.RobotModel) -> list:
    """The reference tick's hard constraints: the contact points (x, y, z of each wheel), joint position and velocity limits."""
    rows = [5 * i + k for i in range(len(robot.wheels)) for k in range(3)]
    return [Contact(robot, indices=rows, gain=K_TASK), JointPositionLimits(robot, gain=K_LIMITS), JointVelocityLimits(robot)]


def _reference_terms(robot: wbqp.RobotModel) -> list:
    """The reference tick's tasks, one per group: pelvis z, pelvis orientation, CoM x, y, arm1, arm2, posture."""
    return [Pelvis(robot, name="pelvis_z", indices=[2], gain=K_TASK),
            Pelvis(robot, name="pelvis_rot", indices=[3, 4, 5], gain=K_TASK),
            CoM(robot, indices=[0, 1], gain=K_TASK),
            Frame(robot, ARMS[0], name="arm1", gain=K_TASK),
            Frame(robot, ARMS[1], name="arm2", gain=K_TASK),
            Posture(robot, gain=K_POSTURE)]


def split_stack(robot: wbqp.RobotModel, n_levels: int) -> wbqp.Stack:
    """The reference tick's tasks in ``n_levels`` strict levels (:data:`LEVEL_SPLITS`), contacts and limits hard.

    A level made of hands only is damped as the reference stack's hands level (its
    ``Stack.damping``, from ``tasks/bench_reference.yaml``); a level that mixes them with
    other tasks is exact.
    """
    terms = _reference_terms(robot)
    levels = [[terms[i] for i in group] for group in LEVEL_SPLITS[n_levels]]
    stack = wbqp.Stack(levels, _contact_hard(robot), name=f"reference_{n_levels}_levels")
    hands = wbqp.load_stack("bench_reference", robot).damping(HANDS_LEVEL)
    for k, group in enumerate(LEVEL_SPLITS[n_levels]):
        if set(group) <= HANDS:
            stack.set_damping(k + 1, *np.atleast_1d(hands))
    return stack


def legs_stack(robot: wbqp.RobotModel) -> wbqp.Stack:
    """[pelvis z + orientation, CoM x, y] / [posture], contacts and limits hard."""
    return wbqp.Stack([[Pelvis(robot, indices=[2, 3, 4, 5], gain=K_TASK), CoM(robot, indices=[0, 1], gain=K_TASK)],
                       [Posture(robot, gain=K_POSTURE)]], _contact_hard(robot), name="legs")


def lower_body_robot() -> wbqp.RobotModel:
    """CENTAURO's lower body: every joint not on a path from the pelvis to a wheel locked at home (nv = 30).

    pinocchio's ``buildReducedModel`` turns the locked joints into fixed frames and merges
    their inertias into the parents, so the mass and the CoM are the whole robot's.
    """
    full = wbqp.load_robot("centauro")
    keep = set()
    for w in full.wheels:
        j = full.joint_id(w.spin_joint)
        while j > 1:
            keep.add(j)
            j = full.model.parents[j]
    lock = [full.joint_id(n) for n in full.actuated_joint_names if full.joint_id(n) not in keep]
    home = full.home()
    model = pin.buildReducedModel(full.model, lock, home)
    q = np.concatenate([home[full.q_index(model.names[j])] for j in range(1, model.njoints)])
    return wbqp.RobotModel(model, name="centauro_lower_body", description=full.description, home=q)


def chain_robot(nv: int, chains: int = CHAINS, link: float = 0.1) -> wbqp.RobotModel:
    """A synthetic robot: a free-flying ``base`` carrying ``chains`` serial chains of revolute joints, nv in total.

    Chain c leaves the base radially (0.2 m out, at angle 2πc/chains) and has
    (nv − 6)/chains joints about y, x, z in turn, ``link`` [m] apart, each ±2.5 rad and
    5 rad/s, each link 1 kg; its tip frame is ``tip_c``. Home: the base 1 m up, every joint
    at 0.3 rad (off the straight, singular chain).
    """
    n = (nv - 6) // chains
    if n * chains + 6 != nv or n < 1:
        raise ValueError(f"nv = {nv} is not 6 + {chains}·(joints per chain)")
    model = pin.Model()
    model.name = f"chains_{chains}x{n}"
    root = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root_joint")
    model.appendBodyToJoint(root, pin.Inertia.FromBox(10.0, 0.4, 0.4, 0.2), pin.SE3.Identity())
    base = model.addBodyFrame("base", root, pin.SE3.Identity(), 0)
    axes = (pin.JointModelRY, pin.JointModelRX, pin.JointModelRZ)
    one = np.ones(1)
    for c in range(chains):
        a = 2.0 * np.pi * c / chains
        placement = pin.SE3(pin.rpy.rpyToMatrix(0.0, np.pi / 2, a), np.array([0.2 * np.cos(a), 0.2 * np.sin(a), 0.0]))
        parent, frame = root, base
        for i in range(n):
            jid = model.addJoint(parent, axes[i % 3](), placement, f"c{c}_j{i}", 100 * one, 5.0 * one, -2.5 * one, 2.5 * one)
            model.appendBodyToJoint(jid, pin.Inertia.FromCylinder(1.0, 0.03, link), pin.SE3(np.eye(3), np.array([0, 0, link / 2])))
            frame = model.addBodyFrame(f"c{c}_l{i}", jid, pin.SE3.Identity(), frame)
            parent, placement = jid, pin.SE3(np.eye(3), np.array([0.0, 0.0, link]))
        model.addFrame(pin.Frame(f"tip_{c}", parent, frame, placement, pin.FrameType.OP_FRAME))
    q = pin.neutral(model)
    q[2] = 1.0
    q[7:] = 0.3
    return wbqp.RobotModel(model, name=model.name, home=q)


def chains_stack(robot: wbqp.RobotModel, chains: int = CHAINS) -> wbqp.Stack:
    """[base pose 6-D] / [the chain tips' 6-D poses, held] / [posture], joint position and velocity limits hard."""
    tips = [Frame(robot, f"tip_{c}", name=f"tip_{c}", gain=K_TASK) for c in range(chains)]
    return wbqp.Stack([Pelvis(robot, gain=K_TASK), tips, Posture(robot, gain=K_POSTURE)],
                      [JointPositionLimits(robot, gain=K_LIMITS), JointVelocityLimits(robot)], name="chains")


def _driving_forward(robot: wbqp.RobotModel, v: float = WHEELED_SPEED) -> wbqp.Stack:
    """The wheeled stack, its pelvis target moving forward at ``v`` [m/s] (pose and twist, world)."""
    stack = wbqp.load_stack("centauro_wheeled", robot)
    M0 = robot.frame_placement("pelvis", robot.home())
    stack.task("pelvis").set_trajectory(
        lambda t: (pin.SE3(M0.rotation, M0.translation + np.array([v * t, 0.0, 0.0])), np.array([v, 0, 0, 0, 0, 0])))
    return stack


def _levels(n: int) -> Built:
    robot = wbqp.load_robot("centauro")
    return robot, split_stack(robot, n), PelvisSine(robot, "pelvis_z")


def _legs(robot: wbqp.RobotModel) -> Built:
    return robot, legs_stack(robot), PelvisSine(robot)


def _chains(nv: int) -> Built:
    robot = chain_robot(nv)
    return robot, chains_stack(robot), PelvisSine(robot, "pelvis", "base")


def _wheeled() -> Built:
    robot = wbqp.load_robot("centauro")
    return robot, _driving_forward(robot), None


def scaling_cases() -> list[ScalingCase]:
    """Every scaling point, in table order."""
    cases = [ScalingCase("levels", f"{n} level{'s' * (n > 1)}", 45, n, lambda n=n: _levels(n)) for n in LEVEL_SPLITS]
    cases += [ScalingCase("dof", "lower body (legs)", 30, 2, lambda: _legs(lower_body_robot())),
              ScalingCase("dof", "whole robot (legs stack)", 45, 2, lambda: _legs(wbqp.load_robot("centauro")))]
    cases += [ScalingCase("dof", f"{CHAINS} chains, nv {nv}", nv, 3, lambda nv=nv: _chains(nv)) for nv in CHAIN_NV]
    cases.append(ScalingCase("wheeled", f"wheeled, {WHEELED_SPEED:g} m/s forward", 45, 3, _wheeled))
    return cases
