"""wbqp.viewer.video through the command line: `wbqp run FILE --video`, `wbqp view RESULTS --video`, read back by imageio.

MuJoCo renders offscreen only with EGL chosen before it is imported: the commands run in fresh processes."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
import yaml

from wbqp.viewer.video import frame_times

ENV = {**os.environ, "MUJOCO_GL": "egl"}


def _wbqp(*args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "wbqp.cli", *args], capture_output=True, text=True, env=ENV,
                          check=False, timeout=600)


def _read(path):
    import imageio.v2 as imageio

    reader = imageio.get_reader(path)
    try:
        frames = [np.asarray(f) for f in reader]
    finally:
        reader.close()
    return frames


def test_run_with_video_writes_a_playable_file_per_mode(tmp_path):
    scenario = tmp_path / "circle.yaml"
    scenario.write_text(yaml.safe_dump({"scenario": "com_circle", "stack": "centauro_balance", "radius": 0.05,
                                        "period": 2.0, "duration": 0.6, "modes": ["kinematic", "with_centralised"]}))
    out = _wbqp("run", str(scenario), "--out", str(tmp_path / "results"), "--video", str(tmp_path / "run.mp4"))
    assert out.returncode == 0, out.stderr[-3000:]
    n = len(frame_times(0.599, 30.0))
    assert n == 18
    for mode in ("kinematic", "with_centralised"):
        path = tmp_path / f"run_{mode}.mp4"
        assert f"video of {mode}: {path}" in out.stdout
        frames = _read(path)
        assert len(frames) == n and frames[0].shape == (480, 640, 3)
        assert frames[0].std() > 5.0  # a picture, not a blank frame
    # the same results folder, rendered again: a GIF of one mode, at another rate
    out = _wbqp("view", str(tmp_path / "results"), "--video", str(tmp_path / "again.gif"), "--mode", "kinematic",
                "--fps", "10")
    assert out.returncode == 0, out.stderr[-3000:]
    frames = _read(tmp_path / "again.gif")
    assert len(frames) == len(frame_times(0.599, 10.0)) == 6 and frames[0].shape[:2] == (480, 640)


def test_video_errors_are_specific(tmp_path):
    out = _wbqp("view", "centauro_balance", "--video", str(tmp_path / "x.mp4"))
    assert out.returncode == 2 and "--video renders a recorded run" in out.stderr
    out = _wbqp("view", str(tmp_path), "--video", str(tmp_path / "x.mp4"))
    assert out.returncode == 2 and "no trajectory file" in out.stderr


@pytest.mark.parametrize("suffix, match", [(".avi", "as .mp4 or .gif")])
def test_video_suffix(tmp_path, suffix, match):
    import wbqp
    from wbqp.errors import InvalidInput
    from wbqp.scenarios.trajectory import Trajectory
    from wbqp.viewer.video import write_video

    robot = wbqp.load_robot("centauro")
    tr = Trajectory("m", np.array([0.0]), robot.home()[None], robot.home()[None])
    with pytest.raises(InvalidInput, match=match):
        write_video(tr, robot, tmp_path / f"x{suffix}")
