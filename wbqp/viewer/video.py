"""Videos of a recorded run: MuJoCo's offscreen renderer, encoded by imageio (MP4 with imageio-ffmpeg's ffmpeg, or GIF).

``wbqp run FILE --video run.mp4`` and ``wbqp view RESULTS_DIR --video run.mp4`` call
:func:`write_video` on the run's :class:`wbqp.scenarios.trajectory.Trajectory`.

* The scene is the robot's own MuJoCo scene (rigid joints; the series-elastic model's motors
  are not drawn), posed by the recorded configuration q (the measured one), joint by joint by
  name (:class:`wbqp.mujoco_map.JointMap`).
* Frame k shows the last sample at or before k/fps s: ``floor(duration·fps) + 1`` frames,
  duration the last sample's time [s].
* The camera looks at the floating base (x, y) at half the robot's height h at home (its highest
  body origin), from azimuth 135°, elevation −15°, at ``distance`` [m] (default 2.4·h, at
  least 1.5 m).
* A headlight (ambient 0.35, diffuse 0.55) moves with the camera, so that a robot that drives away
  from the scene's own lights stays lit.
* MP4: H.264 (libx264, yuv420p), so the width and height are rounded up to multiples of 16
  (``macro_block_size``); GIF: every frame at 1/fps s.

MuJoCo renders offscreen through EGL or OSMesa: ``MUJOCO_GL=egl`` must be set before mujoco is
first imported (``wbqp run`` and ``wbqp view`` set it). With another GL backend MuJoCo needs a
display, and this function raises :class:`wbqp.errors.InvalidInput` instead.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from ..errors import InvalidInput
from .geometry import robot_scene

log = logging.getLogger(__name__)

_BLOCK = 16  # H.264's macro-block size [pixels]


def frame_times(duration: float, fps: float) -> np.ndarray:
    """The frames' times [s]: 0, 1/fps, … up to ``duration``."""
    return np.arange(int(np.floor(duration * fps + 1e-9)) + 1) / fps


def write_video(trajectory, robot, path, *, fps: float = 30.0, width: int = 640, height: int = 480,
                distance: float | None = None, speed: float = 1.0) -> Path:
    """Render ``trajectory`` (a :class:`~wbqp.scenarios.trajectory.Trajectory`) of ``robot`` to ``path`` (.mp4 or .gif).

    ``speed`` > 1 plays faster than real time (frame k shows time k·speed/fps). Returns the path.
    """
    import imageio.v2 as imageio
    import mujoco

    path = Path(path)
    if path.suffix.lower() not in (".mp4", ".gif"):
        raise InvalidInput(f"{path}: a video is written as .mp4 or .gif")
    for name, value, low in (("fps", fps, 1.0), ("speed", speed, 1e-3)):
        if not (isinstance(value, (int, float)) and np.isfinite(value) and low <= value <= 240):
            raise InvalidInput(f"{name} must be a number in [{low:g}, 240], got {value!r}")
    if not all(isinstance(n, int) and 16 <= n <= 4096 for n in (width, height)):
        raise InvalidInput(f"width and height are whole numbers of pixels in [16, 4096], got {width!r}, {height!r}")
    if trajectory.q.shape[1:] != (robot.nq,) or not len(trajectory.t):
        raise InvalidInput(f"the trajectory's configurations have shape {trajectory.q.shape}, not (n, {robot.nq}) "
                           f"of robot {robot.name!r}, or it has no sample")
    backend = getattr(mujoco.GLContext, "__module__", "")
    if not backend.endswith((".egl", ".osmesa")):
        raise InvalidInput(f"MuJoCo renders offscreen through EGL or OSMesa, and its GL backend is {backend!r}: "
                           "set MUJOCO_GL=egl before mujoco is imported (wbqp run and wbqp view do)")
    if path.suffix.lower() == ".mp4":  # H.264 wants multiples of 16
        width, height = (-(-n // _BLOCK) * _BLOCK for n in (width, height))
    model = robot_scene(robot)
    model.vis.headlight.ambient[:] = 0.35  # a light that moves with the camera: a robot far from the scene's
    model.vis.headlight.diffuse[:] = 0.55  # own lights (a drive) stays lit
    model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
    model.vis.global_.offheight = max(model.vis.global_.offheight, height)
    jmap = robot.joint_map(model)
    data = mujoco.MjData(model)
    data.qpos[:] = jmap.q_to_mujoco(robot.home())
    mujoco.mj_kinematics(model, data)
    top = float(data.xpos[1:, 2].max()) if model.nbody > 1 else 1.0  # the highest body origin at home [m]
    camera = mujoco.MjvCamera()
    camera.azimuth, camera.elevation = 135.0, -15.0
    camera.distance = max(1.5, 2.4 * top) if distance is None else float(distance)
    look_z = 0.5 * top
    times = frame_times(trajectory.duration / speed, fps) * speed
    path.parent.mkdir(parents=True, exist_ok=True)
    renderer = mujoco.Renderer(model, height, width)
    try:
        if path.suffix.lower() == ".mp4":
            writer = imageio.get_writer(path, fps=fps, codec="libx264", quality=7, pixelformat="yuv420p",
                                        macro_block_size=_BLOCK, ffmpeg_log_level="error")
        else:
            writer = imageio.get_writer(path, mode="I", duration=1000.0 / fps, loop=0)
        with writer:
            for t in times:
                q = trajectory.q[trajectory.index(t)]
                data.qpos[:] = jmap.q_to_mujoco(q)
                mujoco.mj_forward(model, data)
                base = q[:2] if robot.floating else (0.0, 0.0)
                camera.lookat[:] = [base[0], base[1], look_z]
                renderer.update_scene(data, camera)
                writer.append_data(renderer.render())
    finally:
        renderer.close()
    log.info("wrote %s: %d frames, %dx%d, %g fps", path, len(times), width, height, fps)
    return path
