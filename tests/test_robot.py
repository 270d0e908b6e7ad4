"""RobotModel: the acceptance figures, contact points and Jacobians, name maps and errors."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import wbqp
from wbqp import FrameNotFound, InvalidInput, JointNotFound, RobotNotFound, WbqpError

TILTED = (0.2, -0.3, 0.93)


def test_acceptance_figures(robot):
    assert (robot.nq, robot.nv) == (50, 45)
    assert len(robot.actuated_joint_names) == 39
    assert round(robot.total_mass, 2) == 113.66
    assert robot.wheel_frames == ["wheel_1", "wheel_2", "wheel_3", "wheel_4"]


def test_home_contacts_on_the_ground(robot):
    q = robot.home()
    assert abs(q[2] - 0.71885) < 5e-6  # the facts sheet's figure, 5 decimals
    np.testing.assert_allclose(robot.contact_points(q)[:, 2], 0.0, atol=1e-9)
    np.testing.assert_allclose(np.abs(robot.support_polygon(q)), [[0.34942, 0.34977]] * 4, atol=1e-5)
    np.testing.assert_allclose(robot.com(q), [0.0946, 0.0014, 0.6997], atol=1e-4)


def _fd(fun, robot, q, eps=1e-6):
    """Central finite differences of fun(q) along each tangent direction: (m, nv)."""
    cols = []
    for i in range(robot.nv):
        dv = np.zeros(robot.nv)
        dv[i] = eps
        cols.append((fun(pin.integrate(robot.model, q, dv)) - fun(pin.integrate(robot.model, q, -dv))) / (2 * eps))
    return np.array(cols).T


@pytest.mark.parametrize("normal", [(0.0, 0.0, 1.0), TILTED])
def test_contact_jacobian_is_the_rim_material_point(robot, rng, normal):
    for _ in range(8):
        q = robot.random_configuration(rng)
        for w in robot.wheel_frames:
            p_c = robot.contact_point(q, w, normal)
            rim_local = robot.frame_placement(w, q).actInv(p_c)  # the material point, in the wheel frame
            J = robot.contact_jacobian(q, w, normal)
            J_fd = _fd(lambda x: robot.frame_placement(w, x).act(rim_local), robot, q)
            np.testing.assert_allclose(J, J_fd, atol=1e-6)


@pytest.mark.parametrize("normal", [(0.0, 0.0, 1.0), TILTED])
def test_contact_point_is_centre_minus_r_n(robot, rng, normal):
    q = robot.random_configuration(rng)
    n = np.asarray(normal) / np.linalg.norm(normal)
    for w in robot.wheel_frames:
        np.testing.assert_allclose(robot.contact_point(q, w, normal), robot.wheel_centre(q, w) - 0.078 * n, atol=1e-15)
        # the geometric contact point moves with the wheel centre (spin column zero)
        J_fd = _fd(lambda x: robot.contact_point(x, w, normal), robot, q)
        np.testing.assert_allclose(J_fd, robot.frame_jacobian(w, q)[:3], atol=1e-6)


def test_contact_jacobian_vanishing_ankle_yaw_column_at_home(robot):
    """Report eq. 26: with the steering axis through the contact point its column is zero.

    The home figures have 6 significant digits, which leave the ankle-yaw axis about
    4e-6 rad off vertical: the column is then ~0.078 m x 4e-6 = 3e-7 m/rad, not exactly 0.
    Tilting the leg (knee +0.3 rad) makes it large.
    """
    q = robot.home()
    for w in robot.wheels:
        col = robot.contact_jacobian(q, w.wheel)[:, robot.v_index(w.steering_joint)]
        assert np.linalg.norm(col) < 1e-6
        q_tilted = q.copy()
        q_tilted[robot.q_index(f"knee_pitch_{w.leg}")] += 0.3
        col = robot.contact_jacobian(q_tilted, w.wheel)[:, robot.v_index(w.steering_joint)]
        assert np.linalg.norm(col) > 1e-2


def test_com_jacobian_fd(robot, rng):
    q = robot.random_configuration(rng)
    np.testing.assert_allclose(robot.com_jacobian(q), _fd(lambda x: robot.com(x), robot, q), atol=1e-6)


@pytest.mark.parametrize("reference", ["world", "local"])
def test_frame_jacobian_fd(robot, rng, reference):
    q = robot.random_configuration(rng)
    frame = "arm1_8"
    J = robot.frame_jacobian(frame, q, reference)
    M0 = robot.frame_placement(frame, q)
    R = M0.rotation if reference == "local" else np.eye(3)  # the axes the Jacobian is expressed in

    def rel(x):  # origin displacement and rotation vector of the frame, in those axes
        M = robot.frame_placement(frame, x)
        rotvec_world = M0.rotation @ pin.log3(M0.rotation.T @ M.rotation)
        return np.concatenate([R.T @ (M.translation - M0.translation), R.T @ rotvec_world])

    np.testing.assert_allclose(J, _fd(rel, robot, q), atol=1e-6)


def test_update_cache_follows_in_place_changes(robot):
    q = robot.home()
    p0 = robot.frame_position("wheel_1", q)
    q[2] += 0.1  # the same array, modified in place
    np.testing.assert_allclose(robot.frame_position("wheel_1", q) - p0, [0, 0, 0.1], atol=1e-12)


def test_integrate_difference_roundtrip(robot, rng):
    q0, q1 = robot.random_configuration(rng), robot.random_configuration(rng)
    v = robot.difference(q0, q1)
    q = robot.integrate(q0, v, 1.0)
    np.testing.assert_allclose(robot.difference(q, q1), 0.0, atol=1e-9)
    np.testing.assert_allclose(robot.integrate(q0, v / 0.002, 0.002), q, atol=1e-12)


def test_name_maps(robot):
    assert robot.q_index("j_wheel_1").stop - robot.q_index("j_wheel_1").start == 2
    assert robot.q_index("knee_pitch_1").stop - robot.q_index("knee_pitch_1").start == 1
    v_idx = [robot.v_index(n) for n in robot.actuated_joint_names]
    assert v_idx == list(robot.actuated_v_indices) == list(range(6, 45))
    assert robot.wheel(3).wheel == "wheel_3" and robot.wheel("wheel_2").leg == 2


def test_mujoco_map_roundtrip_and_velocities(robot, mj_model, rng):
    import mujoco

    jmap = robot.joint_map(mj_model)
    data = mujoco.MjData(mj_model)
    for _ in range(10):
        q = robot.random_configuration(rng)
        v = rng.normal(size=robot.nv)
        qpos, qvel = jmap.q_to_mujoco(q), jmap.v_to_mujoco(q, v)
        np.testing.assert_allclose(jmap.q_from_mujoco(qpos), q, atol=1e-12)
        np.testing.assert_allclose(jmap.v_from_mujoco(qpos, qvel), v, atol=1e-12)
        data.qpos[:], data.qvel[:] = qpos, qvel
        mujoco.mj_forward(mj_model, data)
        robot.update(q)
        for w in robot.wheel_frames + ["arm2_8"]:
            vel = np.zeros(6)  # MuJoCo: [angular; linear] in world axes
            mujoco.mj_objectVelocity(mj_model, data, mujoco.mjtObj.mjOBJ_XBODY, mj_model.body(w).id, vel, 0)
            J = robot.frame_jacobian(w)
            np.testing.assert_allclose(vel[3:], J[:3] @ v, atol=1e-9)
            np.testing.assert_allclose(vel[:3], J[3:] @ v, atol=1e-9)
    assert (jmap.actuator_index >= 0).all()


# ---------------------------------------------------------------------- bad input
def test_unknown_frame_lists_closest(robot):
    with pytest.raises(FrameNotFound) as err:
        robot.frame_position("wheel_5", robot.home())
    assert isinstance(err.value, WbqpError)
    assert "valid frames (closest first): wheel_" in str(err.value)


def test_unknown_joint_lists_closest(robot):
    with pytest.raises(JointNotFound, match="knee_pitch_"):
        robot.v_index("knee_pich_1")


def test_unknown_wheel(robot):
    with pytest.raises(FrameNotFound, match="wheel_1, wheel_2"):
        robot.contact_point(robot.home(), "arm1_8")
    with pytest.raises(FrameNotFound):
        robot.contact_point(robot.home(), 5)


def test_unknown_robot_lists_available():
    with pytest.raises(RobotNotFound, match="centauro"):
        wbqp.load_robot("centaur")


def test_missing_and_invalid_urdf(tmp_path):
    with pytest.raises(wbqp.DescriptionError, match="missing.urdf: URDF file not found"):
        wbqp.load_robot(tmp_path / "missing.urdf")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'></robot>")
    with pytest.raises(wbqp.DescriptionError, match="bad.urdf: not valid XML"):
        wbqp.load_robot(bad)


def test_generic_urdf_loads(reference_urdf):
    r = wbqp.load_robot(reference_urdf)
    assert r.nv == 45 and r.wheel_frames == []
    with pytest.raises(InvalidInput, match="no wheels"):
        r._radius()


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda r: r.update(np.zeros(3)), "q has shape"),
        (lambda r: r.update(np.full(50, np.nan)), "non-finite"),
        (lambda r: r.contact_point(r.home(), 1, normal=(0, 0, 0)), "zero vector"),
        (lambda r: r.contact_point(r.home(), 1, normal=(0, np.inf, 1)), "finite"),
        (lambda r: r.frame_jacobian("pelvis", r.home(), reference="body"), "reference must be"),
        (lambda r: r.integrate(r.home(), np.ones(44)), "v has shape"),
    ],
)
def test_bad_arguments(robot, call, message):
    with pytest.raises(InvalidInput, match=message):
        call(robot)


def test_fixed_base_model_keeps_home_posture():
    fixed = wbqp.load_robot("centauro", floating=False)
    assert (fixed.nq, fixed.nv, fixed.floating) == (43, 39, False)
    q = fixed.home()
    assert q[fixed.q_index("knee_pitch_1")][0] == pytest.approx(-1.55576)


def test_fixed_base_counts_the_root_link_in_mass_and_com(robot):
    """pinocchio leaves links welded to the universe out of its CoM; RobotModel counts them."""
    fixed = wbqp.load_robot("centauro", floating=False)
    assert fixed.total_mass == pytest.approx(robot.total_mass, rel=1e-12)
    q_float = robot.home()
    q_float[:7] = [0, 0, 0, 0, 0, 0, 1]  # the floating robot with its base at the fixed robot's origin
    q_fixed = q_float[7:]
    np.testing.assert_allclose(fixed.com(q_fixed), robot.com(q_float), atol=1e-12)
    np.testing.assert_allclose(fixed.com_jacobian(q_fixed), robot.com_jacobian(q_float)[:, 6:], atol=1e-12)


@pytest.mark.parametrize("make, fragment", [
    (lambda r: "abc", "got str"),
    (lambda r: {"a": 1.0}, "got dict"),
    (lambda r: np.ones(r.nq, dtype=complex), "array of complex128"),
    (lambda r: np.ones(r.nq, dtype=bool), "array of bool"),
    (lambda r: ["1"] * r.nq, "array of <U1"),
])
def test_a_configuration_must_be_real_numbers(robot, make, fragment):
    """Issue 13's API cases: strings, mappings, complex and boolean arrays were cast or leaked TypeError/ValueError."""
    q = make(robot)
    with pytest.raises(wbqp.InvalidInput, match=f"q must be {robot.nq} real numbers.*{fragment}"):
        robot.update(q)
    ctrl = wbqp.IKController(robot, wbqp.load_stack("bench_reference", robot))
    with pytest.raises(wbqp.InvalidInput, match=f"q must be {robot.nq} real numbers"):
        ctrl.step(q)


