"""Task: a term with an error e(q) driven to zero at a rate given in 1/s.

A task of dimension m has an error ``e(q) = x_des − x(q)`` (report eq. 18) and a
Jacobian ``J(q)`` (m, nv) with ``ė = ė_des − J q̇`` along any joint velocity q̇. Its rows
in the velocity-level problem are

    J[rows, :]·q̇ = v_ff[rows] + K·e[rows]              (report eq. 17 with the sign that converges)

with the gain K in 1/s (scalar or one per selected row) and ``v_ff`` the feed-forward
(``ė_des``, from :meth:`Task.set_target`'s ``velocity``). When the rows are met,
``ė = −K e``: the error decays as exp(−K t), whatever the control rate. (The report
prints q̇ = −J⁺μe with e = x_des − x, which diverges; the plus sign is the convergent law.)

``indices`` selects rows of e; ``disabled_joints`` / ``enabled_joints`` zero columns of J
(the task then cannot move those joints, e.g. eq. 25). A subclass writes only
``compute_error`` and ``compute_jacobian``, or ``evaluate`` (and ``set_target``); this base
turns them into rows.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..terms import MAX_VELOCITY, Term, column_mask, echo, is_scalar, finite_float, finite_vector, integer_list, key_error


class Task(Term):
    """Base of every task; see the module docstring for the row law.

    ``dim`` is the full error dimension and ``unit`` the unit of e (for the status table).
    """

    dim: int = 0
    unit: str = ""

    def __init__(self, robot, name: str | None = None, *, gain=1.0, indices: Sequence[int] | None = None,
                 disabled_joints: Sequence[str] | None = None, enabled_joints: Sequence[str] | None = None,
                 active: bool = True, default_disabled: Sequence[str] = ()):
        super().__init__(robot, name, active=active)
        self._default_disabled = tuple(default_disabled)
        self._velocity = np.zeros(self.dim)  # feed-forward ė_des, full dimension (replaced, never written in place)
        self.error = np.zeros(self.dim)  # this tick's e (full dimension)
        self._computed = False  # no tick yet: errors() reports nothing
        self.set_indices(indices)
        self.set_joints(disabled_joints, enabled_joints)
        self.gain = gain

    # ------------------------------------------------------------------ options (online)
    def set_indices(self, indices: Sequence[int] | None) -> None:
        """Select rows of the error (0-based, in the order of the task's error); None = all."""
        if indices is None:
            idx = np.arange(self.dim)
        else:
            idx = np.array(integer_list(indices, "indices", self.name), dtype=int)
            bad = [int(i) for i in idx if not 0 <= i < self.dim]
            if idx.size == 0 or bad or len(set(idx.tolist())) != idx.size:
                raise key_error("indices", f"{self.name}: indices must be distinct integers in [0, {self.dim}) "
                                f"({self.row_labels()}), got {list(indices)}")
        g = getattr(self, "_gain", None)
        if isinstance(g, np.ndarray) and g.shape != idx.shape:
            raise key_error("indices", f"{self.name}: the per-row gain has {g.size} values but {idx.size} rows "
                            "would be selected; set the gain first")
        self.indices = idx
        self._all_rows = bool(idx.size == self.dim and (idx == np.arange(self.dim)).all())
        if self._native is not None:
            self._native.set_indices(idx.tolist())
            if isinstance(g, np.ndarray):
                self._native.set_gains(g)

    def set_joints(self, disabled_joints: Sequence[str] | None = None, enabled_joints: Sequence[str] | None = None) -> None:
        """Zero the columns of ``disabled_joints``, or of every joint not in ``enabled_joints``."""
        self.disabled_joints = list(disabled_joints or [])
        self.enabled_joints = None if enabled_joints is None else list(enabled_joints)
        self._masked = column_mask(self.robot, self.disabled_joints, self.enabled_joints, self._default_disabled)
        if self._native is not None:
            self._native.set_mask([] if self._masked is None else self._masked.tolist())

    @property
    def gain(self) -> np.ndarray | float:
        """K [1/s]: a scalar or one value per selected row."""
        return self._gain

    @gain.setter
    def gain(self, value) -> None:
        if is_scalar(value):
            self._gain = finite_float(value, "gain", low=0.0)
        else:
            g = finite_vector(value, "gain")
            if (g < 0).any():
                raise key_error("gain", f"{self.name}: gain must be non-negative, got {echo(g.tolist())}")
            self._gain = g
        self._gain_check()
        if self._native is not None:
            if isinstance(self._gain, float):
                self._native.set_gain(self._gain)
            else:
                self._native.set_gains(self._gain)

    # ------------------------------------------------------------------ state (the compiled twin's, when there is one)
    @property
    def _velocity(self) -> np.ndarray:
        """The feed-forward ė_des (dim,), full dimension; replaced by :meth:`set_target`, never written in place."""
        return self._ff

    @_velocity.setter
    def _velocity(self, v: np.ndarray) -> None:
        if v is getattr(self, "_ff", None):
            return
        self._ff = v
        self._ff_zero = not v.any()
        if self._native is not None:
            self._native.set_velocity(v)

    @property
    def error(self) -> np.ndarray:
        """This tick's e (dim,), full dimension, in the task's units (zeros before the first tick)."""
        return self._native.error if self._native is not None else self._error

    @error.setter
    def error(self, value: np.ndarray) -> None:
        self._error = value

    def _gain_check(self) -> None:
        g = getattr(self, "_gain", None)
        if isinstance(g, np.ndarray) and g.shape != self.indices.shape:
            raise key_error("gain", f"{self.name}: a per-row gain needs {self.indices.size} values (one per selected row), got {g.size}")

    @property
    def max_gain(self) -> float:
        g = self._gain
        return g if isinstance(g, float) else float(g.max())

    # ------------------------------------------------------------------ math (subclasses)
    def compute_error(self) -> np.ndarray:
        """e(q) = x_des − x(q), full dimension (dim,), at the robot's current configuration (a new array)."""
        if self._native is not None:
            self._native.evaluate(self.robot.native_kinematics())
            self._raise_failure()
            return self._native.error
        if type(self).evaluate is Task.evaluate:
            raise NotImplementedError(f"{type(self).__name__} defines neither compute_error nor evaluate")
        return np.array(self.evaluate()[0])

    def compute_jacobian(self) -> np.ndarray:
        """J(q) (dim, nv) with ė = ė_des − J q̇, before row selection and column masks (a new array)."""
        if self._native is not None:
            self._native.evaluate(self.robot.native_kinematics())
            self._raise_failure()
            return np.array(self._native.jacobian)
        if type(self).evaluate is Task.evaluate:
            raise NotImplementedError(f"{type(self).__name__} defines neither compute_jacobian nor evaluate")
        return np.array(self.evaluate()[1])

    def evaluate(self) -> tuple[np.ndarray, np.ndarray]:
        """(e, J) in one pass. A subclass defines either this (when the two share work) or
        ``compute_error`` and ``compute_jacobian``; the base derives the other side."""
        return self.compute_error(), self.compute_jacobian()

    def feedforward(self) -> np.ndarray | None:
        """ė_des (dim,): the target's velocity in the error's coordinates (subclasses may map it); None for zero."""
        return None if self._ff_zero else self._ff  # zero or not: decided once, when it is set

    # ------------------------------------------------------------------ rows
    def compute(self, dt: float, t: float = 0.0) -> None:
        if self._trajectory is not None:
            self._follow(t)
        if self._native is not None:  # a built-in type: its compiled twin writes the rows
            self._native.compute(self.robot.native_kinematics(), dt, t)
            self._raise_failure()
            return
        e, J = self.evaluate()
        self.error = e
        ff = self.feedforward()  # None: zero
        b = self._gain * self.scaled_error() if self._all_rows else self._gain * self.scaled_error()[self.indices]
        if ff is not None:
            b += ff if self._all_rows else ff[self.indices]
        if self._all_rows:
            A = J if self._masked is None else J.copy()  # the mask must not touch the task's buffers
        else:
            A = J[self.indices]  # a copy
        if self._masked is not None:
            A[:, self._masked] = 0.0
        self.A = A  # may be a view of the task's buffers, valid until the next tick
        self.b = b
        self._computed = True

    def scaled_error(self) -> np.ndarray:
        """The error the gain multiplies in the rows (e itself, unless a type bounds its command)."""
        return self.error

    def row_labels(self) -> list[str]:
        return [str(i) for i in range(self.dim)]

    @property
    def n_rows(self) -> int:
        return int(self.indices.size)

    def errors(self) -> list[tuple[str, float, str]]:
        if not self._computed:
            return []
        return [("", float(np.linalg.norm(self.error[self.indices])), self.unit)]

    def _set_velocity(self, velocity, size: int | None = None) -> np.ndarray:
        """Validate a feed-forward of the selected rows' size or the full size; return it full-size."""
        if velocity is None:
            return self._ff if self._ff_zero else np.zeros(self.dim)
        v = finite_vector(velocity, "velocity", owner=self.name, bound=MAX_VELOCITY, unit="m/s or rad/s")
        if v.shape[0] == self.dim:
            return v
        if v.shape[0] == self.indices.size:
            full = np.zeros(self.dim)
            full[self.indices] = v
            return full
        raise key_error("velocity", f"{self.name}: velocity must have {self.dim} entries (or {self.indices.size}, one per "
                        f"selected row), got {v.shape[0]}")

    def describe(self) -> str:
        sel = "" if self.indices.size == self.dim else f"[{','.join(self.row_labels()[i] for i in self.indices)}]"
        return f"{type(self).__name__}{sel}"
