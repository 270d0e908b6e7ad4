"""benchmarks/soak.py and benchmarks/stress.py, short: a few simulated seconds of each (about 15 s in all).

The soak's CI version: each stack 3 s under its moving and jumping targets, with no
non-finite command, no exception and no failed level, the contacts held (balance) or on
the ground and rolling (wheeled). The stress run's first 14 s (hold, jumps, the CoM 2 m
away and 1.5 m up): level 1 (the contacts) never fails, no non-finite command or exception,
the joint limits hold, the twin controller's q̇ is bitwise the measured one's.
"""

from __future__ import annotations

import numpy as np
import pytest

import wbqp
from benchmarks import soak, stress


@pytest.mark.parametrize("stack", soak.STACKS)
def test_a_short_soak_is_clean(stack):
    r = soak.run(stack, seconds=3.0, seed=1, warmup=500)
    assert r.ticks == 3000 and r.events >= 0
    assert r.clean, (r.nonfinite, r.exceptions, r.failures, r.first_error)
    assert r.contact_drift_m < 1e-4  # m: held (balance) / on the ground (wheeled)
    assert r.slip_speed_max < 1e-3  # m/s
    assert r.limit_violation_max <= 1e-9  # rad
    assert np.isfinite([r.rss_warm_mb, r.rss_end_mb, r.wall.first_median, r.cpu.last_median]).all()
    lines = soak.report_lines([r], 0.05, "test", {"date": "2000-01-01"})
    assert any("non-finite commands" in line for line in lines)


def test_the_soak_targets_are_seeded():
    def path(seed):
        robot = wbqp.load_robot("centauro")
        drive = soak.WheeledTargets(robot, wbqp.load_stack("centauro_wheeled", robot), np.random.default_rng(seed),
                                    interval=(0.2, 0.5))
        for k in range(3000):
            drive(k * soak.DT)
        return drive.xy.copy(), drive.yaw, drive.changes

    a, b, c = path(3), path(3), path(4)
    assert np.array_equal(a[0], b[0]) and a[1:] == b[1:]
    assert not np.array_equal(a[0], c[0])


def test_the_stress_schedule_is_seeded_and_bounded(robot):
    a, b = stress.schedule(robot, 60.0, 0), stress.schedule(robot, 60.0, 0)
    assert [(s.kind, s.start, *s.com) for s in a] == [(s.kind, s.start, *s.com) for s in b]
    assert a[0].start == 0.0 and all(s.end == t.start for s, t in zip(a, a[1:])) and a[-1].end >= 60.0
    jumps = [s for s in a if s.kind == "jumps"]
    c0 = robot.com(robot.home())
    steps = [np.linalg.norm(s.com - p.com) for p, s in zip(jumps, jumps[1:]) if s.start == p.end]
    assert max(steps) <= stress.JUMP_STEP[1] + 1e-12 and max(np.linalg.norm(s.com - c0) for s in jumps) <= 0.3 + 1e-12
    assert {s.kind for s in a} == set(stress.KINDS)


def test_a_short_stress_run_keeps_the_contacts_level():
    r = stress.run(14.0, seed=0)
    assert r.nonfinite == 0 and r.exceptions == 0, r.first_error
    assert r.failures.failed[1] == 0 and r.failures.none_solved == 0
    assert r.limit_violation_max <= 1e-9
    assert r.twin_differs == 0
    assert r.per_kind["CoM 2 m away"].ticks == 2000 and r.per_kind["CoM 1.5 m up"].ticks > 0
