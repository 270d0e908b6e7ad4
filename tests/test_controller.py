"""IKController on CENTAURO: the issue-4 acceptance runs (kinematic integration at 1 kHz)."""

from __future__ import annotations

import logging

import numpy as np
import pinocchio as pin
import pytest

import wbqp
from wbqp.constraints import Contact, JointPositionLimits, JointVelocityLimits
from wbqp.tasks import CoM, Frame, Pelvis, Posture

log = logging.getLogger(__name__)


def _limit_violation(robot, q) -> float:
    """max over bounded joints of the distance outside [q_min, q_max] [rad] (0 inside)."""
    lim = JointPositionLimits(robot)
    qj = q[lim._q]
    return float(max(0.0, np.max(lim.q_min - qj), np.max(qj - lim.q_max)))


def test_com_circle_with_the_balance_stack(robot):
    """§2.6.2: the CoM on a 12 cm-radius circle at constant height for 10 s, contacts held."""
    stack = wbqp.load_stack("centauro_balance", robot)
    ctrl = wbqp.IKController(robot, stack)
    assert ctrl.dt == 0.001
    q = robot.home()
    com0 = robot.com(q)
    p0 = robot.contact_points(q)
    radius, period = 0.12, 10.0
    w = 2 * np.pi / period
    centre = com0 - [radius, 0.0, 0.0]

    def circle(t):
        return (centre + radius * np.array([np.cos(w * t), np.sin(w * t), 0.0]),
                radius * w * np.array([-np.sin(w * t), np.cos(w * t), 0.0]))

    stack.task("com").set_trajectory(circle)
    errors, contact_move, viol, span = [], 0.0, 0.0, 0.0
    n = round(period / ctrl.dt)
    for k in range(n):
        _, q = ctrl.step(q)
        errors.append(np.linalg.norm(robot.com(q) - circle((k + 1) * ctrl.dt)[0]))
        span = max(span, float(np.linalg.norm(robot.com(q) - com0)))
        contact_move = max(contact_move, float(np.abs(robot.contact_points(q) - p0).max()))
        viol = max(viol, _limit_violation(robot, q))
    rms = float(np.sqrt(np.mean(np.square(errors))))
    log.info("CoM circle: rms %.3g m, max %.3g m, contacts moved %.3g m, limit violation %.3g rad",
             rms, max(errors), contact_move, viol)
    assert rms < 1e-3, rms
    assert contact_move < 1e-3, contact_move
    assert viol <= 1e-9, viol
    # the circle was travelled: the CoM reached the far side (2R away) and came back
    assert span > 2 * radius - 1e-3 and np.linalg.norm(robot.com(q) - com0) < 1e-3


def test_pelvis_height_steps_down_to_40_cm_and_back(robot):
    """§2.6.1: pelvis height steps home → 0.40 m → home, reached, limits respected, contacts held."""
    stack = wbqp.load_stack("centauro_pelvis", robot)
    ctrl = wbqp.IKController(robot, stack)
    q = robot.home()
    p0 = robot.contact_points(q)
    home_z = robot.frame_position("pelvis", q)[2]
    pelvis = stack.task("pelvis")
    viol, contact_move = 0.0, 0.0
    for z in (0.55, 0.40, home_z):
        target = robot.frame_placement("pelvis", robot.home())
        target.translation[2] = z
        pelvis.set_target(target)
        for _ in range(2500):
            _, q = ctrl.step(q)
            viol = max(viol, _limit_violation(robot, q))
            contact_move = max(contact_move, float(np.abs(robot.contact_points(q) - p0).max()))
        log.info("pelvis step to %.5f m: reached %.6f m", z, robot.frame_position("pelvis", q)[2])
        assert abs(robot.frame_position("pelvis", q)[2] - z) < 1e-3, (z, robot.frame_position("pelvis", q))
    log.info("pelvis steps: contacts moved %.3g m, limit violation %.3g rad", contact_move, viol)
    assert viol <= 1e-9 and contact_move < 1e-3, (viol, contact_move)


