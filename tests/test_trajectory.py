"""wbqp.scenarios.trajectory: the trajectory.npz a run writes, read back and checked against the run's own log."""

from __future__ import annotations

import numpy as np
import pytest
from tests.viewer_helpers import circle_run
from wbqp.errors import InvalidInput
from wbqp.scenarios.trajectory import FILE, RATE_HZ, load_trajectory


@pytest.fixture(scope="module")
def two_modes(tmp_path_factory):
    """A 0.5 s CoM circle, kinematic and on the series-elastic model, written to a results folder."""
    return circle_run(tmp_path_factory.mktemp("traj"), radius=0.05, period=2.0, duration=0.5)


def test_the_file_holds_every_mode_sampled_at_100_hz(two_modes):
    result, out = two_modes
    file = load_trajectory(out)
    assert file.path == out / FILE and file.modes == ["kinematic", "with_centralised"]
    assert file.robot == "centauro" and file.nq == result.robot.nq and file.joint_names[0] == "root_joint"
    for mode in file.modes:
        tr = file.mode(mode)
        assert np.allclose(np.diff(tr.t), 1.0 / RATE_HZ) and tr.t[-1] == pytest.approx(0.499)
        assert tr.q.shape == tr.q_des.shape == (50, file.nq)
        assert np.allclose(np.linalg.norm(tr.q[:, 3:7], axis=1), 1.0)  # pinocchio's (x, y, z, w)


def test_configurations_and_targets_agree_with_the_runs_log(two_modes):
    result, out = two_modes
    for mode in ("kinematic", "with_centralised"):
        tr, log = load_trajectory(out).mode(mode), result.series[mode]
        ticks = np.searchsorted(log["t"], tr.t + 0.001 - 1e-9)  # the log's t is the tick's end
        com = np.array([result.robot.com(q) for q in tr.q])
        assert np.abs(com[:, 0] - log["com_x"][ticks]).max() < 1e-12
        assert np.abs(tr.targets["com"][:, :2] - np.column_stack([log["com_ref_x"], log["com_ref_y"]])[ticks]).max() < 2e-4
        pelvis = tr.targets["pelvis"]
        assert pelvis.shape == (50, 7) and np.allclose(np.linalg.norm(pelvis[:, 3:], axis=1), 1.0)
    kin = load_trajectory(out).mode("kinematic")
    assert np.array_equal(kin.q, kin.q_des)  # the IK alone: measured = commanded


def test_level_costs_and_errors_with_units(two_modes):
    tr = load_trajectory(two_modes[1]).mode("with_centralised")
    assert list(tr.levels) == [1, 2, 3] and tr.level_cost.shape == (50, 3)
    assert "com" in tr.error_names and tr.error_units[tr.error_names.index("com")] == "m"
    assert tr.errors.shape == (50, len(tr.error_names)) and np.isfinite(tr.errors).all()
    assert tr.errors[:, tr.error_names.index("com")].max() < 0.01


def test_bad_files_are_refused(tmp_path, two_modes):
    with pytest.raises(InvalidInput, match="no trajectory file"):
        load_trajectory(tmp_path)
    (tmp_path / "x.npz").write_bytes(b"not a zip")
    with pytest.raises(InvalidInput, match="not a trajectory file"):
        load_trajectory(tmp_path / "x.npz")
    np.savez(tmp_path / "y.npz", format=np.array("other"))
    with pytest.raises(InvalidInput, match="not a wbqp-trajectory-1 file"):
        load_trajectory(tmp_path / "y.npz")
    with pytest.raises(InvalidInput, match="no mode 'walk'; modes"):
        load_trajectory(two_modes[1]).mode("walk")