def test_integrate_and_random_configuration_refuse_what_they_cannot_use(robot):
    for dt in (np.nan, np.inf, -np.inf, "0.1", True):
        with pytest.raises(wbqp.InvalidInput, match="dt must be a finite number of seconds"):
            robot.integrate(robot.home(), np.zeros(robot.nv), dt)
    with pytest.raises(wbqp.InvalidInput, match="rng must be a numpy.random.Generator"):
        robot.random_configuration(None)
    for spread in (np.nan, np.inf, -1.0):
        with pytest.raises(wbqp.InvalidInput, match="spread must be a finite number"):
            robot.random_configuration(np.random.default_rng(0), spread=spread)


def _scaled(robot, q, joint, factor):
    """q with the unit block of ``joint`` (its quaternion or (cos, sin)) scaled by ``factor``."""
    q = q.copy()
    _, at, size = next(u for u in robot._units if u[0] == joint)
    q[at : at + size] *= factor
    return q, slice(at, at + size)


@pytest.mark.parametrize("joint", ["root_joint", "j_wheel_1"])
def test_unit_blocks_are_normalised_within_the_tolerance_and_refused_beyond(robot, joint):
    """Issue 13: a zero quaternion or wheel (cos, sin) was accepted, and q_next kept it."""
    tol = wbqp.robot.UNIT_TOLERANCE
    for factor in (0.0, 1e-10, 1 - 2 * tol, 1 + 2 * tol):
        q, _ = _scaled(robot, robot.home(), joint, factor)
        for call in (robot.update, lambda q: robot.difference(robot.home(), q)):
            with pytest.raises(wbqp.InvalidInput, match=f"joint '{joint}'.* must be 1 within {tol:g}"):
                call(q)
    q, block = _scaled(robot, robot.home(), joint, 1 + 0.5 * tol)
    robot.update(q)
    np.testing.assert_allclose(robot.q, robot.home(), atol=1e-15)
    assert abs(np.linalg.norm(robot.integrate(q, np.zeros(robot.nv))[block]) - 1.0) < 1e-15
    # the compiled tick applies the same rule: the same command as from the unit q, and a unit q_next
    stack = wbqp.load_stack("centauro_balance", robot)
    qdot, q_next = wbqp.IKController(robot, stack).step(q)
    ref, ref_next = wbqp.IKController(robot, wbqp.load_stack("centauro_balance", robot)).step(robot.home())
    np.testing.assert_allclose(qdot, ref, atol=1e-12)
    assert abs(np.linalg.norm(q_next[block]) - 1.0) < 1e-15
    ctrl = wbqp.IKController(robot, stack)
    with pytest.raises(wbqp.InvalidInput, match=f"joint '{joint}'"):
        ctrl.step(_scaled(robot, robot.home(), joint, 0.0)[0])
    assert not ctrl._ticked


def test_positions_beyond_the_bound_are_refused_by_joint(robot):
    q = robot.home()
    q[0] = 2 * wbqp.terms.MAX_POSITION  # the base 20 km from the origin
    with pytest.raises(wbqp.InvalidInput, match=r"q\[0\] \(joint 'root_joint'\) = 2e\+04 is beyond ±10000"):
        robot.update(q)
    with pytest.raises(wbqp.InvalidInput, match="root_joint"):
        wbqp.IKController(robot, wbqp.load_stack("centauro_balance", robot)).step(q)