def _low_stack(robot, limits_in_level_1: bool):
    contacts = Contact(robot)
    limits = JointPositionLimits(robot)
    pelvis = Pelvis(robot, indices=[2, 3, 4, 5], gain=10.0)
    target = robot.frame_placement("pelvis", robot.home())
    target.translation[2] = 0.40
    pelvis.set_target(target)
    if limits_in_level_1:
        return wbqp.Stack([[contacts, limits], pelvis, Posture(robot, gain=2.0)], [JointVelocityLimits(robot)])
    return wbqp.Stack([contacts, pelvis, Posture(robot, gain=2.0)], [limits, JointVelocityLimits(robot)])


def _run(robot, stack, backend, ticks=2500):
    ctrl = wbqp.IKController(robot, stack, backend=backend)
    q = robot.home()
    p0 = robot.contact_points(q)
    viol = contact = 0.0
    for _ in range(ticks):
        _, q = ctrl.step(q)
        viol = max(viol, _limit_violation(robot, q))
        contact = max(contact, float(np.abs(robot.contact_points(q) - p0).max()))
    return viol, contact


def test_pinv_violates_a_joint_limit_that_the_cascade_holds(robot):
    """Lowering the pelvis straight down to 0.40 m drives the hip pitches into their limits.

    With the limits in level 1 beside the contacts, the cascade holds them; the report's
    pseudo-inverse formulation cannot express inequalities and drives the joints past them.
    """
    viol_default, contact_default = _run(robot, _low_stack(robot, True), "default")
    viol_pinv, contact_pinv = _run(robot, _low_stack(robot, True), "pinv")
    log.info("limits in level 1: default violation %.3g rad, contacts %.3g m; pinv violation %.3g rad, contacts %.3g m",
             viol_default, contact_default, viol_pinv, contact_pinv)
    assert viol_default <= 1e-9 and contact_default < 1e-3
    assert viol_pinv > 0.05, viol_pinv  # rad past a limit


def test_pinv_clips_hard_limits_and_breaks_the_contacts_instead(robot):
    """As hard constraints, pinv clips q̇ to the limits: the limits hold, the contacts (level 1) slip."""
    viol_pinv, contact_pinv = _run(robot, _low_stack(robot, False), "pinv")
    viol_default, contact_default = _run(robot, _low_stack(robot, False), "default")
    log.info("limits hard: default violation %.3g rad, contacts %.3g m; pinv violation %.3g rad, contacts %.3g m",
             viol_default, contact_default, viol_pinv, contact_pinv)
    assert viol_pinv <= 1e-9 and contact_pinv > 1e-3, (viol_pinv, contact_pinv)
    assert viol_default <= 1e-9 and contact_default < 1e-3, (viol_default, contact_default)


def _residuals(stack, x):
    out = {}
    for t in stack.tasks():
        r = []
        if t.A is not None:
            r.append(t.A @ x - t.b)
        if t.C is not None:
            Cx = t.C @ x
            r.append(np.maximum(t.lower - Cx, 0) + np.maximum(Cx - t.upper, 0))
        out[t.name] = np.concatenate(r)
    return out


def _priority_stack(robot, with_low: bool):
    com = CoM(robot, gain=20.0)
    com.set_target(robot.com(robot.home()) + [0.3, 0.2, -0.1])  # far: saturated by the velocity limits
    pelvis = Pelvis(robot, indices=[3, 4, 5], gain=20.0)
    pelvis.set_target(pin.utils.rpyToMatrix(0.1, -0.1, 0.2))
    levels = [Contact(robot), [com, pelvis]]
    if with_low:
        hand = Frame(robot, "arm1_7", orientation=False, gain=20.0)
        hand.set_target([3.0, 3.0, 3.0])  # unreachable
        levels.append(hand)
    levels.append(Posture(robot))
    return wbqp.Stack(levels, [JointPositionLimits(robot), JointVelocityLimits(robot)])


