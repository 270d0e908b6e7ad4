"""The MuJoCo scene stands at home under its own joint servos."""

from __future__ import annotations

import mujoco
import numpy as np


def test_stands_five_seconds_at_home(robot, mj_model):
    data = mujoco.MjData(mj_model)
    mujoco.mj_resetDataKeyframe(mj_model, data, mj_model.key("home").id)
    z0 = data.qpos[2]
    floor = mj_model.geom("floor").id
    wheel_geoms = {mj_model.geom(f"{w}_geom").id for w in robot.wheel_frames}
    steps = int(round(5.0 / mj_model.opt.timestep))
    for i in range(steps):
        mujoco.mj_step(mj_model, data)
        if i % 100 == 99:
            touching = {c.geom1 if c.geom2 == floor else c.geom2 for c in data.contact[: data.ncon]}
            assert wheel_geoms <= touching, f"a wheel left the ground at t = {data.time:.2f} s"
            assert touching <= wheel_geoms, f"a non-wheel geom touched the ground at t = {data.time:.2f} s"
    drop = z0 - data.qpos[2]
    assert drop < 0.01, f"pelvis dropped {drop * 1000:.1f} mm in 5 s"
    assert np.all(np.isfinite(data.qpos))
