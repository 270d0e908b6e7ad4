"""Stack: levels, weights, hard constraints, repr, status table, online changes."""

from __future__ import annotations

import numpy as np
import pytest

import wbqp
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