@pytest.mark.parametrize("backend", ["default", "nullspace"])
def test_strict_priority_with_an_unreachable_low_level_target(robot, backend):
    q = robot.home()
    res = {}
    for with_low in (False, True):
        stack = _priority_stack(robot, with_low)
        ctrl = wbqp.IKController(robot, stack, backend=backend)
        qdot, _ = ctrl.step(q)
        res[with_low] = _residuals(stack, qdot)
    assert np.abs(res[True]["com"]).max() > 1e-3  # level 2 is saturated: its optimum is not trivial
    diff = {n: float(np.abs(res[True][n] - res[False][n]).max()) for n in ("contacts", "com", "pelvis")}
    log.info("strict priority (%s): residual change per higher term %s", backend, diff)
    for name, d in diff.items():
        assert d <= 1e-8, name


def test_the_weighted_backend_trades_priority_away(robot):
    """The same check fails for a weighted (non-strict) solver: the test above can fail."""
    q = robot.home()
    res = {}
    for with_low in (False, True):
        stack = _priority_stack(robot, with_low)
        qdot, _ = wbqp.IKController(robot, stack, backend="weighted").step(q)
        res[with_low] = _residuals(stack, qdot)
    assert max(np.abs(res[True][n] - res[False][n]).max() for n in ("com", "pelvis")) > 1e-6


def test_infeasible_hard_constraints_hold_the_posture(robot, caplog):
    # hard rows that contradict each other: the pelvis driven down at 1 m/s with the wheels
    # held and every joint limited to a thousandth of its speed
    pelvis = Pelvis(robot)
    stack = wbqp.Stack([Posture(robot)], [Contact(robot), pelvis, JointVelocityLimits(robot, scale=1e-3)])
    q = robot.home()
    pelvis.set_target(robot.frame_placement("pelvis", q), np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0]))
    ctrl = wbqp.IKController(robot, stack)
    with caplog.at_level(logging.WARNING, logger="wbqp.controller"):
        qdot, q_next = ctrl.step(q)
    assert np.all(qdot == 0) and np.array_equal(q_next, q)
    assert "holding the configuration" in caplog.text
    assert set(ctrl.report().status.values()) == {"failed"}
    with pytest.raises(wbqp.hqp.InfeasibleHardConstraints):
        wbqp.IKController(robot, stack, on_failure="raise").step(q)


def _outside(robot, lim, q) -> np.ndarray:
    """Each bounded joint's distance outside its range [rad] (0 inside)."""
    qj = q[lim._q]
    return np.maximum(0.0, np.maximum(lim.q_min - qj, qj - lim.q_max))


