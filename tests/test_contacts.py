"""Contacts on any frame (wbqp/contacts.py, PointContact, SurfaceContact): a humanoid's soles and a
quadruped's feet, their support polygon, and gravity compensation on them.

The robots are example-robot-data's (the ``robots`` extra): Talos and Solo12.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial import ConvexHull

import wbqp
from benchmarks import urdf_robots
from wbqp.constraints import CoMSupportPolygon, JointPositionLimits, JointVelocityLimits, PointContact, SurfaceContact
from wbqp.control import gravity_compensation
from wbqp.tasks import CoM, Posture

P = "package://example-robot-data/robots/"
SOLES = ("left_sole_link", "right_sole_link")
FEET = ("FL_FOOT", "FR_FOOT", "HL_FOOT", "HR_FOOT")


def talos():
    robot = wbqp.load_robot(P + "talos_data/robots/talos_reduced.urdf", srdf=P + "talos_data/srdf/talos.srdf",
                            home="half_sitting", ground=list(SOLES))
    robot.add_contact("left_foot", "left_sole_link", length=0.21, width=0.13)
    robot.add_contact("right_foot", "right_sole_link", length=0.21, width=0.13)
    return robot


def solo():
    robot = wbqp.load_robot(P + "solo_description/robots/solo12.urdf", srdf=P + "solo_description/srdf/solo.srdf",
                            home="standing", ground=list(FEET))
    for f in FEET:
        robot.add_contact(f.lower(), f)
    return robot


@pytest.fixture(scope="module")
def humanoid():
    return talos()


def test_the_support_polygon_of_a_standing_humanoid_is_the_hull_of_its_soles(humanoid):
    q = humanoid.home()
    corners = []
    for sole in SOLES:
        M = humanoid.frame_placement(sole, q)
        for x in (-0.105, 0.105):
            for y in (-0.065, 0.065):
                corners.append((M.rotation @ [x, y, 0.0] + M.translation)[:2])
    corners = np.array(corners)
    expected = corners[ConvexHull(corners).vertices]
    poly = humanoid.support_polygon(q)
    assert poly.shape == (4, 2)  # the outer corners of two parallel soles
    assert {tuple(np.round(p, 12)) for p in poly} == {tuple(np.round(p, 12)) for p in expected}
    # one sole only
    one = humanoid.support_polygon(q, contacts=["left_foot"])
    assert np.allclose(np.sort(one, axis=0), np.sort(corners[:4], axis=0), atol=1e-12)


def test_a_robot_without_contacts_has_no_support_polygon():
    bare = wbqp.load_robot(P + "talos_data/robots/talos_reduced.urdf")
    with pytest.raises(wbqp.InvalidInput, match="has no contacts to make a support polygon of: declare its feet"):
        bare.support_polygon(bare.home())


def test_a_robot_contact_is_declared_once_and_named_in_errors(humanoid):
    with pytest.raises(wbqp.InvalidInput, match="has a contact 'left_foot' already"):
        humanoid.add_contact("left_foot", "left_sole_link")
    with pytest.raises(wbqp.InvalidInput, match="has no contact 'lefft_foot'.*left_foot"):
        humanoid.support_polygon(humanoid.home(), contacts=["lefft_foot"])
    with pytest.raises(wbqp.FrameNotFound, match="left_sole_link"):
        SurfaceContact(humanoid, "left_sole_lnk", length=0.2, width=0.1)
    with pytest.raises(wbqp.InvalidInput, match="needs 'length' and 'width'"):
        SurfaceContact(humanoid, "left_sole_link")
    with pytest.raises(wbqp.InvalidInput, match="its geometry comes from there"):
        SurfaceContact(humanoid, "left_foot", length=0.3, width=0.1)
    with pytest.raises(wbqp.InvalidInput, match="is a surface: use SurfaceContact"):
        PointContact(humanoid, "left_foot")
    with pytest.raises(wbqp.InvalidInput, match="at least 3 corners not on one line"):
        SurfaceContact(humanoid, "left_sole_link", points=[[0, 0], [0.1, 0], [0.2, 0]])
    with pytest.raises(wbqp.InvalidInput, match="length and width must be > 0"):
        SurfaceContact(humanoid, "left_sole_link", length=0.2, width=0.0)


def test_a_surface_contact_holds_its_sole_and_reanchors_when_it_lands_again(humanoid):
    q = humanoid.home()
    foot = SurfaceContact(humanoid, "left_foot")
    assert foot.dim == 6 and foot.row_labels() == ["x", "y", "z", "rx", "ry", "rz"]
    humanoid.update(q)
    foot.compute(1e-3)
    assert np.allclose(foot.p_des, humanoid.frame_position("left_sole_link", q))
    assert np.abs(foot.b).max() < 1e-15  # anchored where it is: nothing to correct (round-off of R_refᵀR)
    # lift it (inactive), move the robot, land it: it holds where it landed
    foot.active = False
    q2 = humanoid.integrate(q, np.r_[0.02, 0.01, 0.0, np.zeros(humanoid.nv - 3)])
    foot.active = True
    humanoid.update(q2)
    foot.compute(1e-3)
    assert np.allclose(foot.p_des, humanoid.frame_position("left_sole_link", q2), atol=1e-15)
    assert np.abs(foot.b).max() < 1e-12
    # an explicit anchor, and no feed-forward
    foot.set_target(humanoid.frame_position("left_sole_link", q2) + [0.0, 0.0, 0.01])
    foot.compute(1e-3)
    assert np.allclose(foot.b[:3], [0.0, 0.0, foot.gain * 0.01], atol=1e-12)
    with pytest.raises(wbqp.InvalidInput, match="a contact target has no feed-forward velocity"):
        foot.set_target(np.zeros(3), np.zeros(6))


def test_a_point_contact_holds_its_point_in_the_frame(humanoid):
    q = humanoid.home()
    toe = PointContact(humanoid, "left_sole_link", name="toe", point=(0.1, 0.0, 0.0))
    assert toe.dim == 3 and toe.geometry.points.shape == (1, 3)
    humanoid.update(q)
    toe.compute(1e-3)
    M = humanoid.frame_placement("left_sole_link", q)
    assert np.allclose(toe.p_des, M.rotation @ [0.1, 0.0, 0.0] + M.translation, atol=1e-15)
    # its rows are the point's Jacobian: J q̇ is the point's velocity
    J = humanoid.frame_jacobian("left_sole_link", q)
    r = M.rotation @ [0.1, 0.0, 0.0]
    assert np.allclose(toe.A, J[:3] - pin.skew(r) @ J[3:], atol=1e-12)


def test_the_polygon_constraint_follows_the_active_contacts(humanoid):
    q = humanoid.home()
    lf, rf = SurfaceContact(humanoid, "left_foot"), SurfaceContact(humanoid, "right_foot")
    poly = CoMSupportPolygon(humanoid, margin=0.0)
    stack = wbqp.Stack([[CoM(humanoid)]], constraints=[lf, rf, poly])
    ctl = wbqp.IKController(humanoid, stack, dt=1e-3)
    ctl.step(q)
    assert len(poly.value) == 4  # both soles' hull: 4 outer corners
    both = poly.polygon()
    lf.active = False
    ctl.step(q)
    one = poly.polygon()
    assert len(one) == 4 and np.all(one[:, 1] < 0.0) and not np.allclose(np.sort(one, 0), np.sort(both, 0))
    # the CoM, between the feet, is outside the right sole alone: its bound is violated
    assert poly.value.max() > 0.0
    lf.active = True
    ctl.step(q)
    assert np.allclose(np.sort(poly.polygon(), 0), np.sort(both, 0), atol=1e-9)


def test_gravity_compensation_on_soles_and_feet():
    for robot, names in ((talos(), ["left_foot", "right_foot"]), (solo(), [f.lower() for f in FEET])):
        q = robot.home()
        for method in ("qr", "force-distribution"):
            g = gravity_compensation(robot, q, names, method=method)
            assert g.admissible, (robot.name, method)
            # the contact forces carry the weight
            assert abs(g.forces.reshape(-1, 3)[:, 2].sum() - robot.total_mass * 9.81) < 1e-6 * robot.total_mass
        terms = [PointContact(robot, n) if robot.name == "solo" else SurfaceContact(robot, n) for n in names]
        same = gravity_compensation(robot, q, terms)
        assert np.allclose(same.tau, gravity_compensation(robot, q, names).tau, atol=1e-12)


@pytest.mark.parametrize("make", [talos, solo], ids=["talos", "solo12"])
def test_a_com_circle_keeps_the_feet_and_the_limits(make):
    robot = make()
    kind = SurfaceContact if robot.name == "talos" else PointContact
    contacts = [kind(robot, n, gain=100.0) for n in robot.contacts]
    stack = wbqp.Stack([[CoM(robot, gain=20.0)], [Posture(robot, gain=2.0)]],
                       constraints=[*contacts, CoMSupportPolygon(robot, margin=0.01), JointPositionLimits(robot),
                                    JointVelocityLimits(robot)])
    rms, drift, viol = urdf_robots.com_circle(stack)  # 3 cm in 2 s at 1 kHz
    assert rms < 1e-4, rms
    assert drift < 1e-5, drift
    assert viol < 1e-7, viol


def test_a_polygon_left_with_fewer_than_three_points_says_so(humanoid):
    lf = SurfaceContact(humanoid, "left_foot")
    poly = CoMSupportPolygon(humanoid, contacts=["left_foot"])
    ctl = wbqp.IKController(humanoid, wbqp.Stack([[CoM(humanoid)]], constraints=[lf, poly]))
    ctl.step(humanoid.home())
    lf.active = False  # its only contact lifted: no points left (this crashed the hull once)
    with pytest.raises(wbqp.InvalidInput, match="fewer than 3 contact points, there is no support polygon"):
        ctl.step(humanoid.home())
    with pytest.raises(wbqp.InvalidInput, match="contacts are PointContact or SurfaceContact terms, got CoM"):
        wbqp.IKController(humanoid, wbqp.Stack([[CoM(humanoid)]], constraints=[
            SurfaceContact(humanoid, "left_foot"), CoMSupportPolygon(humanoid, name="bad", contacts=["com"])])).step(humanoid.home())


# ---------------------------------------------------------------------- the shipped stack files


@pytest.mark.parametrize("name", ["talos_balance", "solo12_balance"])
def test_the_shipped_legged_stacks_track_a_com_circle_on_their_contacts(name):
    """The issue's acceptance: a 3 cm CoM circle over 2 s at 1 kHz keeps the feet within 1e-5 m, the
    CoM RMS within 1e-4 m and the joints within their limits (1e-7)."""
    stack = wbqp.load_stack(name)
    assert len(urdf_robots.contacts(stack)) == (2 if name.startswith("talos") else 4)
    rms, drift, viol = urdf_robots.com_circle(stack)
    assert rms < 1e-4, rms
    assert drift < 1e-5, drift
    assert viol < 1e-7, viol


@pytest.mark.parametrize("name, task, offset", [("talos_balance", "left_hand", [1.0, 0.0, 0.0]),
                                                ("solo12_balance", "base", [0.0, 0.3, 0.2])])
def test_an_out_of_reach_target_below_leaves_the_com_where_it_is(name, task, offset):
    moved, _, distance = urdf_robots.out_of_reach(wbqp.load_stack(name), task, offset)  # 1.5 s at 1 kHz
    assert distance > 0.05  # out of reach: the target is not met
    assert moved < 1e-5, moved
