"""Stack: levels, weights, hard constraints, repr, status table, online changes."""

from __future__ import annotations

import numpy as np
import pytest

import wbqp
from benchmarks import arm_chatter
from wbqp import hqp
from wbqp.constraints import Contact, JointPositionLimits
from wbqp.tasks import CoM, Pelvis, Posture


def _stack(robot):
    return wbqp.Stack([Contact(robot), [(CoM(robot, indices=[0, 1]), 0.1), Pelvis(robot, indices=[3, 4, 5])], Posture(robot)],
                      [JointPositionLimits(robot)])


def test_repr_reads_like_the_math_of_tasks(robot):
    assert repr(_stack(robot)) == "contacts / (0.1*com + pelvis) / posture << joint_limits"


def test_tasks_in_priority_order_and_levels(robot):
    stack = _stack(robot)
    assert [t.name for t in stack.tasks()] == ["contacts", "com", "pelvis", "posture"]
    assert [t.name for t in stack.constraints()] == ["joint_limits"]
    assert stack.level_of("pelvis") == 2 and stack.level_of("joint_limits") is None
    assert stack.weight("com") == 0.1 and stack.weight("joint_limits") is None


def test_status_table_has_level_weight_and_units(robot):
    stack = _stack(robot)
    robot.update(robot.home())
    stack.assemble(0.001)
    table = stack.status()
    lines = table.splitlines()
    assert lines[0].split() == ["term", "type", "level", "weight", "error"]
    com_line = next(line for line in lines if line.startswith("com"))
    assert "CoM[x,y]" in com_line and " 2 " in com_line and "0.1" in com_line and " m" in com_line
    assert "rad" in next(line for line in lines if line.startswith("pelvis"))


def test_assemble_groups_rows_by_level_with_weights(robot):
    stack = _stack(robot)
    robot.update(robot.home())
    levels, hard, numbers = stack.assemble(0.001)
    assert numbers == [1, 2, 3]
    assert levels[0].m_eq == 20 and levels[1].m_eq == 5 and levels[2].m_eq == 39
    assert np.allclose(levels[1].weights, [0.1, 0.1, 1, 1, 1])
    assert hard.m_in == 35 and hard.m_eq == 0


def test_online_add_remove_move_and_reweight(robot):
    stack = _stack(robot)
    stack.move("com", 3)
    assert repr(stack) == "contacts / pelvis / (posture + 0.1*com) << joint_limits"
    stack.set_weight("com", [1.0, 2.0])
    stack.remove("pelvis")
    assert repr(stack) == "contacts / (posture + w*com) << joint_limits"
    stack.task("posture").active = False
    assert "~posture" in repr(stack)
    robot.update(robot.home())
    levels, _, numbers = stack.assemble(0.001)
    assert numbers == [1, 2] and np.allclose(levels[1].weights, [1.0, 2.0])


def test_bad_stack_operations_say_what_is_wrong(robot):
    stack = _stack(robot)
    with pytest.raises(wbqp.InvalidInput, match="already has a term named 'com'"):
        stack.add(CoM(robot))
    with pytest.raises(wbqp.InvalidInput, match=r"level must be an integer in \[1, 4\]"):
        stack.add(CoM(robot, name="com2"), level=7)
    with pytest.raises(wbqp.InvalidInput, match="closest first.*com"):
        stack.task("comm")
    with pytest.raises(wbqp.InvalidInput, match="weight must be a finite number"):
        stack.set_weight("com", -1.0)
    with pytest.raises(wbqp.InvalidInput, match="hard constraint"):
        stack.set_weight("joint_limits", 1.0)
    with pytest.raises(wbqp.InvalidInput, match="tasks or constraints"):
        wbqp.Stack(["com"])
    with pytest.raises(wbqp.InvalidInput, match="per-row weight needs 2 values"):
        stack.set_weight("com", [1.0, 2.0, 3.0])
    stack.set_weight("com", [1.0, 2.0])
    stack.task("com").set_indices([0])  # the rows change after the weight was set: caught at the tick
    robot.update(robot.home())
    with pytest.raises(wbqp.InvalidInput, match="2 values but the term has 1 rows"):
        stack.assemble(0.001)
    with pytest.raises(wbqp.InvalidInput, match="level 2 is empty"):
        wbqp.Stack([CoM(robot), []])
    with pytest.raises(AttributeError):
        stack.task("com").name = "renamed"  # names are fixed: the stack keys on them


