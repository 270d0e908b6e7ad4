"""benchmarks/peers.py: the reference tick on placo, pink and mink (200 ticks each, < 1 s).

Tolerances, from measurements of 200 and 2000 ticks (non-conflict, dt = 1 ms):

* held wheel points (the rim's material points, or the wheel centres with
  ``contact="centre"``), measured with wbqp's kinematics: placo ≤ 5e-8 m (its hard tasks
  correct the whole error each step), pink and mink 1.9e-6 m after 200 ticks, 4e-6 m after
  2000 (gain K·dt = 0.01 per step on the linearisation error). Bound: 1e-5 m.
* pelvis height: pink and mink follow the first-order response of their gain,
  z_{k+1} = z_k + K·dt·(r_k − z_k), within 0.16 mm after 200 ticks (0.24 mm after 2000),
  bound 0.5 mm; they lag the sine itself by up to A·ω/K ≈ 16 mm, as wbqp does with the same
  gain and no feed-forward. placo (no gain: the whole error each step) is within 0.49 mm
  of the sine after 200 ticks (0.9 mm after 2000), bound 1.5 mm.
* pink and mink solve the same QP with different kinematics (pinocchio, MuJoCo): after
  200 ticks their configurations differ by 2e-8 rad; bound 1e-6 rad. This also checks both
  joint-name maps back to wbqp's order.
"""

from __future__ import annotations

import numpy as np
import pytest

from benchmarks import peers

TICKS = 200
HELD_TOL = 1e-5  # m
FILTER_TOL = 5e-4  # m, pink/mink pelvis height against their first-order response
PLACO_Z_TOL = 1.5e-3  # m, placo pelvis height against the sine


def _require(name: str) -> None:
    if name == "pink+daqp":
        pytest.importorskip("pink", reason="pip install pin-pink")
    elif name == "mink+daqp":
        pytest.importorskip("mink", reason="pip install mink")
    if name != "placo":
        qpsolvers = pytest.importorskip("qpsolvers")
        if "daqp" not in qpsolvers.available_solvers:
            pytest.skip("pip install daqp")


def _held_points(robot, q, contact: str) -> np.ndarray:
    robot.update(q)
    return np.array([robot.frame_placement(w).act(o) for w, o in peers.contact_offsets(robot, contact)])


def test_reference_targets(robot):
    tg = peers.reference_targets(robot, conflict=False)
    tc = peers.reference_targets(robot, conflict=True)
    q = robot.home()
    assert np.array_equal(tg["q_home"], q)
    assert tg["contacts"].shape == (4, 3)
    np.testing.assert_allclose(tg["contacts"][:, 2], 0.0, atol=1e-9)  # home puts the wheels on z = 0
    assert tg["pelvis_z0"] == pytest.approx(robot.frame_position("pelvis", q)[2])
    np.testing.assert_allclose(tg["com_xy"], robot.com(q)[:2])
    for key, frame in (("arm1", "arm1_8"), ("arm2", "arm2_8")):
        home = robot.frame_placement(frame, q)
        np.testing.assert_allclose(tg[key].translation, home.translation)
        np.testing.assert_allclose(tc[key].translation - home.translation, [0.40, 0.0, 0.0], atol=1e-12)
        np.testing.assert_allclose(tc[key].rotation, home.rotation)
    # the rim points, fixed in the wheel links, are the contact points at home
    np.testing.assert_allclose(_held_points(robot, q, "rim"), tg["contacts"], atol=1e-12)
    np.testing.assert_allclose(peers.contact_frame_targets(robot, "centre"),
                               tg["contacts"] + [0.0, 0.0, robot.wheel_radius], atol=1e-12)


def test_available_peers():
    status = peers.available_peers()
    assert set(status) == set(peers.PEERS) == {"placo", "pink+daqp", "mink+daqp"}
    assert status["placo"] is None  # a hard dependency
    for reason in status.values():
        assert reason is None or "pip install" in reason


@pytest.mark.parametrize("contact", peers.CONTACTS)
@pytest.mark.parametrize("name", list(peers.PEERS))
def test_peer_reference_tick(robot, name, contact):
    _require(name)
    peer = peers.PEERS[name](robot, False, contact=contact)
    assert peer.name == name
    held0 = peers.contact_frame_targets(robot, contact)
    z0 = peer.targets["pelvis_z0"]
    alpha = 1.0 if name == "placo" else peers.K_TASK * peer.dt
    z_filter, held_err, z_err = z0, 0.0, 0.0
    for k in range(TICKS):
        t = k * peer.dt
        r = peers.pelvis_height(z0, t)
        z_filter += alpha * (r - z_filter)
        q = peer.step(t)
        assert q.shape == (robot.nq,) and np.all(np.isfinite(q))
        held_err = max(held_err, float(np.linalg.norm(_held_points(robot, q, contact) - held0, axis=1).max()))
        z = robot.frame_position("pelvis", q)[2]
        z_err = max(z_err, abs(z - (r if name == "placo" else z_filter)))
    assert held_err < HELD_TOL
    assert z_err < (PLACO_Z_TOL if name == "placo" else FILTER_TOL)
    # the pelvis has actually moved (0.05·sin(2π·0.5·0.2 s) ≈ 29 mm): not a frozen robot
    assert robot.frame_position("pelvis", q)[2] - z0 > 0.01
    if contact == "centre":  # wbqp's own contact points (centre − r·z) are then held too
        np.testing.assert_allclose(robot.contact_points(q), peer.targets["contacts"], atol=HELD_TOL)
    assert abs(float(np.linalg.norm(q[3:7])) - 1.0) < 1e-9  # a unit base quaternion (x, y, z, w)


def test_pink_and_mink_agree(robot):
    for name in ("pink+daqp", "mink+daqp"):
        _require(name)
    pink, mink = peers.PinkTick(robot, False), peers.MinkTick(robot, False)
    for k in range(TICKS):
        qa, qb = pink.step(k * pink.dt), mink.step(k * mink.dt)
    assert np.abs(robot.difference(qa, qb)).max() < 1e-6
