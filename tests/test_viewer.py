"""wbqp.viewer: the geometry, the Viewer's markers, the panel's controls and a drag, the live loop (no browser here:
tests/test_viewer_browser.py loads the page in chromium)."""

from __future__ import annotations

import time

import numpy as np
import pinocchio as pin
import pytest

import wbqp
from tests.viewer_helpers import drag, tick, wait_for
from wbqp.errors import InvalidInput

from wbqp.viewer.geometry import RobotGeometry
from wbqp.viewer.live import LiveLoop
from wbqp.viewer.viewer import Viewer


@pytest.fixture
def reach():
    """centauro_reach: its robot, stack, controller and an attached viewer (closed after)."""
    stack = wbqp.load_stack("centauro_reach")
    ctrl = wbqp.IKController(stack.robot, stack)
    viewer = Viewer(stack.robot)
    panel = viewer.attach(ctrl)
    yield stack.robot, stack, ctrl, viewer, panel
    viewer.close()


def _body_poses_match_pinocchio(robot, geometry, q) -> float:
    """The worst distance [m] between a drawn body's origin and pinocchio's frame of the same name."""
    pos, _ = geometry.poses(q)
    worst, n = 0.0, 0
    for (b, p) in zip(geometry.bodies, pos):
        name = geometry.body_names[b]
        if robot.model.existFrame(name):
            worst = max(worst, float(np.linalg.norm(p - robot.frame_placement(name, q).translation)))
            n += 1
    assert n >= 10, f"only {n} drawn bodies are pinocchio frames"
    return worst


def test_centauro_geometry_follows_pinocchio_by_joint_name():
    robot = wbqp.load_robot("centauro")
    geometry = RobotGeometry(robot)
    kinds = {len(g.vertices) for g in geometry.geoms}
    assert len(geometry.geoms) >= 60 and len(kinds) > 1  # capsules, boxes and wheel cylinders
    q = pin.integrate(robot.model, robot.home(), np.random.default_rng(3).uniform(-0.3, 0.3, robot.nv))
    assert _body_poses_match_pinocchio(robot, geometry, q) < 1e-9


def test_urdf_robot_draws_its_visual_meshes():
    robot = wbqp.load_robot("package://example-robot-data/robots/talos_data/robots/talos_reduced.urdf")
    geometry = RobotGeometry(robot)
    meshes = [g for g in geometry.geoms if len(g.faces) > 100]
    assert len(meshes) >= 40, "Talos's STL visuals are drawn"
    m = geometry.model
    drawn = {g.name for g in geometry.geoms}
    collision_only = [m.geom(i).name for i in range(m.ngeom) if m.geom_contype[i] and m.geom(i).name in drawn]
    assert not collision_only, f"a link with visuals draws them only, not its collision geoms: {collision_only[:5]}"
    q = pin.integrate(robot.model, robot.home(), np.random.default_rng(4).uniform(-0.2, 0.2, robot.nv))
    assert _body_poses_match_pinocchio(robot, geometry, q) < 1e-9


def test_display_and_markers():
    robot = wbqp.load_robot("centauro")
    with Viewer(robot) as viewer:
        assert viewer.url.startswith("http://127.0.0.1:")
        q = robot.home()
        q[0] += 0.5
        viewer.display(q)
        names = [viewer.geometry.body_names[b] for b in viewer.geometry.bodies]
        base = viewer._frames[names.index("pelvis")]
        assert np.allclose(base.position, q[:3])
        target = viewer.show_target("hand", pin.SE3(pin.rpy.rpyToMatrix(0, 0, 0.5), np.array([0.5, 0.2, 1.0])))
        assert np.allclose(target.position, [0.5, 0.2, 1.0])
        sphere = viewer.show_target("point", np.array([0.1, 0.2, 0.3]))
        assert np.allclose(sphere.position, [0.1, 0.2, 0.3])
        poly = viewer.show_polygon(robot.support_polygon(q))
        assert poly.points.shape == (4, 2, 3)  # four edges, closed
        viewer.show_points("contacts", robot.contact_points(q))
        viewer.show_com(robot.com(q), target=robot.com(q) + [0.05, 0, 0])
        assert np.allclose(viewer._markers["/markers/com"].position, robot.com(q))
        with pytest.raises(InvalidInput, match="shape"):
            viewer.show_target("bad", np.zeros(5))
        with pytest.raises(InvalidInput, match=r"\(k, 3\)"):
            viewer.show_points("bad", [[0.0, np.nan, 0.0]])
        with pytest.raises(InvalidInput, match="q"):
            viewer.display(np.zeros(3))
        with pytest.raises(InvalidInput, match=rf"shape \({robot.nq},\)"):
            viewer.update(np.zeros(3))
        assert viewer.url in viewer._repr_html_()


def test_bad_viewer_arguments():
    robot = wbqp.load_robot("centauro")
    with pytest.raises(InvalidInput, match="rate_hz"):
        Viewer(robot, rate_hz=0)
    stack = wbqp.load_stack("panda_reach")
    with Viewer(robot) as viewer:
        with pytest.raises(InvalidInput, match="controller's robot"):
            viewer.attach(wbqp.IKController(stack.robot, stack))