def test_move_counts_levels_as_they_are_now(robot):
    from wbqp.tasks import JointVelocity

    stack = wbqp.Stack([CoM(robot), Posture(robot), JointVelocity(robot)])
    stack.move("com", 2)
    assert repr(stack) == "(posture + com) / joint_velocity"
    with pytest.raises(wbqp.InvalidInput, match=r"level must be an integer in \[1, 3\]"):
        stack.move("com", 0)
    assert repr(stack) == "(posture + com) / joint_velocity"
    stack.move("com", 3)
    assert repr(stack) == "posture / joint_velocity / com"


def test_a_term_belongs_to_one_stack_and_one_robot(robot):
    com = CoM(robot)
    stack = wbqp.Stack([com])
    with pytest.raises(wbqp.InvalidInput, match="already in stack"):
        wbqp.Stack([com])
    other = wbqp.load_robot("centauro")
    with pytest.raises(wbqp.InvalidInput, match="another RobotModel"):
        stack.add(Posture(other))
    stack.remove("com")
    assert repr(wbqp.Stack(com, constraints=JointPositionLimits(robot))) == "com << joint_limits"


def test_damping_is_per_level_and_checked(robot):
    stack = _stack(robot)
    stack.set_damping(2, 0.3)
    stack.set_damping(3, step_limit=2.0)
    assert stack.damping(2) == (0.3, np.inf) and stack.damping(3) == (0.0, 2.0) and stack.damping(1) == (0.0, np.inf)
    for bad, msg in [((0, 0.1), "level number"), ((9, 0.1), "level number"), ((1, -1.0), "damping"),
                     ((True, 0.1), "level number"), ((1, 0.0, 0.0), "step_limit"), ((1, 0.0, "far"), "step_limit")]:
        with pytest.raises(wbqp.InvalidInput, match=msg):
            stack.set_damping(*bad)


def _rows_per_level(stack, robot):
    robot.update(robot.home())
    levels, hard, numbers = stack.assemble(1e-3)
    return numbers, [lvl.m_eq for lvl in levels], None if hard is None else hard.m_eq


def test_online_moves_change_the_cached_row_layout(robot):
    """The stack reuses its row buffers between ticks; moving a term must still regroup the rows."""
    stack = wbqp.Stack([Contact(robot), [CoM(robot), Posture(robot)]])
    _rows_per_level(stack, robot)
    stack.move("posture", 3)
    assert _rows_per_level(stack, robot) == ([1, 2, 3], [20, 3, 39], None)
    stack.move("com", 1)
    assert _rows_per_level(stack, robot) == ([1, 2], [23, 39], None)
    stack.add_constraint(stack.remove("com"))
    assert _rows_per_level(stack, robot) == ([1, 2], [20, 39], 3)


def test_row_weights_follow_a_new_row_selection(robot):
    joints = robot.actuated_joint_names[:4]
    posture = Posture(robot, joints=joints, joint_weights={joints[0]: 5.0}, indices=[0, 1])
    stack = wbqp.Stack([Contact(robot), posture])
    robot.update(robot.home())
    assert stack.assemble(1e-3)[0][1].weights.tolist() == [5.0, 1.0]
    posture.set_indices([2, 3])
    assert stack.assemble(1e-3)[0][1].weights.tolist() == [1.0, 1.0]


def test_damping_stays_with_its_level_when_levels_are_renumbered(robot):
    stack = wbqp.Stack([Contact(robot), CoM(robot), Pelvis(robot), Posture(robot)])
    stack.set_damping(3, step_limit=0.5)  # the pelvis level
    stack.remove("com")
    assert stack.damping(2) == (0.0, 0.5) and stack.damping(3) == (0.0, np.inf)


class _Bad(wbqp.tasks.base.Task):
    dim = 3

    def __init__(self, robot, rows):
        super().__init__(robot, "bad")
        self.rows = rows

    def compute(self, dt, t=0.0):
        self.A, self.b, self.C, self.lower, self.upper = self.rows(self.robot.nv)


@pytest.mark.parametrize("rows, message", [
    (lambda nv: (np.zeros((3, nv)), np.zeros(1), None, None, None), "b must have shape (3,)"),
    (lambda nv: (np.zeros(nv), np.zeros(nv), None, None, None), "A must have shape (rows, 45)"),
    (lambda nv: (None, None, np.eye(nv)[:2], np.array([1.0, 0.0]), np.array([0.0, 1.0])), "admit no value"),
    (lambda nv: (None, None, np.eye(nv)[:1], np.array([np.inf]), np.array([np.inf])), "admit no value"),
    (lambda nv: (np.full((3, nv), np.nan), np.zeros(3), None, None, None), "non-finite"),
])
def test_bad_rows_of_a_term_are_refused_by_name(robot, rows, message):
    stack = wbqp.Stack([Contact(robot), _Bad(robot, rows)])
    robot.update(robot.home())
    with pytest.raises(wbqp.InvalidInput, match="bad: .*" + message.replace("(", r"\(").replace(")", r"\)")):
        stack.assemble(1e-3)


