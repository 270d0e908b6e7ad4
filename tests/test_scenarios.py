"""Short versions of the shipped scenarios on the series-elastic model: the physical outcome is asserted."""

from __future__ import annotations

import json
import logging

import numpy as np
import pytest
import yaml

import wbqp
from wbqp.scenarios import load_scenario, run_scenario

log = logging.getLogger(__name__)


def test_com_circle_short(robot, tmp_path):
    """A third of a turn (3.3 s) of the 12 cm circle: tracked within 1 cm, contacts held, upright, plots written."""
    result = run_scenario("centauro_com_circle", robot, out=tmp_path, time_scale=0.33)
    m = result.metrics["with_centralised"]
    log.info("CoM circle (short): %s", m)
    assert m["upright"] and m["com_error_rms_m"] < 0.01 and m["contact_slip_max_m"] < 0.01
    assert (tmp_path / "com_circle.png").stat().st_size > 10_000
    assert json.loads((tmp_path / "metrics.json").read_text())["with_centralised"]["upright"]


def test_pelvis_height_short_reproduces_the_report(robot, tmp_path):
    """Steps 0.50 → 0.45 → 0.40 m (4 s each) at the shipped scenario's stiffness, both modes.

    The report's finding: without the centralised controller the 0.40 m step is not held
    (the link side sags although the motor side tracks), with it 0.40 m is held and the
    link-side knee error is near zero.
    """
    path = tmp_path / "short.yaml"
    data = yaml.safe_load(wbqp._paths.find_stack("centauro_pelvis_height").read_text())
    data.update(steps=[0.50, 0.45, 0.40], hold=4.0)
    path.write_text(yaml.safe_dump(data))
    result = run_scenario(path, robot, out=tmp_path)
    with_c, without = result.metrics["with_centralised"], result.metrics["without_centralised"]
    log.info("pelvis (short): with %s; without %s",
             {k: with_c[k] for k in with_c if k != "steps"}, {k: without[k] for k in without if k != "steps"})
    assert not with_c["fell"] and not without["fell"]
    assert with_c["lowest_height_held_m"] == 0.40 and without["lowest_height_held_m"] == 0.45
    assert abs(with_c["knee_link_error_steady_rad"]) < 1e-4  # the link holds its reference
    assert abs(without["knee_link_error_steady_rad"]) > 2e-3  # the link sags ...
    assert abs(without["knee_motor_error_steady_rad"]) < 1e-4  # ... while the motor side tracks
    assert (tmp_path / "knee_errors.png").is_file() and (tmp_path / "pelvis_height.png").is_file()


@pytest.mark.parametrize("edit, match", [
    (lambda d: d.update(scenario="walk"), "unknown scenario 'walk'"),
    (lambda d: d.update(steps=[0.05]), "steps must be a list of pelvis heights"),
    (lambda d: d.pop("hold"), "missing 'hold'"),
    (lambda d: d.update(modes=["centralised"]), "modes must be a list"),
    (lambda d: d.update(sim={"kp": 1}), "sim is a mapping"),
    (lambda d: d.update(extra=1), "unknown keys \\['extra'\\]"),
    (lambda d: d.pop("stack"), "missing 'stack'"),
    (lambda d: d.update(modes=["with_centralised", "with_centralised"]), "distinct"),
    (lambda d: d.update(steps=[True]), "steps must be"),
    (lambda d: d.update(sim={"stiffness_scale": 0}), "sim.stiffness_scale must be a positive number"),
    (lambda d: d.update(sim={"motor_bandwidth_hz": "x"}), "must be a positive number"),
    (lambda d: d.update(sim={"gravity_method": "svd"}), "gravity_method must be"),
])
def test_bad_scenario_files(tmp_path, edit, match):
    _refused(tmp_path, "centauro_pelvis_height", edit, match)


def _refused(tmp_path, name, edit, match):
    """The shipped scenario ``name`` changed by ``edit`` fails to load with an error matching ``match``."""
    data = yaml.safe_load(wbqp._paths.find_stack(name).read_text())
    edit(data)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(wbqp.StackFileError, match=match):
        load_scenario(path)


def test_a_scenario_file_is_not_a_stack_file(robot):
    with pytest.raises(wbqp.StackFileError, match="this is a scenario file"):
        wbqp.load_stack("centauro_com_circle", robot)