def test_drag_moves_the_target_and_the_ik_follows_within_its_time_constant(reach):
    robot, stack, ctrl, viewer, panel = reach
    q = tick(ctrl, viewer, robot.home(), 20)
    gizmo = wait_for(lambda: panel.gizmos.get("left_hand"), what="the left hand's gizmo")
    assert set(panel.gizmos) == {"pelvis", "left_hand", "right_hand"}
    hand = stack.task("left_hand")
    start = np.array(gizmo.position)
    assert np.allclose(start, robot.frame_position("ball1_tip", q), atol=1e-9)  # held where it started
    row = wait_for(lambda: _row(panel, "left_hand"), what="the status table")
    assert "position 0 m" in row

    goal = start + [0.06, -0.03, 0.04]
    drag(viewer, gizmo, goal)
    wait_for(lambda: len(panel._pending) == 3, what="the drag's three changes (start, update, end)")
    q = tick(ctrl, viewer, q, 1)  # applied before this tick, in the loop's thread
    assert np.allclose(hand.p_des, goal)
    e0 = np.linalg.norm(robot.frame_position("ball1_tip", q) - goal)
    tau = round(1.0 / (hand.gain * ctrl.dt))  # the time constant 1/K [ticks]
    q = tick(ctrl, viewer, q, tau - 1)
    e1 = np.linalg.norm(robot.frame_position("ball1_tip", q) - goal)
    assert 0.3 < e1 / e0 < 0.42  # e^-1 = 0.37 after one time constant
    time.sleep(0.3)  # the drawing thread shows the newest table
    wait_for(lambda: "position 0 m" not in (_row(panel, "left_hand") or "position 0 m"), what="the panel's new error")
    q = tick(ctrl, viewer, q, 4 * tau)
    assert np.linalg.norm(robot.frame_position("ball1_tip", q) - goal) < 0.01 * e0


def test_out_of_reach_the_hand_gives_way_and_the_contacts_and_com_stay(reach):
    robot, stack, ctrl, viewer, panel = reach
    q0 = robot.home()
    com0, wheels0 = robot.com(q0), robot.contact_points(q0)
    q = tick(ctrl, viewer, q0, 10)
    gizmo = wait_for(lambda: panel.gizmos.get("left_hand"), what="the left hand's gizmo")
    goal = np.array(gizmo.position) + [1.0, 0.3, 0.2]  # a metre beyond the arm's reach
    drag(viewer, gizmo, goal)
    wait_for(lambda: len(panel._pending) == 3, what="the drag's changes")
    q = tick(ctrl, viewer, q, 3000)
    assert np.linalg.norm(robot.frame_position("ball1_tip", q) - goal) > 0.3  # the hand gives way
    assert np.linalg.norm(robot.com(q) - com0) < 1e-6
    assert np.abs(robot.contact_points(q) - wheels0).max() < 1e-6


def test_term_controls_go_through_the_online_change_api(reach):
    robot, stack, ctrl, viewer, panel = reach
    q = tick(ctrl, viewer, robot.home(), 5)
    posture = stack.task("posture")
    slider = panel.controls["posture"]["gain"]
    assert slider.max == pytest.approx(20.0) and slider.value == pytest.approx(2.0)
    assert "gain" not in panel.controls["velocity_limits"]  # no gain to set
    slider.value = 7.5  # as the page sets it: viser runs the callback
    box = panel.controls["right_hand"]["active"]
    box.value = False
    wait_for(lambda: len(panel._pending) == 2, what="the two changes")
    assert posture.gain == 2.0 and stack.task("right_hand").active  # nothing changes between ticks
    q = tick(ctrl, viewer, q, 1)
    assert posture.gain == 7.5 and not stack.task("right_hand").active
    assert "right_hand" not in [t.name for t in ctrl.report().terms]
    panel.queue(lambda: setattr(posture, "gain", -1.0), "posture.gain = -1")  # refused: the loop goes on
    tick(ctrl, viewer, q, 1)
    assert posture.gain == 7.5 and "posture.gain = -1" in panel.errors[-1]


def test_live_loop_keeps_real_time_with_the_viewer_attached(reach):
    robot, stack, ctrl, viewer, panel = reach
    stats = LiveLoop(ctrl, viewer=viewer).run(0.5)
    assert stats.ticks == 500 and ctrl.t == pytest.approx(0.499)
    assert stats.wall >= 0.499 - 1e-3  # paced to real time: 500 ticks of 1 ms take at least 0.499 s
    assert stats.wall < 10.0  # and do not hang (the speed itself: benchmarks/viewer_tick.py)
    assert np.isfinite(stats.work).all() and "Hz" in stats.summary()
    with pytest.raises(InvalidInput, match="duration"):
        LiveLoop(ctrl).run(-1.0)


def test_live_loop_stops_from_another_thread():
    stack = wbqp.load_stack("centauro_balance")
    loop = LiveLoop(wbqp.IKController(stack.robot, stack), realtime=True)
    loop.start()
    time.sleep(0.2)
    stats = loop.stop()
    assert stats.ticks > 50 and stats.resyncs == 0


def test_the_same_page_changes_give_the_same_commands(reach):
    """Determinism: the page's changes land between ticks, so a run is the ticks and the changes, nothing else."""
    robot, stack, ctrl, viewer, panel = reach

    def run(ctrl, viewer, panel):
        q = tick(ctrl, viewer, robot.home(), 10)
        panel.move_target("left_hand", robot.frame_position("ball1_tip", q) + [0.05, 0, 0], (1, 0, 0, 0))
        return tick(ctrl, viewer, q, 200)

    first = run(ctrl, viewer, panel)
    stack2 = wbqp.load_stack("centauro_reach", robot)
    ctrl2 = wbqp.IKController(robot, stack2)
    with Viewer(robot) as viewer2:
        second = run(ctrl2, viewer2, viewer2.attach(ctrl2))
    assert np.array_equal(first, second)


def _row(panel, name: str) -> str | None:
    return next((line for line in panel.status.content.splitlines() if line.startswith(f"| {name} |")), None)
