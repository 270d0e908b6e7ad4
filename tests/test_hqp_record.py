"""Recording a controller's hierarchies (wbqp.hqp.record, IKController.record) and certifying them (issue 31)."""

from __future__ import annotations

import numpy as np
import pytest

import wbqp
from benchmarks import hqp_certify
from wbqp import hqp
from wbqp.hqp import record


@pytest.fixture(scope="module")
def run(robot, tmp_path_factory):
    """50 recorded ticks of centauro_balance, the CoM target 3 cm away (unsaturated): (path, q̇ per tick)."""
    stack = wbqp.load_stack("centauro_balance", robot)
    ctrl = wbqp.IKController(robot, stack)
    q = robot.home()
    stack.task("com").set_target(robot.com(q) + [0.03, 0.0, 0.0])
    path = tmp_path_factory.mktemp("rec") / "balance.npz"
    xs = []
    with ctrl.record(path, ticks=50):
        for _ in range(50):
            x, q = ctrl.step(q)
            xs.append(x.copy())
    assert "step" not in ctrl.__dict__  # the class's step again
    assert all(s == "optimal" for s in ctrl.report().status.values())
    return path, xs


def test_the_recording_holds_each_tick_and_its_result(run):
    path, xs = run
    rec = record.load(path)
    assert len(rec.ticks) == 50 and rec.meta["stack"] == "centauro_balance" and rec.meta["dt"] == 0.001
    for k, tick in enumerate(rec.ticks):
        assert tick.index == k and tick.t == pytest.approx(k * 0.001, abs=1e-12)
        assert np.array_equal(tick.x, xs[k])
        assert tick.level_numbers == [1, 2, 3] and tick.status == ["optimal"] * 3
        np.testing.assert_allclose(tick.costs, [lvl.cost(tick.x) for lvl in tick.levels], rtol=1e-9, atol=1e-20)


def test_a_recorded_tick_solved_again_gives_its_qdot(run):
    """The recorded rows are the ones the compiled tick solved: a cold default solver on them gives the
    tick's q̇ to 1e-12 rad/s (measured: bitwise; the bound leaves room for a BLAS of another build, the
    q̇ entries are ~1 rad/s and a differing row would move them by far more)."""
    path, _ = run
    for tick in record.load(path).ticks[::7]:
        x = hqp.Solver("default").solve(tick.levels, tick.hard).x
        assert np.abs(x - tick.x).max() <= 1e-12


def test_sequence_certifies_every_tick(run, capsys):
    path, _ = run
    assert hqp_certify.main(["--sequence", str(path), "--every", "5"]) == 0
    out = capsys.readouterr().out
    assert "'ticks': 10, 'ticks_certified': 10, 'ticks_failed': 0" in out


def test_every_records_every_nth_tick(robot, tmp_path):
    stack = wbqp.load_stack("centauro_balance", robot)
    ctrl = wbqp.IKController(robot, stack)
    q = robot.home()
    ctrl.record(tmp_path / "r.npz", every=3)
    for _ in range(7):
        _, q = ctrl.step(q)
    assert ctrl.stop_recording() == tmp_path / "r.npz"
    assert [t.index for t in record.load(tmp_path / "r.npz").ticks] == [0, 3, 6]


def test_bad_recordings_give_clear_errors(robot, tmp_path, capsys):
    ctrl = wbqp.IKController(robot, wbqp.load_stack("centauro_balance", robot))
    with pytest.raises(record.RecordingError, match="every must be an integer ≥ 1, got 0"):
        ctrl.record(tmp_path / "a.npz", every=0)
    with pytest.raises(record.RecordingError, match="the folder .* does not exist"):
        ctrl.record(tmp_path / "no" / "a.npz")
    with pytest.raises(record.RecordingError, match="is a directory"):
        ctrl.record(tmp_path)
    assert "step" not in ctrl.__dict__
    with pytest.raises(record.RecordingError, match="no such file"):
        record.load(tmp_path / "missing.npz")
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(record.RecordingError, match="junk.npz: is not a readable .npz file"):
        record.load(tmp_path / "junk.npz")
    np.savez(tmp_path / "cut.npz", format=np.array(record.FORMAT), n_ticks=np.array(2), note=np.array(""))
    with pytest.raises(record.RecordingError, match="key 'tick0/n_levels': missing"):
        record.load(tmp_path / "cut.npz")
    assert hqp_certify.main(["--sequence", str(tmp_path / "junk.npz")]) == 2
    assert "junk.npz: is not a readable .npz file" in capsys.readouterr().err


def test_a_single_hierarchy_file_reads_with_the_same_loader(tmp_path):
    rng = np.random.default_rng(3)
    levels = [hqp.Level(A=rng.normal(size=(2, 5)), b=rng.normal(size=2), damping=0.1),
              hqp.Level(A=np.eye(5), b=np.zeros(5))]
    hard = hqp.Level(C=np.eye(5), lower=-np.ones(5), upper=np.ones(5))
    np.savez(tmp_path / "one.npz", note=np.array("x"), **record.hierarchy_arrays(levels, hard))
    rec = record.load(tmp_path / "one.npz")
    (tick,) = rec.ticks
    assert tick.x is None and rec.note == "x" and tick.levels[0].damping == 0.1
    np.testing.assert_array_equal(tick.hard.upper, np.ones(5))
    assert hqp_certify.main(["--sequence", str(tmp_path / "one.npz")]) == 0


def test_the_shared_hqp_cases_read_with_the_same_loader():
    from tests.conftest import REPO

    cases = sorted((REPO.parent / "shared" / "data" / "hqp_cases").glob("*.npz"))
    if not cases:
        pytest.skip("../shared/data/hqp_cases is absent; CI has it")
    for path in cases:
        (tick,) = record.load(path).ticks
        assert tick.levels and tick.x is None, path


@pytest.mark.parametrize("backend", ["default", "nullspace"])
def test_recording_leaves_a_run_with_a_stateful_term_unchanged(robot, tmp_path, backend):
    """The wheeled stack crabbing from standstill: Steering's rate-limited command is a state of the
    tick. A recorded run gives bitwise the q̇ of an unrecorded one on every tick (the recorder reads
    the hierarchy the tick solved back, compiled or not, instead of assembling it a second time,
    which moved the command twice per tick and drifted from tick 65), and each recorded tick's
    rows, solved again, give its recorded q̇ within a few ulps."""
    def run(path):
        stack = wbqp.load_stack("centauro_wheeled", robot)
        start = robot.frame_placement("pelvis", robot.home())
        ctrl, q, xs = wbqp.IKController(robot, stack, backend=backend), robot.home(), []
        scope = ctrl.record(path) if path else None
        for k in range(120):
            target = start.copy()
            target.translation = start.translation + np.array([0.0, 0.3 * k * ctrl.dt, 0.0])
            stack.task("pelvis").set_target(target, np.array([0.0, 0.3, 0.0, 0.0, 0.0, 0.0]))
            x, q = ctrl.step(q)
            xs.append(x.copy())
        if scope:
            ctrl.stop_recording()
        return np.array(xs)

    path = tmp_path / "wheeled.npz"
    recorded, plain = run(path), run(None)
    assert np.array_equal(recorded, plain)
    assert np.abs(plain).max() > 0.1  # the run moves (rad/s, m/s)
    rec = record.load(path)
    assert len(rec.ticks) == 120
    for tick in rec.ticks[::20]:
        x = hqp.Solver(backend).solve(tick.levels, tick.hard).x
        np.testing.assert_allclose(x, tick.x, rtol=1e-9, atol=1e-9 * (1.0 + np.abs(tick.x).max()))