def test_joints_outside_their_limits_come_back_at_the_velocity_limits(robot):
    # 200 random configurations of the balance stack, one in four with joints pushed up to
    # 1.5 rad outside their range (a fault, a push): no tick fails, every command is finite,
    # the joints move back at their velocity limits and are inside within the time those allow
    stack = wbqp.load_stack("centauro_balance", robot)
    lim, vel = stack.task("joint_limits"), stack.task("velocity_limits")
    speed = lim.speed_range()[1]
    assert np.allclose(speed, vel.v_max[[vel.joints.index(j) for j in lim.joints]])
    rng = np.random.default_rng(13)
    ctrl = wbqp.IKController(robot, stack, on_failure="raise")
    qdot, q_next = np.zeros(robot.nv), np.zeros(robot.nq)
    pushed = 0
    for case in range(200):
        q = robot.random_configuration(rng, spread=0.3)
        if case % 4 == 0:
            pushed += 1
            for k in rng.choice(len(lim.joints), size=3, replace=False):
                side = lim.q_max[k] if rng.random() < 0.5 else lim.q_min[k]
                q[lim._q[k]] = side + np.sign(side - q[lim._q[k]]) * rng.uniform(0.05, 1.5)
        excess = _outside(robot, lim, q)
        budget = int(np.ceil(np.max(excess / speed) / ctrl.dt))  # the ticks the velocity limits allow
        stack.task("com").set_target(robot.com(q))
        for tick in range(budget + 1 if excess.any() else 3):  # (+1: within the solver's tolerance)
            ctrl.step(q, out=(qdot, q_next))  # raises on a failed level or infeasible hard rows
            assert np.isfinite(qdot).all()
            v = qdot[lim._v]
            assert np.all(np.abs(v) <= speed * (1 + 1e-6))  # the solver holds hard rows to ~1e-8 relative
            out = _outside(robot, lim, q)
            # towards the range, within the solver's hard_tol (1e-9 relative to the bound): a
            # round-off of −2.5e-12 rad/s is left on one joint of case 184 by the cold path
            away = v[out > 0] * np.sign(q[lim._q] - lim.q_max)[out > 0]
            assert np.all(away <= 1e-9 * (1.0 + speed[out > 0]))
            q = q_next.copy()
        assert _outside(robot, lim, q).max() <= 1e-9, f"case {case}: still outside by {_outside(robot, lim, q).max()} rad"
    assert pushed == 50


def test_a_gain_too_high_for_dt_is_refused(robot):
    stack = wbqp.Stack([CoM(robot, gain=2000.0)])
    with pytest.raises(wbqp.InvalidInput, match=r"gain·dt = 2 > 1"):
        wbqp.IKController(robot, stack, dt=0.001).step(robot.home())
    wbqp.IKController(robot, stack, dt=0.0004).step(robot.home())


def test_report_has_errors_with_units_costs_and_timings(robot):
    stack = wbqp.load_stack("centauro_balance", robot)
    ctrl = wbqp.IKController(robot, stack)
    with pytest.raises(wbqp.InvalidInput, match="no tick yet"):
        ctrl.report()
    stack.task("com").set_target(robot.com(robot.home()) + [0.01, 0.0, 0.0])
    ctrl.step(robot.home())
    rep = ctrl.report()
    assert rep.term("com").errors == [("", pytest.approx(0.01), "m")]
    assert rep.term("contacts").level == 1 and rep.term("joint_limits").level is None
    assert set(rep.level_costs) == {1, 2, 3} and rep.timings["total"] > 0
    text = str(rep)
    assert "com" in text and "level costs" in text and " m" in text


def test_online_changes_between_ticks(robot):
    stack = wbqp.load_stack("centauro_balance", robot)
    ctrl = wbqp.IKController(robot, stack)
    q = robot.home()
    _, q = ctrl.step(q)
    contacts = stack.task("contacts")
    contacts.remove_wheel("wheel_2")
    _, q = ctrl.step(q)
    assert contacts.A.shape[0] == 15
    contacts.add_wheel(2)
    stack.task("pelvis").set_indices([2, 3, 4, 5])
    stack.task("com").gain = 5.0
    stack.set_weight("com", 0.5)
    stack.add(Frame(robot, "arm1_7", name="hand", orientation=False), level=3)
    qdot, q = ctrl.step(q)
    assert contacts.A.shape[0] == 20 and stack.task("pelvis").A.shape[0] == 4
    assert np.isfinite(qdot).all() and "hand" in str(ctrl.report())
    stack.task("hand").active = False
    ctrl.step(q)
    assert "hand" not in [r.name for r in ctrl.report().terms]


