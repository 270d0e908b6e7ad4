"""Stack: terms in strict-priority levels, plus hard constraints.

A stack is an ordered list of levels (level 1 highest), each a list of terms with a weight
per term, and a list of hard constraints that hold at every level. Priority and weight are
the stack's business, not the terms'. Every tick :meth:`Stack.assemble` asks each active
term for its rows and groups them into :class:`wbqp.hqp.Level` objects for the solver.

It prints as a one-liner in the spirit of OpenSoT's "math of tasks"::

    contacts / (pelvis[rx,ry,rz] + com) / posture << joint_limits + velocity_limits

and :meth:`Stack.status` gives a table of each term's level, weight and error with its unit.
Changes between ticks (add, remove, move, reweight, damp, deactivate a term; targets,
gains, indices on the terms themselves) take effect at the next tick. The row buffers
are reused while the layout (each active term's level and row shapes) stays the same,
and rebuilt when it changes.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import NamedTuple

import numpy as np

from .errors import InvalidInput
from .hqp import Level
from .hqp.problem import check_damping, check_singular
from .terms import Term, echo, finite_float, finite_vector, is_scalar, key_error

#: The control period [s] of a controller whose stack and constructor give none.
DEFAULT_DT = 0.001
#: The most rows one level, or the hard constraints, may have (the shipped stacks have up to 82).
MAX_LEVEL_ROWS = 1000


class Damping(NamedTuple):
    """How a level is damped (docs/hqp.md, "Damped levels"; the math: :class:`wbqp.hqp.Level`).

    ``damping`` λ ≥ 0 (constant, in the units of the level's cost per unit of x), ``step_limit``
    Δ > 0 [rad/s, m/s; inf: none], and the singular-value filter's ``singular_threshold`` ε and
    ``singular_damping`` λ_max (dimensionless, relative to the level's largest row; 0: off) and
    ``singular_step`` Δ₀ [rad/s, m/s: the filter leaves a level whose exact step is shorter exact].
    """

    damping: float = 0.0
    step_limit: float = np.inf
    singular_threshold: float = 0.0
    singular_damping: float = 0.0
    singular_step: float = 0.0

    @property
    def exact(self) -> bool:
        """Whether the level is solved exactly (no damping, no step limit, no filter)."""
        return self.damping == 0.0 and self.step_limit == np.inf and not (self.singular_threshold > 0.0
                                                                            and self.singular_damping > 0.0)


#: The filter's defaults (docs/hqp.md, "Damped levels", where they are measured): a level is
#: damped when its smallest singular value in the free coordinates falls below 0.5 % of its
#: largest row norm s and its exact step along that direction is longer than 100 (rad/s, m/s,
#: which no joint of the robots here can move at), by up to 0.2·s.
DEFAULT_SINGULAR_THRESHOLD = 0.005
DEFAULT_SINGULAR_DAMPING = 0.2
DEFAULT_SINGULAR_STEP = 100.0
#: How a level with no damping of its own is damped: by the singular-value filter only, so
#: that a well-conditioned level, or one that asks little, stays exact.
DEFAULT_DAMPING = Damping(0.0, np.inf, DEFAULT_SINGULAR_THRESHOLD, DEFAULT_SINGULAR_DAMPING, DEFAULT_SINGULAR_STEP)
#: No damping at all: ``set_damping(level, 0.0)``.
EXACT = Damping()


def damping_spec(damping=0.0, step_limit=np.inf, singular_threshold=None, singular_damping=None,
                 singular_step=None, where: str = "damping") -> Damping:
    """A checked :class:`Damping`: the filter is off when none of its three numbers is given, and
    those not given take their defaults (:data:`DEFAULT_SINGULAR_THRESHOLD`,
    :data:`DEFAULT_SINGULAR_DAMPING`, :data:`DEFAULT_SINGULAR_STEP`) when one is. InvalidInput
    naming ``where`` for a bad value."""
    lam, radius = check_damping(damping, step_limit, where)
    if singular_threshold is None and singular_damping is None and singular_step is None:
        return Damping(lam, radius)
    filt = check_singular(DEFAULT_SINGULAR_THRESHOLD if singular_threshold is None else singular_threshold,
                          DEFAULT_SINGULAR_DAMPING if singular_damping is None else singular_damping,
                          DEFAULT_SINGULAR_STEP if singular_step is None else singular_step, where)
    return Damping(lam, radius, *filt)


def overshoots(term: Term, dt: float) -> bool:
    """Whether ``term``'s gain·dt exceeds 1 [gain 1/s, dt s]: its correction would overshoot in one step."""
    return term.max_gain * dt > 1.0 + 1e-12  # as the compiled tick's check (core.cpp)


def gain_error(term: Term, dt: float) -> InvalidInput:
    """The error for a term whose gain overshoots at ``dt`` [s] (:func:`overshoots`), key ``gain``."""
    return key_error("gain", f"{term.name}: gain {term.max_gain:g} 1/s with dt {dt:g} s gives gain·dt "
                     f"= {term.max_gain * dt:.3g} > 1, which overshoots; lower the gain or dt")


def _rows(M) -> int:
    return 0 if M is None else M.shape[0]


def _shape(M):
    return None if M is None else M.shape


def check_shapes(term: Term, nv: int | None, sa, sb, sc, sl, su) -> None:
    """A term's rows: A (m, nv) with b (m,), C (m', nv) with lower, upper (m',) (the shapes given, None: absent)."""
    for key, M, vecs in (("A", sa, (("b", sb),)), ("C", sc, (("lower", sl), ("upper", su)))):
        if M is None:
            if any(v is not None for _, v in vecs):
                raise InvalidInput(f"{term.name}: it wrote {', '.join(k for k, v in vecs if v is not None)} without {key}")
            continue
        if len(M) != 2 or (nv is not None and M[1] != nv):
            raise InvalidInput(f"{term.name}: {key} must have shape (rows, {nv}), got {M}")
        for vkey, v in vecs:
            if v != (M[0],):
                raise InvalidInput(f"{term.name}: {vkey} must have shape ({M[0]},) for its {M[0]} rows of {key}, got {v}")


def refuse_bad_rows(term: Term, A, b, C, lower, upper) -> None:
    """Raise InvalidInput naming ``term`` if its rows are not finite or its bounds admit no value."""
    for key, arr in (("A", A), ("b", b), ("C", C)):
        if arr is not None and not np.isfinite(arr).all():
            bad = np.argwhere(~np.isfinite(arr))[:5].tolist()
            raise InvalidInput(f"{term.name}: its rows ({key}) have non-finite entries at {bad} this tick")
    if C is not None:
        lo, hi = lower, upper
        bad = np.flatnonzero(np.isnan(lo) | np.isnan(hi) | (lo == np.inf) | (hi == -np.inf) | (lo > hi))
        if bad.size:
            raise InvalidInput(f"{term.name}: bounds at rows {bad[:5].tolist()} admit no value "
                               f"(lower {lo[bad[:5]].tolist()}, upper {hi[bad[:5]].tolist()}) this tick")


def _entry(item):
    """(term, weight) from a term or a (term, weight) pair."""
    if isinstance(item, Term):
        return item, 1.0
    if isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], Term):
        return item
    raise InvalidInput(f"a stack level holds tasks or constraints (or (term, weight) pairs), got {item!r}")


