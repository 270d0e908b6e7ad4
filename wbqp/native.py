"""The compiled core's side of the robot and the terms (``wbqp._core``, C++).

* :func:`build_kinematics` copies a ``pin.Model`` into the core, joint by joint and frame
  by frame. The core keeps its own copy rather than sharing the pin wheel's C++ object: that
  library is built for SSE2 and the core also for AVX2 + FMA, where Eigen lays some
  fixed-size types out differently, so one object seen by both would not be the same
  object. Every field the kinematics read is copied: joint types and axes, placements,
  parents, limits, inertias (the links welded to the universe included) and frames;
  ``tests/test_native_tick.py`` checks the copy against pinocchio's Python bindings.
* :func:`module` is the build every compiled term and tick uses (:func:`wbqp.hqp.backends.native.load_core`:
  AVX2 + FMA where the CPU has them, ``WBQP_CORE`` to choose).
"""

from __future__ import annotations

import functools

import numpy as np
import pinocchio as pin

from .errors import DescriptionError
from .stack import check_shapes


@functools.lru_cache(maxsize=None)
def module():
    """The compiled core module the terms and ticks use (chosen once per process, by the CPU and ``WBQP_CORE``)."""
    from .hqp.backends.native import load_core

    return load_core()


def build_kinematics(model, name: str = "robot"):
    """A ``Kinematics`` of the core holding a copy of ``model`` (a ``pin.Model``)."""
    core = module()
    k = core.Kinematics()
    q0 = pin.neutral(model)
    for j in range(1, model.njoints):
        jm = model.joints[j]
        iq, iv, nq, nv = jm.idx_q, jm.idx_v, jm.nq, jm.nv
        axis = np.zeros(3)
        if nv == 1:  # a revolute or prismatic joint's axis: its motion subspace S (not every binding has .axis)
            jd = jm.createData()
            jm.calc(jd, q0)
            S = np.asarray(jd.S).reshape(6)
            axis = S[:3].copy() if jm.shortname().startswith("JointModelP") else S[3:].copy()
        pl = model.jointPlacements[j]
        why = k.add_joint(jm.shortname(), axis, int(model.parents[j]), pl.rotation,
                          pl.translation, model.names[j], model.effortLimit[iv : iv + nv],
                          model.velocityLimit[iv : iv + nv], model.lowerPositionLimit[iq : iq + nq],
                          model.upperPositionLimit[iq : iq + nq])
        if why:
            raise DescriptionError(name, why)
    for j in range(model.njoints):
        inertia = model.inertias[j]
        k.set_inertia(j, float(inertia.mass), inertia.lever, inertia.inertia)
    for f in list(model.frames)[1:]:  # frame 0, the universe, exists in every model
        k.add_frame(f.name, int(f.parentJoint), int(f.parentFrame), f.placement.rotation, f.placement.translation,
                    int(f.type))
    why = k.finalize()
    if why:
        raise DescriptionError(name, why)
    ok = (k.nq, k.nv, k.njoints, k.nframes) == (model.nq, model.nv, model.njoints, model.nframes) and all(
        (k.idx_q(j), k.idx_v(j)) == (model.joints[j].idx_q, model.joints[j].idx_v) for j in range(1, model.njoints))
    if not ok:
        raise DescriptionError(name, "the compiled core's copy of the model does not match it (joint order or sizes)")
    return k


def _shape(a):
    return None if a is None else np.shape(a)


class Tick:
    """One controller's compiled tick: the core (``wbqp._core.Core``), its plan and the Python terms' rows.

    The plan (each active term's level and weight, the hard terms, each level's damping) is
    sent to the core when the stack changes (``Stack._version``). Terms without a compiled
    twin (a user's subclass of Task or Constraint) compute their rows in Python each tick, on
    the Python kinematics, and the core merges them into the same solve (``ExternalTerm``).
    """

    def __init__(self, robot, stack, options: dict):
        core = module()
        settings = core.Settings()
        for key, value in options.items():
            setattr(settings, key, value)
        self.module = core
        self.robot = robot
        self.stack = stack
        # its own copy of the model: controllers of one robot may tick in threads at once (the GIL is
        # released in the tick), each on its own kinematics
        self.kin = build_kinematics(robot.model, robot.name)
        self.core = core.Core(self.kin, settings)
        self.version = None
        self.plan_terms: list = []  # the terms in the core's plan order
        self.external: list = []  # (term, ExternalTerm) of the terms computed in Python
        self.following: list = []  # compiled terms that follow a trajectory (sampled here each tick)

    def replan(self) -> None:
        stack, core, m = self.stack, self.core, self.module
        core.clear_plan()
        terms, external = [], []
        for k, level in enumerate(stack._levels):
            for term in level:
                if term.active:
                    terms.append((term, k + 1, np.atleast_1d(np.asarray(stack._weights[term.name], dtype=float))))
            core.set_damping(k + 1, *(float(v) for v in stack.damping_settings(k + 1)))
        terms += [(term, 0, np.ones(1)) for term in stack._hard if term.active]
        for term, level, weight in terms:
            twin = term._native
            if twin is None:
                twin = m.ExternalTerm()
                external.append((term, twin))
            core.add(twin, level, weight)
        self.plan_terms = [t for t, _, _ in terms]
        for term in self.plan_terms:
            term._bind()
        self.external = external
        self.following = [t for t in self.plan_terms if t._native is not None and t._trajectory is not None]
        self.version = stack._version

    def step(self, q, t: float, dt: float, x: np.ndarray, q_next: np.ndarray) -> int:
        """Re-plan if the stack changed, sample the trajectories, compute the Python terms' rows,
        then the compiled tick: writes x (nv,) and q_next (nq,); returns the core's code."""
        if self.version != self.stack._version:
            self.replan()
        for term in self.following:
            term._follow(t)
        if self.external:
            self.robot.update(q)  # validates q; the Python terms read the Python kinematics
            for term, twin in self.external:
                term.compute(dt, t)
                check_shapes(term, self.robot.nv, _shape(term.A), _shape(term.b), _shape(term.C),
                             _shape(term.lower), _shape(term.upper))
                twin.set_gain(term.max_gain)
                twin.set_rows(*(None if a is None else np.ascontiguousarray(a, dtype=float) for a in
                                (term.A, term.b, term.C, term.lower, term.upper)))
                own = term.row_weights() if term.A is not None or term.C is not None else None
                twin.set_row_weights(np.zeros(0) if own is None else np.asarray(own, dtype=float))
        return self.module.core_step(self.core, self.kin, q, t, dt, x, q_next)