def test_native_controllers_on_the_same_inputs_agree_bitwise(robot):
    """With the hip pitches driven into their limits the native backend runs its active set: two
    controllers built alike and fed the same q give bitwise the same q̇, and every tick solves."""
    a = wbqp.IKController(robot, _low_stack(robot, False), backend="native")
    b = wbqp.IKController(robot, _low_stack(robot, False), backend="native")
    q = robot.home()
    paths = set()
    for _ in range(300):
        qa, q_next = a.step(q)
        qb, _ = b.step(q)
        assert np.array_equal(qa, qb)
        assert not any(s in ("failed", "not solved") for s in a.report().status.values())
        paths.add(a.report().info["path"])
        q = q_next
    assert "active-set" in paths


def test_contacts_as_hard_constraints(robot):
    pelvis = Pelvis(robot, indices=[2, 3, 4, 5], gain=10.0)
    target = robot.frame_placement("pelvis", robot.home())
    target.translation[2] = 0.6
    pelvis.set_target(target)
    contacts = Contact(robot)
    stack = wbqp.Stack([pelvis, Posture(robot)], [contacts, JointPositionLimits(robot)])
    assert repr(stack) == "pelvis / posture << contacts + joint_limits"
    ctrl = wbqp.IKController(robot, stack)
    q = robot.home()
    p0 = robot.contact_points(q)
    for _ in range(300):
        qdot, q = ctrl.step(q)
        assert np.abs(contacts.A @ qdot - contacts.b).max() < 1e-9
    assert np.abs(robot.contact_points(q) - p0).max() < 1e-4
    assert robot.frame_position("pelvis", q)[2] < 0.65


def test_a_bad_configuration_is_refused_and_changes_nothing(robot):
    ctrl = wbqp.IKController(robot, wbqp.Stack([Posture(robot)]))
    ctrl.step(robot.home())
    q = robot.home()
    q[10] = np.nan
    with pytest.raises(wbqp.InvalidInput):
        ctrl.step(q)
    with pytest.raises(wbqp.InvalidInput):
        ctrl.step(q[:-1])
    assert ctrl.t == 0.0
    ctrl.step(robot.home())
    assert ctrl.t == pytest.approx(0.001)


def test_hard_constraints_only(robot):
    stack = wbqp.Stack([], [JointVelocityLimits(robot)])
    qdot, _ = wbqp.IKController(robot, stack).step(robot.home())
    assert np.all(qdot == 0)


def _level_one_track(robot, name, ticks):
    """The level-1 values (pelvis z [m], pelvis rotation log [rad], CoM xy [m]) over the bench tick of ``name``."""
    stack = wbqp.load_stack(name, robot)
    ctrl = wbqp.IKController(robot, stack)
    q = robot.home()
    T0 = robot.frame_placement("pelvis", q)
    out, speed = [], 0.0
    for k in range(ticks):
        T = T0.copy()
        T.translation[2] += 0.05 * np.sin(np.pi * k * ctrl.dt)
        stack.task("pelvis").set_target(T)
        qdot, q = ctrl.step(q)
        speed = max(speed, float(np.abs(qdot[6:]).max()))
        robot.update(q)
        P = robot.frame_placement("pelvis")
        out.append(np.concatenate([[P.translation[2]], pin.log3(P.rotation), robot.com()[:2]]))
    return np.array(out), speed


def test_out_of_reach_hands_give_up_nothing_of_level_one(robot):
    """The bench conflict: hands 0.40 m out of reach on (damped) level 2 leave level 1 where it is without them."""
    ref, _ = _level_one_track(robot, "bench_reference", 400)
    conflict, speed = _level_one_track(robot, "bench_reference_conflict", 400)
    assert np.abs(conflict - ref).max() <= 1e-6
    assert speed < 3.0  # rad/s: no joint driven to its velocity limit (the undamped hands reach 20 rad/s, alternating)


