"""wbqp.viewer.replay: a results folder in the viewer, its time slider, play and pause, speed and modes."""

from __future__ import annotations

import numpy as np
import pytest
from tests.viewer_helpers import circle_run
from wbqp.errors import InvalidInput
from wbqp.viewer.replay import Replay


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """A 1 s CoM circle of 10 cm at a turn a second (the CoM moves visibly), in two modes."""
    return circle_run(tmp_path_factory.mktemp("replay"), radius=0.1, period=1.0, duration=1.0)[1]


def _pelvis(replay) -> np.ndarray:
    names = [replay.viewer.geometry.body_names[b] for b in replay.viewer.geometry.bodies]
    return np.array(replay.viewer._frames[names.index("pelvis")].position)


def test_slider_play_pause_and_speed(results):
    replay = Replay(results)
    try:
        tr = replay.trajectory
        assert replay.slider.max == pytest.approx(tr.duration) and replay.mode_choice.options == ("kinematic", "with_centralised")
        k = replay.show(0.5)
        assert tr.t[k] <= 0.5 < tr.t[k] + 0.011 and np.allclose(_pelvis(replay), tr.q[k, :3])
        assert f"t = {tr.t[k]:.3f} s" in replay.status.content and "| com |" in replay.status.content
        replay.slider.value = 0.8  # as the page moves it
        assert replay.time == pytest.approx(0.8) and np.allclose(_pelvis(replay), tr.q[tr.index(0.8), :3])
        replay.toggle()  # pause
        assert not replay.playing and replay.play_button.label == "play"
        replay.run(duration=0.2)
        assert replay.time == pytest.approx(0.8)  # paused: time stands
        replay.speed_choice.value = "0.25"
        replay.toggle()
        replay.run(duration=0.4)
        assert 0.8 + 0.05 < replay.time < 0.8 + 0.15  # about 0.4 s × 0.25
        replay.run(duration=1.0)  # to the end: it stops there
        assert replay.time == pytest.approx(tr.duration) and not replay.playing
        replay.toggle()
        assert replay.playing and replay.time == 0.0  # play at the end starts again
    finally:
        replay.close()


def test_modes_switch_and_the_circle_is_seen(results):
    replay = Replay(results)
    try:
        replay.mode_choice.value = "with_centralised"
        assert replay.trajectory.mode == "with_centralised"
        coms = [replay.viewer._markers["/markers/com"].position.copy() for t in (0.0, 0.25, 0.5) if replay.show(t) >= 0]
        assert np.linalg.norm(coms[1] - coms[0]) > 0.05 and np.linalg.norm(coms[2] - coms[0]) > 0.1  # a 10 cm circle
        assert "/targets/pelvis" in replay.viewer._markers and "/targets/com_target" in replay.viewer._markers
        assert "/markers/support_polygon" in replay.viewer._markers
    finally:
        replay.close()


def test_a_results_folder_without_a_trajectory_is_refused(tmp_path):
    with pytest.raises(InvalidInput, match="no trajectory file"):
        Replay(tmp_path)