class Stack:
    """Strict-priority levels of weighted terms, plus hard constraints.

    ``levels``: one item per level, level 1 first; an item is a term, a (term, weight)
    pair, or a list of those. ``constraints``: terms held at every level. Every level is
    damped by :data:`DEFAULT_DAMPING` (the singular-value filter, which leaves it exact unless
    it is near a singularity and asks a long step there) until :meth:`set_damping` or
    :meth:`set_default_damping` says otherwise.
    ``dt`` [s] and ``backend`` are defaults for an :class:`wbqp.IKController` (set by stack files).
    """

    def __init__(self, levels: Sequence = (), constraints: Iterable[Term] = (), *, name: str = "stack",
                 dt: float | None = None, backend: str | None = None):
        self.name = name
        self.dt = dt
        self.backend = backend
        self._levels: list[list[Term]] = []
        self._weights: dict[str, float | np.ndarray] = {}
        self._hard: list[Term] = []
        self._layout = None  # (row layout, (buffers, per-group Level)) of the last tick, reused while it holds
        self._damping: dict[int, tuple[list, Damping]] = {}  # id(level's term list) -> (it, its damping)
        self._default_damping = DEFAULT_DAMPING  # that of every level without its own
        self._terms: dict[str, Term] = {}
        self._version = 0  # counts the changes of the plan (terms, levels, weights, damping, activation)
        self.robot = None  # the RobotModel every term is built for (set by the first term)
        if isinstance(levels, Term) or (isinstance(levels, tuple) and len(levels) == 2 and isinstance(levels[0], Term)):
            levels = [levels]  # a single term (or (term, weight)): one level
        for k, level in enumerate(levels):
            items = level if isinstance(level, list) else [level]
            if not items:
                raise InvalidInput(f"level {k + 1} is empty: a level needs at least one term")
            self._levels.append([])
            for item in items:
                term, w = _entry(item)
                self.add(term, level=k + 1, weight=w)
        for c in [constraints] if isinstance(constraints, Term) else constraints:
            self.add_constraint(c)

    # ------------------------------------------------------------------ building and online changes
    def _register(self, term: Term) -> None:
        if not isinstance(term, Term):
            raise InvalidInput(f"expected a task or a constraint, got {term!r}")
        if term.name in self._terms:
            raise InvalidInput(f"the stack already has a term named {term.name!r}; names must be unique "
                               f"(pass name=... when creating the term)")
        if term._stack is not None and term._stack is not self:
            raise InvalidInput(f"term {term.name!r} is already in stack {term._stack.name!r}: its targets and "
                               "anchors would be shared; create another instance")
        if self.robot is not None and term.robot is not self.robot:
            raise InvalidInput(f"term {term.name!r} was built for another RobotModel than the stack's other terms "
                               f"(robot {getattr(term.robot, 'name', '?')!r})")
        self.robot = term.robot
        term._stack = self
        self._terms[term.name] = term
        self._version += 1

    def add(self, term: Term, level: int | None = None, weight=1.0) -> Term:
        """Put ``term`` at ``level`` (1-based; ``None`` or ``len(levels) + 1``: a new lowest level)."""
        n = len(self._levels)
        level = n + 1 if level is None else level
        if not isinstance(level, (int, np.integer)) or isinstance(level, bool) or not 1 <= level <= n + 1:
            raise InvalidInput(f"level must be an integer in [1, {n + 1}], got {level!r}")
        self._register(term)
        if level == n + 1:
            self._levels.append([])
        self._levels[level - 1].append(term)
        try:
            self.set_weight(term.name, weight)
            self._check_rows(self._levels[level - 1], f"level {level}", "levels")
        except InvalidInput:
            self.remove(term.name)
            raise
        return term

    def add_constraint(self, term: Term) -> Term:
        """Make ``term`` a hard constraint (held at every level)."""
        self._register(term)
        self._hard.append(term)
        try:
            self._check_rows(self._hard, "the hard constraints", "constraints")
        except InvalidInput:
            self.remove(term.name)
            raise
        return term

    @staticmethod
    def _check_rows(terms: list[Term], where: str, key: str) -> None:
        """At most MAX_LEVEL_ROWS rows in one level (or in the hard constraints): the solver's workspace
        grows with the square of a level's rows. The error names ``key`` (a stack file's)."""
        rows = sum(t.n_rows or 0 for t in terms)
        if rows > MAX_LEVEL_ROWS:
            raise key_error(key, f"{where} would have {rows} rows with {terms[-1].name!r}; a level (or the "
                            f"hard constraints) has at most {MAX_LEVEL_ROWS}")

    def remove(self, name: str) -> Term:
        """Take a term out of the stack (an emptied level disappears)."""
        term = self.task(name)
        del self._terms[name]
        term._stack = None
        self._version += 1
        self._weights.pop(name, None)
        if term in self._hard:
            self._hard.remove(term)
        else:
            for lvl in self._levels:
                if term in lvl:
                    lvl.remove(term)
            self._levels = [lvl for lvl in self._levels if lvl]
        return term

    def move(self, name: str, level: int) -> None:
        """Move a term to level ``level`` of the current levels (1-based; ``len(levels) + 1``: a new lowest level).

        A level emptied by the move disappears afterwards; nothing changes if ``level`` is invalid.
        """
        term = self.task(name)
        n = len(self._levels)
        if term in self._hard:
            raise InvalidInput(f"{name!r} is a hard constraint; remove it and add it to a level instead")
        if not isinstance(level, (int, np.integer)) or isinstance(level, bool) or not 1 <= level <= n + 1:
            raise InvalidInput(f"level must be an integer in [1, {n + 1}], got {level!r}")
        for lvl in self._levels:
            if term in lvl:
                lvl.remove(term)
        if level == n + 1:
            self._levels.append([])
        self._levels[level - 1].append(term)
        self._levels = [lvl for lvl in self._levels if lvl]
        self._version += 1

    def set_damping(self, level: int, damping: float = 0.0, step_limit: float = np.inf, *,
                    singular_threshold: float | None = None, singular_damping: float | None = None,
                    singular_step: float | None = None) -> None:
        """Damp level ``level`` (1-based) — see :class:`wbqp.hqp.Level` for the math.

        A level given no damping of its own has :data:`DEFAULT_DAMPING` (or the stack's
        :meth:`set_default_damping`): the singular-value filter alone, which leaves the level
        exact unless its rows are near singular in the coordinates the levels above leave free
        (an arm stretched towards a target out of reach, a task in conflict with a level above)
        and its exact step along the weak direction is longer than 100 rad/s (docs/hqp.md).
        This call replaces that default by exactly what it lists:

        * ``damping`` λ ≥ 0 always applies (``set_damping(level, 0.0)``: exact, the filter off);
        * ``step_limit`` Δ > 0 [rad/s, m/s, the 2-norm of the level's step] raises λ only on
          ticks where the level would ask for more (a Levenberg–Marquardt trust region);
        * ``singular_threshold`` ε, ``singular_damping`` λ_max (dimensionless) and ``singular_step``
          Δ₀ [rad/s, m/s] turn the filter on; those not given take their defaults (0.005, 0.2, 100).

        Damping keeps a target out of reach from driving the directions the level barely moves
        at full speed, which would otherwise alternate between velocity limits tick to tick.
        The levels above are untouched, the levels below keep the level's nullspace.
        """
        if isinstance(level, bool) or not isinstance(level, (int, np.integer)) or not 1 <= level <= len(self._levels):
            raise InvalidInput(f"level must be a level number in 1..{len(self._levels)}, got {level!r}")
        lvl = self._levels[int(level) - 1]
        self._damping[id(lvl)] = (lvl, damping_spec(damping, step_limit, singular_threshold, singular_damping,
                                                    singular_step, f"level {level}"))
        self._layout = None
        self._version += 1

    def set_default_damping(self, damping: float = 0.0, step_limit: float = np.inf, *,
                            singular_threshold: float | None = None, singular_damping: float | None = None,
                            singular_step: float | None = None) -> None:
        """The damping of every level that has none of its own (:meth:`set_damping`), with the same
        arguments: ``set_default_damping()`` makes those levels exact, as they were before the filter
        became the default. New stacks start with :data:`DEFAULT_DAMPING`."""
        self._default_damping = damping_spec(damping, step_limit, singular_threshold, singular_damping,
                                             singular_step, "the default damping")
        self._layout = None
        self._version += 1

    def damping_settings(self, level: int) -> Damping:
        """The :class:`Damping` level ``level`` is solved with: its own, else the stack's default.

        The damping belongs to the level, not to its number: it follows the level when
        levels above it are removed, and goes with it when it empties.
        """
        lvl = self._levels[level - 1] if 1 <= level <= len(self._levels) else None
        entry = self._damping.get(id(lvl))
        return entry[1] if entry is not None and entry[0] is lvl else self._default_damping

    def damping(self, level: int) -> tuple[float, float]:
        """(λ, Δ) of level ``level``: its constant damping and step limit ((0, inf): neither; the
        singular-value filter may still damp it: :meth:`damping_settings`)."""
        return tuple(self.damping_settings(level)[:2])

    def set_weight(self, name: str, weight) -> None:
        """The weight of a term within its level: a scalar, or one value per row (dimensionless, ≥ 0)."""
        self._layout = None  # the weights are part of the cached layout
        self._version += 1
        term = self.task(name)
        if term in self._hard:
            raise key_error("weight", f"{name!r} is a hard constraint: it has no weight")
        if is_scalar(weight):
            self._weights[name] = finite_float(weight, "weight", low=0.0)
        else:
            w = finite_vector(weight, "weight", owner=name)
            if (w < 0).any():
                raise key_error("weight", f"{name}: weights must be non-negative, got {echo(w.tolist())}")
            rows = term.n_rows
            if rows is None:
                raise key_error("weight", f"{name}: its number of rows varies from tick to tick; give it a scalar weight")
            if w.size != rows:
                raise key_error("weight", f"{name}: a per-row weight needs {rows} values (one per row), got {w.size}")
            self._weights[name] = w

    def weight(self, name: str):
        """The term's weight (scalar or per row); None for a hard constraint."""
        term = self.task(name)
        return None if term in self._hard else self._weights[name]

    # ------------------------------------------------------------------ queries
    def task(self, name: str) -> Term:
        """The term called ``name`` (task or constraint)."""
        try:
            return self._terms[name]
        except (KeyError, TypeError):
            from .errors import _closest_first

            raise InvalidInput(f"the stack has no term {name!r}; it has (closest first): "
                               f"{', '.join(_closest_first(str(name), self._terms)) or '<none>'}") from None

    def tasks(self) -> list[Term]:
        """Every term in a level, in priority order (level 1 first); hard constraints: :meth:`constraints`."""
        return [t for lvl in self._levels for t in lvl]

    def constraints(self) -> list[Term]:
        """The hard constraints."""
        return list(self._hard)

    @property
    def levels(self) -> list[list[Term]]:
        """The levels (a copy of the lists; the terms themselves)."""
        return [list(lvl) for lvl in self._levels]

    def level_of(self, name: str) -> int | None:
        """1-based level of a term; None for a hard constraint."""
        term = self.task(name)
        for k, lvl in enumerate(self._levels):
            if term in lvl:
                return k + 1
        return None

    # ------------------------------------------------------------------ per tick
    def assemble(self, dt: float, t: float = 0.0) -> tuple[list[Level], Level | None, list[int]]:
        """Compute every active term and group the rows (robot updated at q beforehand).

        Returns (levels, hard, level_numbers): the hqp levels that have rows, the hard
        level (or None), and the stack level number of each returned level. The levels'
        arrays are views of buffers the stack keeps and refills every tick while the row
        layout (the active terms and their row counts) stays the same; they are valid
        until the next call.
        """
        active = [term for term in self._terms.values() if term.active]
        for term in active:
            if overshoots(term, dt):
                raise gain_error(term, dt)
        for term in sorted(active, key=lambda term: term._late):  # the terms reading others' state last
            term.compute(dt, t)
        groups = [[term for term in lvl if term.active] for lvl in self._levels]
        groups.append([term for term in self._hard if term.active])
        # the layout: each term's group and the shapes it wrote (and its row selection, which
        # a term's own row weights may follow); a new layout is checked and allocated once
        layout = tuple((k, term, _shape(term.A), _shape(term.b), _shape(term.C), _shape(term.lower),
                        _shape(term.upper), id(getattr(term, "indices", None)))
                       for k, g in enumerate(groups) for term in g)
        if self._layout is None or self._layout[0] != layout:
            self._check_shapes(layout)
            self._layout = (layout, self._allocate(groups))
        buffers, plan = self._layout[1]
        E, e, C, lo, hi = buffers
        i = j = 0
        for _, term, sa, _, sc, _, _, _ in layout:
            if sa:
                me = sa[0]
                E[i : i + me] = term.A
                e[i : i + me] = term.b
                i += me
            if sc:
                mi = sc[0]
                C[j : j + mi] = term.C
                lo[j : j + mi] = term.lower
                hi[j : j + mi] = term.upper
                j += mi
        # one finiteness check for every row (the sums are finite unless an entry is not, or
        # they overflow), and lower ≤ upper with no +inf lower nor −inf upper (NaN fails it too)
        if not np.isfinite(E.sum() + e.sum() + C.sum()) or (lo.size and not (
                (lo <= hi).all() and lo.max() < np.inf and hi.min() > -np.inf)):
            self._refuse_bad_rows(layout)
        out, numbers, hard = [], [], None
        for k, (level, terms) in enumerate(plan):
            if level is None:
                continue
            if terms is not None:  # a level whose weights may change from tick to tick
                level.weights = self._level_weights(terms)
            if k == len(plan) - 1:
                hard = level
            else:
                out.append(level)
                numbers.append(k + 1)
        return out, hard, numbers

    def _allocate(self, groups):
        """Buffers for a row layout and one Level per group (views of the buffers)."""
        m_eq = sum(_rows(t.A) for g in groups for t in g)
        m_in = sum(_rows(t.C) for g in groups for t in g)
        nv = self.robot.nv if self.robot is not None else 0
        E, e = np.zeros((m_eq, nv)), np.zeros(m_eq)
        C, lo, hi = np.zeros((m_in, nv)), np.zeros(m_in), np.zeros(m_in)
        plan, i, j = [], 0, 0
        for k, terms in enumerate(groups):
            me = sum(_rows(t.A) for t in terms)
            mi = sum(_rows(t.C) for t in terms)
            hard = k == len(groups) - 1
            if not me and not mi:
                plan.append((None, None))
                continue
            name = "hard" if hard else f"level {k + 1}"
            level = Level.trusted(E[i : i + me] if me else None, e[i : i + me] if me else None,
                                  C[j : j + mi] if mi else None, lo[j : j + mi] if mi else None,
                                  hi[j : j + mi] if mi else None, None, name)
            (level.damping, level.step_limit, level.singular_threshold, level.singular_damping,
             level.singular_step) = EXACT if hard else self.damping_settings(k + 1)
            if not hard:
                level.weights = self._level_weights(terms)
            # weights set once per layout (set_weight starts a new one) unless a term's change per tick
            static = hard or all(t.row_weights_fixed for t in terms)
            plan.append((level, None if static else terms))
            i, j = i + me, j + mi
        return (E, e, C, lo, hi), plan

    def _level_weights(self, terms: list[Term]) -> np.ndarray:
        """The level's row weights (stack weight × the term's own), equality rows first."""
        w_eq, w_in = [], []
        for term in terms:
            full = self._row_weights(term)
            me = _rows(term.A)
            w_eq.append(full[:me])
            w_in.append(full[me:])
        return np.concatenate(w_eq + w_in)

    def _check_shapes(self, layout) -> None:
        """Each term's rows: A (m, nv) with b (m,), C (m', nv) with lower, upper (m',)."""
        nv = self.robot.nv if self.robot is not None else None
        for _, term, sa, sb, sc, sl, su, _ in layout:
            check_shapes(term, nv, sa, sb, sc, sl, su)

    def _refuse_bad_rows(self, layout) -> None:
        """Name the term whose rows are not finite, or whose bounds are NaN, +inf below, −inf above or crossed."""
        for _, term, sa, _, sc, _, _, _ in layout:
            refuse_bad_rows(term, term.A if sa else None, term.b if sa else None, term.C if sc else None,
                            term.lower if sc else None, term.upper if sc else None)

    def _row_weights(self, term: Term) -> np.ndarray:
        m = (term.A.shape[0] if term.A is not None else 0) + (term.C.shape[0] if term.C is not None else 0)
        w = self._weights.get(term.name, 1.0)
        w = np.full(m, float(w)) if np.ndim(w) == 0 else w
        if w.shape != (m,):
            raise InvalidInput(f"{term.name}: the stack weight has {w.size} values but the term has {m} rows this tick")
        own = term.row_weights()
        return w * own if own is not None else w

    # ------------------------------------------------------------------ display
    def _label(self, term: Term) -> str:
        w = self._weights.get(term.name, 1.0)
        s = term.name if term.active else f"~{term.name}"
        if np.ndim(w) == 0 and w != 1.0:
            s = f"{w:g}*{s}"
        elif np.ndim(w) != 0:
            s = f"w*{s}"
        return s

    def __repr__(self) -> str:
        parts = []
        for lvl in self._levels:
            labels = [self._label(t) for t in lvl]
            parts.append(labels[0] if len(labels) == 1 else "(" + " + ".join(labels) + ")")
        s = " / ".join(parts) or "<no levels>"
        if self._hard:
            s += " << " + " + ".join(t.name if t.active else f"~{t.name}" for t in self._hard)
        return s

    def status(self) -> str:
        """A table: term, type, level, weight, active, and its errors with units (as of the last tick)."""
        rows = [("term", "type", "level", "weight", "error")]
        for term in self.tasks() + self._hard:
            lvl = self.level_of(term.name)
            w = self._weights.get(term.name)
            ws = "hard" if lvl is None else (f"{w:g}" if np.ndim(w) == 0 else f"per-row [{np.min(w):g}..{np.max(w):g}]")
            errs = "; ".join(f"{lab + ' ' if lab else ''}{val:.3g} {unit}".strip() for lab, val, unit in term.errors())
            rows.append((term.name if term.active else f"{term.name} (inactive)", term.describe(),
                         "hard" if lvl is None else str(lvl), ws, errs or "-"))
        widths = [max(len(r[i]) for r in rows) for i in range(5)]
        lines = ["  ".join(c.ljust(widths[i]) for i, c in enumerate(r)).rstrip() for r in rows]
        lines.insert(1, "  ".join("-" * w for w in widths))
        return "\n".join(lines)