def test_a_report_without_residuals_has_the_same_errors_and_costs(robot):
    stack = wbqp.load_stack("centauro_balance", robot)
    ctrl = wbqp.IKController(robot, stack)
    _, q = ctrl.step(robot.home())
    stack.task("com").set_target(robot.com(q) + [0.02, 0.0, 0.0])
    ctrl.step(q)
    light = ctrl.report(residuals=False)
    assert all(np.isnan(t.residual) for t in light.terms)
    full = ctrl.report()
    assert [t.errors for t in light.terms] == [t.errors for t in full.terms] and light.level_costs == full.level_costs
    assert all(np.isfinite(t.residual) for t in full.terms)
    assert ctrl.report(residuals=False) is full  # the full report, once made, serves both
    ctrl.step(q)
    assert ctrl.report(residuals=False) is not full  # a new tick, a new report


def _balance(robot, backend=None, **options):
    stack = wbqp.Stack([[CoM(robot)], [Posture(robot)]], [JointPositionLimits(robot)])
    return wbqp.IKController(robot, stack, backend=backend, **options)


@pytest.mark.parametrize("backend", ["default", "nullspace"])
@pytest.mark.parametrize("q, out, fragment", [
    (None, None, "q must be 50 real numbers (pinocchio order), got an array of object"),
    ("q", None, "q must be 50 real numbers (pinocchio order), got str"),
    (lambda r: r.home() + 1e-3j, None, "q must be 50 real numbers (pinocchio order), got an array of complex128"),
    (lambda r: r.home(), 5, "out must be a tuple (qdot, q_next) of writeable float64 arrays of shapes (45,) and (50,)"),
    (lambda r: r.home(), (None, None), "out must be a tuple (qdot, q_next)"),
    (lambda r: r.home(), lambda r: (np.zeros(r.nv), np.zeros(r.nq - 1)), "out must be a tuple (qdot, q_next)"),
], ids=["None", "str", "complex", "out-int", "out-None", "out-shape"])
def test_step_refuses_what_is_not_a_configuration(robot, backend, q, out, fragment):
    """step(None) was nanobind's "incompatible function arguments" (a TypeError) on the compiled tick."""
    ctrl = _balance(robot, backend)
    ctrl.step(robot.home())
    before = ctrl.t, ctrl.qdot.copy()
    with pytest.raises(wbqp.InvalidInput) as exc:
        ctrl.step(q(robot) if callable(q) else q, out=out(robot) if callable(out) else out)
    assert fragment in str(exc.value), str(exc.value)
    assert (ctrl.t, ctrl.qdot.tolist()) == (before[0], before[1].tolist())  # nothing changed


def test_the_controller_refuses_a_robot_that_is_not_a_robot_model(robot):
    stack = wbqp.Stack([[CoM(robot)]])
    with pytest.raises(wbqp.InvalidInput, match="robot must be a wbqp.RobotModel .*got NoneType"):
        wbqp.IKController(None, stack)


@pytest.mark.parametrize("backend, options, fragments", [
    ("daqp", dict(bogus_option=1), ["unknown option 'bogus_option' for backend 'daqp'", "'primal_tol'"]),
    ("daqp", dict(primal_tol="tight"), ["option 'primal_tol' must be a number"]),
    ("default", dict(bogus_option=1), ["unknown option 'bogus_option' for backend 'native'", "'rank_tol'"]),
    ("pinv", dict(bogus_option=1), ["unknown option 'bogus_option' for backend 'pinv'", "'damping'"]),
])
def test_a_bad_backend_option_is_refused_at_construction(robot, backend, options, fragments):
    """Before, backend="daqp" with an unknown option built and failed at the first tick with a TypeError."""
    with pytest.raises(wbqp.InvalidInput) as exc:
        _balance(robot, backend, **options)
    for fragment in fragments:
        assert fragment in str(exc.value), (fragment, str(exc.value))


def test_a_valid_daqp_option_still_ticks(robot):
    ctrl = _balance(robot, "daqp", primal_tol=1e-10, iter_limit=2000)
    qdot, q = ctrl.step(robot.home())
    assert np.isfinite(qdot).all() and ctrl.solver.backend.settings["iter_limit"] == 2000