def test_too_short_runs_are_refused(robot):
    with pytest.raises(wbqp.InvalidInput, match="shorter than the 2 s"):
        run_scenario("centauro_pelvis_height", robot, time_scale=0.25)
    with pytest.raises(wbqp.InvalidInput, match="time_scale must be a positive number"):
        run_scenario("centauro_com_circle", robot, time_scale=0)


def test_frames_are_rendered_with_egl_in_a_fresh_process(tmp_path):
    """`wbqp run` selects EGL before MuJoCo is imported and writes the frames (in-process tests keep glfw and skip)."""
    import os
    import subprocess
    import sys

    probe = ("import mujoco; m = mujoco.MjModel.from_xml_string('<mujoco/>'); "
             "r = mujoco.Renderer(m, 8, 8); r.update_scene(mujoco.MjData(m)); r.render()")
    env = {**os.environ, "MUJOCO_GL": "egl"}
    if subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, check=False).returncode != 0:
        pytest.skip("MuJoCo cannot render offscreen with EGL on this machine")
    out = subprocess.run([sys.executable, "-m", "wbqp.cli", "run", "centauro_com_circle", "--out", str(tmp_path),
                          "--time-scale", "0.05"], capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stderr[-2000:]
    assert (tmp_path / "frames_with_centralised.png").stat().st_size > 10_000


def test_wheeled_straight_drive_in_mujoco(robot, tmp_path):
    """1 m straight ahead on the series-elastic model: lateral drift < 2 cm, heading drift < 2°, wheels down."""
    result = run_scenario("centauro_wheeled_straight", robot, out=tmp_path)
    for mode in ("with_centralised", "kinematic"):
        m = result.metrics[mode]
        drive = m["steps"][0]
        log.info("straight [%s]: final %s, pelvis max %.2e m", mode, drive["final"], drive["pelvis_error_max_m"])
        assert abs(drive["final"]["across_m"]) < 0.02 and abs(np.degrees(drive["final"]["heading_rad"])) < 2.0
        assert abs(m["final_lateral_error_m"]) < 0.02 and abs(m["final_heading_error_deg"]) < 2.0
        assert m["all_wheels_in_contact"] and m["upright"]
    assert result.series["with_centralised"]["x"][-1] == pytest.approx(1.0625, abs=0.01)  # 1 m + the 6 cm stop
    assert (tmp_path / "pelvis_path.png").is_file() and (tmp_path / "wheel_errors.png").is_file()


def test_wheeled_circle_short_every_step(robot, tmp_path):
    """The 2 m circle at a tenth of each step's quarter turn: every velocity step run, wheels down,
    kinematic pelvis error < 1 cm at every step, metrics per step written."""
    result = run_scenario("centauro_wheeled_circle", robot, out=tmp_path, time_scale=0.1)
    omegas = [0.05, 0.15, 0.25, 0.35, 0.45, 0.55]
    for mode in ("with_centralised", "kinematic"):
        m = result.metrics[mode]
        assert [s["omega_rad_s"] for s in m["steps"]] == omegas
        assert [s["twist_reached"][2] for s in m["steps"]] == pytest.approx(omegas)  # the ramp scales too
        assert m["all_wheels_in_contact"] and m["upright"]
        assert m["max_steering_rate_rad_s"] <= 2.0 + 1e-6
        log.info("circle short [%s]: %s", mode, [(s["omega_rad_s"], round(s["pelvis_error_max_m"], 5)) for s in m["steps"]])
    assert all(s["pelvis_error_max_m"] < 0.01 for s in result.metrics["kinematic"]["steps"])
    saved = json.loads((tmp_path / "metrics.json").read_text())
    assert set(saved["kinematic"]["steps"][0]) >= {"omega_rad_s", "pelvis_error_rms_m", "pelvis_error_max_m",
                                                   "wheel_error_max_m"}


@pytest.mark.parametrize("edit, match", [
    (lambda d: d.update(segments=[{"twist": [0.1, 0.0, 0.0], "duration": 1.0}]), "either 'segments' or 'circle'"),
    (lambda d: d.update(circle={"radius": 2.0, "omega": [0.0]}), "non-zero omega"),
    (lambda d: d.update(circle={"radius": 2.0}), "circle must be"),
    (lambda d: d.update(modes=["kinematic", "walking"]), "modes must be a list"),
    (lambda d: d.update(sim={"wheel_shape": "torus"}), "wheel_shape must be"),
    (lambda d: d.update(ramp=-1), "ramp must be"),
    (lambda d: d.update(base_feedback="yes"), "base_feedback must be"),
])
def test_bad_wheeled_scenarios_name_the_key(tmp_path, edit, match):
    _refused(tmp_path, "centauro_wheeled_circle", edit, match)


def test_bad_wheeled_segment(tmp_path):
    for seg, match in [({"twist": [0.1, 0.0], "duration": 1.0}, "segments\\[0\\].twist"),
                       ({"twist": [0.1, 0.0, 0.0], "duration": 0}, "duration"),
                       ({"twist": [0.1, 0.0, 0.0], "duration": 1.0, "contacts": "glued"}, "contacts must be one of"),
                       ({"twist": [0.1, 0.0, 0.0], "duration": 1.0, "speed": 2}, "keys among"),
                       ({"twist": [0.1, 0.0, 0.0], "duration": 1.0, "contacts": "fixed"}, "twist must be \\[0, 0, 0\\]")]:
        _refused(tmp_path, "centauro_wheeled_straight", lambda d, seg=seg: d.update(segments=[seg]), match)
    # fixed contacts straight after driving: the reference would still be moving
    drive_then_stand = [{"twist": [0.3, 0.0, 0.0], "duration": 1.0},
                        {"twist": [0.0, 0.0, 0.0], "duration": 1.0, "contacts": "fixed"}]
    _refused(tmp_path, "centauro_wheeled_straight", lambda d: d.update(segments=drive_then_stand),
             "previous segment must be a stop")


# ---------------------------------------------------------------------- URDF robots (example-robot-data)


@pytest.mark.parametrize("name", ["talos_com_circle", "solo12_com_circle"])
def test_a_legged_urdf_robot_runs_its_com_circle_kinematic_and_in_mujoco(name, tmp_path):
    """Half the 4 s circle: the IK alone tracks the CoM and holds the contacts; in MuJoCo the robot stays
    up, its contacts within a centimetre (the kinematic IK knows no dynamics; docs/robots.md)."""
    result = run_scenario(name, out=tmp_path, time_scale=0.5)
    kin, sim = result.metrics["kinematic"], result.metrics["simulated"]
    log.info("%s: kinematic %s, simulated %s", name, kin, sim)
    assert kin["com_error_rms_m"] < 1e-4 and kin["contact_drift_max_m"] < 1e-5
    assert kin["joint_limit_violation_max_rad"] < 1e-7
    assert sim["upright"] and sim["com_error_rms_m"] < 0.02 and sim["contact_slip_max_m"] < 0.01
    assert (tmp_path / "com_circle.png").stat().st_size > 10_000


def test_the_arm_reaches_what_it_can_and_settles_short_of_the_rest(tmp_path):
    """Panda: the targets in reach met to 1e-6 m; the one 1 m ahead settles (tick-to-tick RMS change of
    q̇ < 0.1 rad/s over the last 0.5 s) rather than chattering between the velocity limits."""
    result = run_scenario("panda_reach_targets", out=tmp_path)
    for mode in ("kinematic", "simulated"):
        near, near2, far = result.metrics[mode]["targets"]
        assert near["reached"] and near2["reached"], (mode, near, near2)
        assert not far["reached"] and far["qdot_change_rms_rad_s"] < 0.1, (mode, far)
        assert result.metrics[mode]["joint_limit_violation_max_rad"] < 1e-7
    assert (tmp_path / "reach.png").stat().st_size > 10_000


def test_series_elastic_modes_need_a_robot_yaml(tmp_path):
    data = yaml.safe_load(wbqp._paths.find_stack("talos_com_circle").read_text())
    data["modes"] = ["with_centralised"]
    (tmp_path / "talos.yaml").write_text(wbqp._paths.find_stack("talos_balance").read_text())
    data["stack"] = "talos.yaml"  # relative to the scenario file
    path = tmp_path / "sea.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(wbqp.InvalidInput, match="need a robot.yaml description; robot 'talos' .* runs the modes"):
        run_scenario(path)


@pytest.mark.parametrize("edit, match", [
    (lambda d: d.update(targets=[[0.1, 0.0]]), "targets is a list of position offsets"),
    (lambda d: d.update(targets=[]), "targets is a list of position offsets"),
    (lambda d: d.update(task=3), "task is the name of the stack's Frame task"),
    (lambda d: d.pop("hold"), "missing 'hold'"),
    (lambda d: d.update(modes=["with_centralised"]), "modes must be a list of distinct names among"),
])
def test_bad_reach_scenarios_name_the_key(tmp_path, edit, match):
    _refused(tmp_path, "panda_reach_targets", edit, match)