# ---------------------------------------------------------------- damping near singularities (docs/hqp.md)
ARMS = arm_chatter.ARMS  # URDF, hand frame, a configuration away from the arm's singularities
DT = arm_chatter.DT


@pytest.fixture(scope="module")
def arms():
    return {name: wbqp.load_robot(path, floating=False) for name, (path, _, _) in ARMS.items()}


def _reach(robot, name, offset, ticks=2000, exact=False, gain=1.0):
    """The hand to its start pose moved by ``offset`` [m, world] (benchmarks/arm_chatter.py's run):
    (q̇ per tick (ticks, nv), the final distance [m], the last report)."""
    _, hand, q0 = ARMS[name]
    return arm_chatter.run(robot, hand, q0, offset, "exact" if exact else None, ticks, gain)


@pytest.mark.parametrize("name", sorted(ARMS))
def test_an_out_of_reach_target_gives_a_smooth_command_by_default(arms, name):
    """1 m beyond the start, out of reach: exact, the arm alternates between velocity limits every tick;
    with the default damping (the singular-value filter) it stretches towards the target and stops."""
    robot = arms[name]
    qdots, _, report = _reach(robot, name, [1.0, 0.0, 0.0])
    assert arm_chatter.chatter(qdots) < 0.1  # measured: 5e-5 (Panda), 3e-5 (UR5) rad/s
    assert report.info["damping"][0] > 0 and report.info["conditioning"][0] < wbqp.stack.DEFAULT_SINGULAR_THRESHOLD
    exact, _, report = _reach(robot, name, [1.0, 0.0, 0.0], exact=True)
    assert arm_chatter.chatter(exact) > 1.0  # measured: 8.0 (Panda), 7.7 (UR5) rad/s
    assert not report.info["damping"].any()


@pytest.mark.parametrize("name", sorted(ARMS))
def test_a_reachable_target_is_tracked_exactly_by_default(arms, name):
    robot = arms[name]
    qdots, distance, report = _reach(robot, name, [0.05, 0.02, -0.03], gain=10.0)
    assert distance <= 1e-6
    assert not report.info["damping"].any()  # no level damped
    exact, _, _ = _reach(robot, name, [0.05, 0.02, -0.03], gain=10.0, exact=True)
    np.testing.assert_array_equal(qdots, exact)  # a filter that does not act changes nothing, bit for bit


def test_the_default_damping_leaves_the_level_above_untouched(arms):
    """Level 1 holds the hand's orientation, level 2 asks its position 1 m away: at every sampled tick of
    the damped run level 1's cost is that of the exact solve, while level 2 is damped."""
    from wbqp.constraints import JointVelocityLimits

    robot, (_, hand, q0) = arms["Panda"], ARMS["Panda"]
    orientation = wbqp.tasks.Frame(robot, hand, name="orientation", position=False)
    position = wbqp.tasks.Frame(robot, hand, name="position", orientation=False)
    stack = wbqp.Stack([orientation, position, Posture(robot)],
                       [JointPositionLimits(robot), JointVelocityLimits(robot)])
    ctrl = wbqp.IKController(robot, stack, dt=DT)
    q = np.array(q0, dtype=float)
    target = robot.frame_placement(hand, q).copy()
    target.translation = target.translation + [1.0, 0.0, 0.0]
    position.set_target(target)
    solver, damped_ticks = hqp.Solver(), 0
    for k in range(2000):
        _, q = ctrl.step(q)
        if k % 100 == 99:
            robot.update(q)
            levels, hard, _ = stack.assemble(DT)
            damped = solver.solve(levels, hard)
            thresholds = [lvl.singular_threshold for lvl in levels]
            for lvl in levels:  # the stack's own Level objects: put back below
                lvl.singular_threshold = 0.0
            exact = solver.solve(levels, hard)
            for lvl, eps in zip(levels, thresholds):
                lvl.singular_threshold = eps
            assert abs(damped.costs[0] - exact.costs[0]) <= 1e-9
            if damped.info["damping"][1] > 0:
                damped_ticks += 1
                assert damped.costs[1] > exact.costs[1]  # level 2 gives up some of its own cost
            assert damped.info["damping"][0] == 0.0
    assert damped_ticks >= 8, damped_ticks  # the position level is damped once the arm is stretched (11 of 20)


