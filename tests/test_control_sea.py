"""Series-elastic joints (report eq. 13–15): the table's transmissions and θ_d = q_d + K_t⁻¹ τ_g."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

import wbqp
from wbqp.control import SeriesElastic, actuated_positions, gravity_compensation, motor_reference

TABLE = wbqp._paths.find_robot("centauro")


def test_every_actuated_joint_has_a_transmission(robot):
    sea = SeriesElastic.from_robot(robot)
    assert sea.joints == robot.actuated_joint_names
    assert (sea.stiffness > 0).all() and (sea.damping >= 0).all() and (sea.motor_inertia >= 0).all()
    assert "assumed" in sea.source
    knee = robot.actuated_joint_names.index("knee_pitch_1")
    assert sea.stiffness[knee] == 10000.0


def test_motor_reference_is_eq15(robot):
    q = robot.home()
    res = gravity_compensation(robot, q, robot.wheel_frames)
    theta = motor_reference(q, res, robot)
    sea = SeriesElastic.from_robot(robot)
    np.testing.assert_allclose(theta, actuated_positions(robot, q) + res.tau / sea.stiffness, rtol=0, atol=1e-15)
    np.testing.assert_allclose(motor_reference(actuated_positions(robot, q), res.tau, robot), theta)
    knee = robot.actuated_joint_names.index("knee_pitch_1")
    assert 1e-3 < abs(theta[knee] - actuated_positions(robot, q)[knee]) < 0.05  # rad: the sag it pre-compensates
    with pytest.raises(wbqp.InvalidInput, match="q_d must be"):
        motor_reference(q[:10], res.tau, robot)
    with pytest.raises(wbqp.InvalidInput, match="finite"):
        motor_reference(q, np.full(len(res.tau), np.nan), robot)


def test_bad_transmission_tables(tmp_path):
    data = yaml.safe_load(TABLE.read_text())
    data["transmission"]["joints"] = [t for t in data["transmission"]["joints"] if t["prefix"] != "j_arm"]
    path = tmp_path / "robot.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(wbqp.DescriptionError, match="no transmission matches joint 'j_arm1_1'"):
        wbqp.load_robot(path)
    data["transmission"]["joints"].append({"prefix": "j_arm", "stiffness": 0.0, "damping": 1.0,
                                           "motor_inertia": 0.1, "motor_damping": 1.0})
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(wbqp.DescriptionError, match="stiffness must be > 0"):
        wbqp.load_robot(path)
    del data["transmission"]
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(wbqp.DescriptionError, match="no 'transmission' section"):
        SeriesElastic.from_robot(wbqp.load_robot(path))
