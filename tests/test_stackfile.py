"""Stack files: the shipped ones load; every kind of bad input names the file, task and key."""

from __future__ import annotations

import textwrap

import numpy as np
import pytest

import wbqp
from wbqp import _paths

GOOD = """
robot: centauro
dt: 0.002
backend: nullspace
levels:
  - [contacts]
  - [hand, com]
  - [posture]
constraints: [limits]
tasks:
  contacts: {type: Contact}
  hand: {type: Cartesian, distal_link: arm1_7, base_link: pelvis, indices: [0, 1, 2], gain: 5.0, weight: 2.0}
  com: {type: Com, indices: [0, 1], disabled_joints: [torso_yaw]}
  posture: {type: Postural, joint_weights: {j_arm1_1: 0.5}}
  limits: {type: JointPositionLimits, gain: 50.0}
"""


def _write(tmp_path, text, name="stack.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


@pytest.mark.parametrize("name", _paths.available_stacks())
def test_shipped_stack_files_load_and_step(robot, name):
    stack = wbqp.load_stack(name, robot)
    ctrl = wbqp.IKController(robot, stack)
    qdot, _ = ctrl.step(robot.home())
    assert qdot.shape == (robot.nv,)


def test_a_stack_file_with_cartesio_keys(robot, tmp_path):
    stack = wbqp.load_stack(_write(tmp_path, GOOD), robot)
    assert repr(stack) == "contacts / (2*hand + com) / posture << limits"
    assert stack.dt == 0.002 and stack.backend == "nullspace"
    hand = stack.task("hand")
    assert isinstance(hand, wbqp.tasks.Frame) and hand.base_link == "pelvis" and hand.gain == 5.0
    ctrl = wbqp.IKController(robot, stack)
    assert ctrl.dt == 0.002 and ctrl.solver.backend.name == "nullspace"
    assert wbqp.IKController(robot, stack, dt=0.001, backend="default").dt == 0.001


def test_damping_by_level_number(robot, tmp_path):
    text = GOOD.replace("constraints:", "damping: {2: 0.5, 3: {step_limit: 2.0}}\nconstraints:")
    stack = wbqp.load_stack(_write(tmp_path, text), robot)
    assert stack.damping(1) == (0.0, np.inf) and stack.damping(2) == (0.5, np.inf) and stack.damping(3) == (0.0, 2.0)
    robot.update(robot.home())
    levels, _, numbers = stack.assemble(0.002)
    assert [(lvl.damping, lvl.step_limit) for lvl in levels] == [(0.0, np.inf), (0.5, np.inf), (0.0, 2.0)]
    assert numbers == [1, 2, 3]


def test_robot_from_the_file(tmp_path):
    stack = wbqp.load_stack(_write(tmp_path, GOOD))
    assert stack.task("com").robot.name == "centauro"


BAD = [
    # (replace this, with this, expected fragments of the message)
    ("type: Com,", "type: Comm,", ["task 'com'", "key 'type'", "unknown type 'Comm'", "CoM"]),
    ("gain: 5.0,", "gian: 5.0,", ["task 'hand'", "key 'gian'", "unknown key", "gain"]),
    ("distal_link: arm1_7", "distal_link: arm1_77", ["task 'hand'", "key 'distal_link'", "unknown frame 'arm1_77'", "arm1_7"]),
    ("disabled_joints: [torso_yaw]", "disabled_joints: [torso_yw]", ["task 'com'", "key 'disabled_joints'", "torso_yaw"]),
    ("indices: [0, 1, 2]", "indices: [0, 1, 7]", ["task 'hand'", "key 'indices'", "[0, 6)"]),
    ("distal_link: arm1_7, ", "", ["task 'hand'", "key 'distal_link'", "missing required field"]),
    ("gain: 5.0,", "lambda: 0.1,", ["task 'hand'", "key 'lambda'", "1/s"]),
    ("joint_weights: {j_arm1_1: 0.5}", "joint_weights: {j_arm1_9: 0.5}", ["task 'posture'", "key 'joint_weights'", "j_arm1_1"]),
    ("  - [posture]", "  - [posture, ghost]", ["key 'levels'", "'ghost' is not a defined task", "posture"]),
    ("  - [posture]", "  - [posture, com]", ["key 'levels'", "used more than once", "com"]),
    ("constraints: [limits]", "constraints: []", ["key 'tasks'", "used in no level", "limits"]),
    ("dt: 0.002", "dt: -1", ["key 'dt'", "number of seconds in [1e-06, 1]"]),
    ("backend: nullspace", "backend: nullspaec", ["key 'backend'", "nullspace"]),
    ("dt: 0.002", "dt: 0.002\nlevles: []", ["key 'levles'", "levels"]),
    ("robot: centauro", "robot: centaur", ["key 'robot'", "centauro"]),
    ("gain: 50.0}", "gain: 50.0, weight: 2.0}", ["task 'limits'", "key 'weight'", "hard constraint"]),
    ("gain: 50.0}", "gain: [1, 2]}", ["task 'limits'", "key 'gain'", "number"]),
    ("{type: Contact}", "{type: Contact, normal: [0, 0]}", ["task 'contacts'", "key 'normal'", "shape (3,)"]),
    ("{type: Contact}", "{type: Contact, active: 1}", ["task 'contacts'", "key 'active'", "true or false"]),
    ("gain: 5.0,", "gain: 5.0, gain: 6.0,", ["not valid YAML", "duplicate key 'gain'", "line"]),
    ("type: Com,", "type: [CoM],", ["task 'com'", "key 'type'", "type must be a type name"]),
    ("joint_weights: {j_arm1_1: 0.5}", "joint_weights: [0.5]", ["task 'posture'", "key 'joint_weights'", "mapping"]),
    ("indices: [0, 1, 2]", "indices: [0.5, 1, 2]", ["task 'hand'", "key 'indices'", "list of integers"]),
    ("weight: 2.0}", "weight: [1.0, 2.0]}", ["task 'hand'", "key 'weight'", "needs 3 values"]),
    ("  - [posture]", "  - [posture]\n  - []", ["key 'levels'", "level 4 is empty"]),
    ("constraints: [limits]", "damping: {4: 0.5}\nconstraints: [limits]", ["key 'damping'", "level number in 1..3"]),
    ("constraints: [limits]", "damping: {2: -1}\nconstraints: [limits]", ["key 'damping'", "finite number"]),
    ("constraints: [limits]", "damping: [0.5]\nconstraints: [limits]", ["key 'damping'", "level number: λ"]),
    ("constraints: [limits]", "damping: {2: {step: 1}}\nconstraints: [limits]", ["key 'damping'", "unknown keys ['step']", "step_limit"]),
    ("constraints: [limits]", "damping: 0\nconstraints: [limits]", ["key 'damping'", "mapping"]),
    ("constraints: [limits]", "damping: {2: true}\nconstraints: [limits]", ["key 'damping'", "must be a number"]),
    ("constraints: [limits]", "damping: {2: '0.1'}\nconstraints: [limits]", ["key 'damping'", "must be a number"]),
    ("constraints: [limits]", "damping: {2: {damping: true}}\nconstraints: [limits]", ["key 'damping'", "must be a number"]),
    # issue 13: numbers out of range for their key, empty wheel lists, gain·dt at load time
    ("dt: 0.002", "dt: 1e300", ["key 'dt'", "in [1e-06, 1]", "1e+300"]),
    ("dt: 0.002", "dt: 1e-300", ["key 'dt'", "in [1e-06, 1]"]),
    ("gain: 5.0,", "gain: 1e300,", ["task 'hand'", "key 'gain'", "gain·dt > 1"]),
    ("{type: Contact}", "{type: Contact, wheels: []}", ["task 'contacts'", "key 'wheels'", "non-empty list", "wheel_1"]),
    ("{type: Contact}", "{type: Contact, wheels: 1.5}", ["task 'contacts'", "key 'wheels'", "non-empty list"]),
    ("gain: 50.0}", "gain: 50.0, margin: 1e300}", ["task 'limits'", "key 'margin'", "(+"]),
    ("backend: nullspace", "backend: daqp\ndamping: {2: 0.1}", ["key 'damping'", "cannot damp"]),
    ("  - [posture]\nconstraints: [limits]\ntasks:\n",
     "  - [posture, steer]\nconstraints: [limits]\ntasks:\n  steer: {type: Steering, twist_from: nope}\n",
     ["task 'steer'", "key 'twist_from'", "nope"]),
    ("indices: [0, 1, 2]", "indices: [0, 1, -9223372036854775807]", ["key 'tasks.hand.indices.2'", "2^53"]),
]


@pytest.mark.parametrize("old, new, fragments", BAD, ids=[b[1].strip()[:30] or b[0][:30] for b in BAD])
def test_bad_stack_files_name_file_task_key_and_options(robot, tmp_path, old, new, fragments):
    assert old in GOOD
    path = _write(tmp_path, GOOD.replace(old, new, 1))
    with pytest.raises(wbqp.StackFileError) as exc:
        wbqp.load_stack(path, robot if "centaur\n" not in GOOD.replace(old, new, 1) else None)
    msg = str(exc.value)
    assert str(path) in msg
    for f in fragments:
        assert f in msg, (f, msg)


def test_numbers_without_a_dot_are_numbers(robot, tmp_path):
    # YAML 1.1 reads 1e-3 as a string; a stack file reads it as the number (as YAML 1.2 does)
    stack = wbqp.load_stack(_write(tmp_path, GOOD.replace("dt: 0.002", "dt: 2e-3").replace("gain: 5.0", "gain: 5E0")),
                            robot)
    assert stack.dt == 0.002 and stack.task("hand").gain == 5.0


def test_too_many_levels_or_tasks_are_refused_before_anything_is_built(robot, tmp_path):
    many = "robot: centauro\nlevels:\n" + "".join(f"  - [c{i}]\n" for i in range(70)) + "tasks:\n" + "".join(
        f"  c{i}: {{type: CoM}}\n" for i in range(70))
    with pytest.raises(wbqp.StackFileError, match="70 levels; a stack file has at most 64"):
        wbqp.load_stack(_write(tmp_path, many), robot)
    many = "robot: centauro\nlevels:\n  - [c0]\ntasks:\n" + "".join(f"  c{i}: {{type: CoM}}\n" for i in range(300))
    with pytest.raises(wbqp.StackFileError, match="300 task definitions; a stack file has at most 256"):
        wbqp.load_stack(_write(tmp_path, many), robot)


def test_a_long_message_is_cut_and_still_names_the_file(robot, tmp_path):
    name = "x" * 300
    path = _write(tmp_path, GOOD.replace("distal_link: arm1_7", f"distal_link: {name}"))
    with pytest.raises(wbqp.StackFileError) as exc:
        wbqp.load_stack(path, robot)
    msg = str(exc.value)
    assert msg.startswith(str(path)) and "key 'distal_link'" in msg and len(msg) <= wbqp.errors.MESSAGE_LIMIT


def test_not_yaml_not_a_mapping_and_missing_file(robot, tmp_path):
    with pytest.raises(wbqp.StackFileError, match="not valid YAML"):
        wbqp.load_stack(_write(tmp_path, "levels: [\n"), robot)
    with pytest.raises(wbqp.StackFileError, match="a stack file is a mapping"):
        wbqp.load_stack(_write(tmp_path, "- 1\n"), robot)
    with pytest.raises(wbqp.StackFileError, match="centauro_balance"):
        wbqp.load_stack("no_such_stack", robot)


def test_the_file_robot_must_match_the_given_robot(robot, tmp_path):
    path = _write(tmp_path, GOOD.replace("robot: centauro", "robot: other_robot"))
    with pytest.raises(wbqp.StackFileError, match="for robot 'other_robot' but was given robot 'centauro'"):
        wbqp.load_stack(path, robot)


def test_a_nan_target_is_refused_at_run_time(robot):
    stack = wbqp.load_stack("centauro_balance", robot)
    with pytest.raises(wbqp.InvalidInput, match="non-finite"):
        stack.task("com").set_target([0.1, float("nan"), 0.7])


def test_a_robot_given_by_its_path_matches_the_robot(robot, tmp_path):
    text = GOOD.replace("robot: centauro", f"robot: {robot.source}")
    stack = wbqp.load_stack(_write(tmp_path, text), robot)
    assert stack.robot is robot


@pytest.mark.parametrize("content, fragment", [
    (b"levels: [\xff\xfe]\n", "is not UTF-8 text (byte 9"),
    (b"tasks: " + b"[" * 500 + b"]" * 500 + b"\n", "nested deeper than 32 levels"),
    (b"tasks:\n  ? [a, b]\n  : 1\n", "a key must be a plain name or number, not a list"),
    (b"robot: !!bool centauro\n", "explicit tag tag:yaml.org,2002:bool is not allowed"),
    (b"dt: !!float abc\n", "explicit tag tag:yaml.org,2002:float is not allowed"),
    (b"dt: !!timestamp x\n", "explicit tag"),
    (b"dt: !!map 1\n", "explicit tag"),
    (b"a: &a [x, x, x, x, x, x, x, x, x, x]\n" + b"".join(
        f"{c}: &{c} [{', '.join(['*' + chr(ord(c) - 1)] * 10)}]\n".encode() for c in "bcdefghij") + b"tasks: *j\n",
     "expands to more than 5000 YAML nodes"),
    (b"dt: 0.001\ntasks: {c: {type: CoM, indices: [9223372036854775808]}}\n", "key 'tasks.c.indices.0'"),
    (b"dt: 1" + b"0" * 30 + b"\ntasks: {}\n", "key 'dt': an integer beyond"),
    (b"levels: [[a]]\x00\ntasks: {a: {type: CoM}}\n", "not valid YAML"),
    (b"robot: \"" + b"x" * 300 + b".yaml\"\ntasks: {a: {type: CoM}}\n", "key 'robot'"),
])
def test_a_malformed_file_gets_a_clear_error_before_anything_is_built(robot, tmp_path, content, fragment):
    """Issue 13's stack-file cases that leaked an exception from YAML or numpy, or hung (billion laughs;
    the time of each is measured by benchmarks/fuzz_stack.py)."""
    path = tmp_path / "bad.yaml"
    path.write_bytes(content)
    with pytest.raises(wbqp.StackFileError) as info:
        wbqp.load_stack(path, robot)
    assert str(path) in str(info.value) and fragment in str(info.value), str(info.value)
    assert len(str(info.value)) < 500