def test_damping_settings_default_explicit_and_checked(robot):
    from wbqp.stack import DEFAULT_DAMPING, EXACT, Damping

    stack = _stack(robot)
    assert all(stack.damping_settings(k) == DEFAULT_DAMPING for k in (1, 2, 3)) and stack.damping(1) == (0.0, np.inf)
    stack.set_damping(1, 0.0)  # explicit: exactly what it says, the filter off
    stack.set_damping(2, step_limit=1.5)
    stack.set_damping(3, singular_threshold=0.02)  # the other two filter numbers take their defaults
    assert stack.damping_settings(1) == EXACT and stack.damping_settings(1).exact
    assert stack.damping_settings(2) == Damping(0.0, 1.5)
    assert stack.damping_settings(3) == Damping(0.0, np.inf, 0.02, DEFAULT_DAMPING.singular_damping,
                                                DEFAULT_DAMPING.singular_step)
    robot.update(robot.home())
    levels, hard, _ = stack.assemble(1e-3)
    assert [(lvl.singular_threshold, lvl.step_limit) for lvl in levels] == [(0.0, np.inf), (0.0, 1.5), (0.02, np.inf)]
    assert hard.singular_threshold == 0.0 and hard.damping == 0.0  # hard rows are never damped
    fresh = _stack(robot)
    fresh.set_default_damping()
    assert all(fresh.damping_settings(k) == EXACT for k in (1, 2, 3))
    for kwargs, msg in [({"singular_threshold": -1.0}, "singular_threshold"),
                        ({"singular_damping": np.nan}, "singular_damping"),
                        ({"singular_step": "far"}, "singular_step"), ({"singular_step": np.inf}, "singular_step")]:
        with pytest.raises(wbqp.InvalidInput, match=msg):
            stack.set_damping(1, **kwargs)
        with pytest.raises(wbqp.InvalidInput, match=msg):
            stack.set_default_damping(**kwargs)


_DAMPED_FILE = """
robot: centauro
levels:
  - [contacts]
  - [com]
  - [posture]
damping: {DAMPING}
tasks:
  contacts: {type: Contact}
  com: {type: CoM}
  posture: {type: Posture}
"""


def _damped_file(tmp_path, damping, backend=None):
    text = _DAMPED_FILE.replace("{DAMPING}", damping)
    if backend:
        text = f"backend: {backend}\n" + text
    path = tmp_path / "damped.yaml"
    path.write_text(text)
    return path


def test_stack_file_damping_default_and_filter_keys(robot, tmp_path):
    from wbqp.stack import DEFAULT_DAMPING, EXACT, Damping

    spec = "{default: 0, 2: {singular_threshold: 0.01, singular_step: 20}}"
    stack = wbqp.load_stack(_damped_file(tmp_path, spec), robot)
    assert stack.damping_settings(1) == EXACT == stack.damping_settings(3)
    assert stack.damping_settings(2) == Damping(0.0, np.inf, 0.01, DEFAULT_DAMPING.singular_damping, 20.0)
    stack = wbqp.load_stack(_damped_file(tmp_path, "{3: 1.0e-3}"), robot)
    assert stack.damping_settings(1) == DEFAULT_DAMPING and stack.damping_settings(3) == Damping(1e-3)
    # a backend without damping takes a file whose explicit damping is exact, and ignores the default filter
    stack = wbqp.load_stack(_damped_file(tmp_path, "{2: 0}", backend="daqp"), robot)
    wbqp.IKController(robot, stack).step(robot.home())


@pytest.mark.parametrize("damping, words", [
    ("{2: {singular: 0.1}}", ["unknown keys ['singular']", "singular_threshold, singular_damping, singular_step"]),
    ("{default: {singular_step: -1}}", ["singular_step must be a finite number"]),
    ("{2: {singular_damping: .nan}}", ["singular_damping must be a number"]),
    ("{defaults: 0}", ["'defaults' is not a level", "level numbers 1..3 and default"]),
    ("{4: 0.1}", ["level number in 1..3"]),
    ("[0.1]", ["damping is a mapping"]),
])
def test_stack_file_damping_errors_name_the_key(robot, tmp_path, damping, words):
    with pytest.raises(wbqp.StackFileError) as info:
        wbqp.load_stack(_damped_file(tmp_path, damping), robot)
    message = str(info.value)
    assert "damping" in message and getattr(info.value, "key", "damping") == "damping"
    for w in words:
        assert w in message, message


def test_stack_file_refuses_explicit_damping_for_a_backend_without_it(robot, tmp_path):
    with pytest.raises(wbqp.StackFileError, match="cannot damp levels"):
        wbqp.load_stack(_damped_file(tmp_path, "{2: {singular_threshold: 0.01}}", backend="daqp"), robot)
