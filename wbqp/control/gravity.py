"""Rigid-joint gravity compensation of a robot standing on contacts (report §2.3, eq. 9–12).

Static equilibrium of the floating-base dynamics (eq. 3 with q̇ = q̈ = 0) reads

    g(q) = Sᵀ τ + J_cᵀ λ,

g (nv,) the generalised gravity [N, N m], S (n_a × nv) the actuation selection, J_c (k × nv)
the contact Jacobian (3 rows per point contact, world axes; for a wheel, the rim point at
the ground, :meth:`wbqp.RobotModel.contact_jacobian`) and λ (k,) the contact forces [N].

``method="qr"`` (the report's): J_cᵀ = Q R (eq. 9, pivoted Householder QR; the rank l is the
number of |R_ii| > ``rank_tol``·max(1, |R_00|), default 1e-9). The last n − l columns Q_u
of Q span the motions the contacts allow; projecting the equilibrium on them removes λ
(S_u Qᵀ = Q_uᵀ, eq. 11) and

    τ_g = (S_u Qᵀ Sᵀ)⁺ S_u Qᵀ g                          (eq. 12)

is the minimum-norm torque that balances gravity without any force measurement (the ⁺ is
a minimum-norm least-squares solve by QR, not an SVD). When S_u Qᵀ Sᵀ τ = S_u Qᵀ g has no
solution (e.g. two wheel contacts: nothing balances the moment about their line) τ_g is
the least-squares minimum-norm torque and ``balanceable`` is False. The contact forces
the solution implies solve J_cᵀ λ = g − Sᵀ τ_g (minimum norm when the contacts are
redundant). The QR method has no unilateral constraint: ``admissible`` is False when a
normal force is negative (or, with ``mu``, a force leaves its friction cone).

``method="force-distribution"`` (the approach of IIT's own controller, for comparison):
minimise Σ‖f_i‖² subject to the floating-base rows of the equilibrium, n_iᵀ f_i ≥ 0 and
the friction pyramid inscribed in the cone of coefficient ``mu`` (default 0.7: |t·f| ≤
μ/√2·n·f on two tangent axes), then τ = g_a − (J_cᵀ λ)_a. It
minimises the contact forces rather than the joint torques: the two agree on the base
wrench but differ in the internal forces between contacts (docs/gravity-compensation.md).

The QRs call LAPACK (geqp3, ormqr) directly: scipy.linalg.qr's wrapper costs ~30 µs per
call against ~4 µs for the factorisation on these sizes (measured), and Q is only applied,
never formed. Why written here: pinocchio gives g and J_c, LAPACK the QR, qpsolvers the QP; eq. 12 itself
(and the force-distribution formulation) exist in no maintained Python library.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
import scipy.linalg
from scipy.linalg import lapack

from ..errors import FrameNotFound, InvalidInput
from ..hqp.linalg import RANK_TOL, lstsq_and_null

_UP = np.array([0.0, 0.0, 1.0])


@dataclass
class GravityCompensation:
    """The result of :func:`gravity_compensation`.

    tau (n_a,) [N m, N]: actuated-joint torques, ordered as ``robot.actuated_joint_names``;
    forces (n_c, 3) [N, world]: the contact forces the solution implies, contacts in order;
    normal_forces (n_c,) [N]; admissible: every normal force ≥ 0 (and inside the friction
    cone when ``mu`` was given); balanceable: joint torques alone balance the base
    (equilibrium residual ≤ 1e-9·‖g‖); residual [N, N m]: ‖S_u Qᵀ (g − Sᵀ τ)‖; rank: l, the
    number of independent contact constraints; contacts: their names; method.
    """

    tau: np.ndarray
    forces: np.ndarray
    normal_forces: np.ndarray
    admissible: bool
    balanceable: bool
    residual: float
    rank: int
    contacts: list[str]
    method: str
    info: dict = field(default_factory=dict)


@dataclass(frozen=True)
class PointContact:
    """A point contact on ``frame`` at ``point`` [m, frame axes], ground normal ``normal`` (world)."""

    frame: str
    point: tuple[float, float, float] = (0.0, 0.0, 0.0)
    normal: tuple[float, float, float] = (0.0, 0.0, 1.0)


def _contact_rows(robot, contacts, normal):
    """(names, J_c (3k, nv), normals (k, 3)) at the robot's current configuration."""
    from ..constraints import Contact

    items: list = []
    for c in [contacts] if isinstance(contacts, (str, Contact, PointContact)) else list(contacts):
        items.extend(c.wheels if isinstance(c, Contact) else [c])
    if not items:
        raise InvalidInput("gravity_compensation needs at least one contact")
    names, rows, normals = [], [], []
    for c in items:
        spec = getattr(c, "wheel", None) if not isinstance(c, (str, int, PointContact)) else None
        if isinstance(c, PointContact):
            fid = robot.frame_id(c.frame)
            R = robot.data.oMf[fid].rotation
            J = pin.getFrameJacobian(robot.model, robot.data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            r = R @ np.asarray(c.point, dtype=float)
            rows.append(J[:3] - pin.skew(r) @ J[3:])
            names.append(f"{c.frame}@{tuple(c.point)}")
            normals.append(np.asarray(c.normal, dtype=float))
            continue
        wheel = spec if spec is not None else c
        if isinstance(wheel, (int, np.integer)) or (isinstance(wheel, str) and wheel in robot.wheel_frames):
            w = robot.wheel(wheel)
            up = normal is None
            rows.append(robot.contact_jacobian(None, w.wheel) if up else robot.contact_jacobian(None, w.wheel, normal))
            names.append(w.wheel)
            normals.append(_UP if up else np.asarray(normal, dtype=float))
        elif isinstance(wheel, str):
            try:
                fid = robot.frame_id(wheel)
            except FrameNotFound as exc:
                raise FrameNotFound(wheel, robot.wheel_frames + robot.frame_names,
                                    context=f"the contacts of robot {robot.name!r} (wheels first)") from exc
            J = pin.getFrameJacobian(robot.model, robot.data, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            rows.append(J[:3])
            names.append(wheel)
            normals.append(_UP if normal is None else np.asarray(normal, dtype=float))
        else:
            raise InvalidInput(f"a contact is a wheel name or leg number, a frame name, a PointContact or a "
                               f"wbqp.constraints.Contact; got {c!r}")
    n = np.array(normals)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return names, np.vstack(rows), n


def gravity_compensation(robot, q, contacts: Sequence, method: str = "qr", *, normal=None,
                         mu: float | None = None, rank_tol: float = RANK_TOL) -> GravityCompensation:
    """The actuated-joint torques that hold ``robot`` still at ``q`` on ``contacts`` against gravity.

    ``q`` (nq,), pinocchio order. ``contacts``: wheel names or leg numbers (the rim point at
    the ground, normal ``normal``, default world z), frame names (their origin), :class:`PointContact`s, or a
    :class:`wbqp.constraints.Contact` (its wheels). ``method``: "qr" (eq. 9–12) or
    "force-distribution". ``mu``: friction coefficient for ``admissible`` (and the
    force-distribution cone, default 0.7). See the module docstring.
    """
    if method not in ("qr", "force-distribution"):
        raise InvalidInput(f"method must be 'qr' or 'force-distribution', not {method!r}")
    if not robot.floating:
        raise InvalidInput(f"robot {robot.name!r} has a fixed base: its joint gravity torques are g(q) itself")
    if mu is not None and not (np.isfinite(mu) and mu > 0):
        raise InvalidInput(f"mu must be a positive friction coefficient, got {mu!r}")
    robot.update(q)
    names, Jc, normals = _contact_rows(robot, contacts, normal)
    g = robot.gravity(q)
    act = robot.actuated_v_indices
    scale = max(1.0, float(np.linalg.norm(g)))
    # eq. 9: J_cᵀ P = Q R (LAPACK geqp3); Q's last n − l columns span null(J_c), the motions
    # the contacts allow, and S_u Qᵀ = (Qᵀ)[l:] (eq. 11)
    qr1, tau1, piv1, rank = _qr(Jc.T, rank_tol)
    St = np.zeros((robot.nv, act.size))
    St[act, np.arange(act.size)] = 1.0
    A = _apply_qt(qr1, tau1, St)[rank:]  # S_u Qᵀ Sᵀ ((n − l) × n_a)
    b = _apply_qt(qr1, tau1, g[:, None])[rank:, 0]  # S_u Qᵀ g
    if method == "qr":
        tau = _min_norm(A, b, rank_tol)  # eq. 12: τ_g = (S_u Qᵀ Sᵀ)⁺ S_u Qᵀ g
        info = {}
    else:
        tau, info = _force_distribution(g, Jc, normals, act, robot.nv, 0.7 if mu is None else mu)
    residual = float(np.linalg.norm(A @ tau - b))
    rhs = g - St @ tau  # = J_cᵀ λ (in range(J_cᵀ) when balanceable)
    if rank == Jc.shape[0]:  # independent contacts: λ from the same QR, R₁ λ_P = (Qᵀ rhs)[:l]
        c = _apply_qt(qr1, tau1, rhs[:, None])[:rank, 0]
        lam = np.empty(rank)
        lam[piv1] = scipy.linalg.solve_triangular(qr1[:rank, :rank], c, check_finite=False)
    else:  # redundant contacts: the minimum-norm λ
        lam, _, _ = lstsq_and_null(Jc.T, rhs, tol=rank_tol)
    forces = lam.reshape(-1, 3)
    fn = np.einsum("ij,ij->i", forces, normals)
    ok = bool((fn >= -1e-9 * scale).all())
    if mu is not None and ok:
        ft = np.linalg.norm(forces - fn[:, None] * normals, axis=1)
        ok = bool((ft <= mu * fn + 1e-9 * scale).all())
    return GravityCompensation(tau=tau, forces=forces, normal_forces=fn, admissible=ok,
                               balanceable=residual <= 1e-9 * scale, residual=residual, rank=rank,
                               contacts=names, method=method, info=info)


def _qr(M: np.ndarray, rank_tol: float):
    """Pivoted Householder QR of M (m × k) by LAPACK geqp3: (reflectors, tau, 0-based pivots, rank)."""
    qr, jpvt, tau, _, info = lapack.dgeqp3(np.asfortranarray(M))
    if info != 0:
        raise InvalidInput(f"QR failed (LAPACK geqp3 info {info})")
    d = np.abs(np.diag(qr))
    rank = int(np.count_nonzero(d > rank_tol * max(1.0, d[0] if d.size else 0.0)))
    return qr, tau, jpvt - 1, rank


def _apply_qt(qr: np.ndarray, tau: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Qᵀ B with the full m × m Q of a geqp3 factorisation (LAPACK ormqr), B (m, p)."""
    out, _, info = lapack.dormqr("L", "T", qr, tau, np.asfortranarray(B), lwork=max(1, B.shape[0] * B.shape[1]))
    if info != 0:
        raise InvalidInput(f"applying Q failed (LAPACK ormqr info {info})")
    return out


def _min_norm(A: np.ndarray, b: np.ndarray, rank_tol: float) -> np.ndarray:
    """The minimum-norm least-squares x of ‖A x − b‖ (QR of Aᵀ; the rank-deficient case via lstsq_and_null)."""
    m, n = A.shape
    qr, tau, piv, rank = _qr(A.T, rank_tol)
    if rank < m:
        return lstsq_and_null(A, b, tol=rank_tol)[0]
    # Aᵀ P = Q R gives A = P Rᵀ Qᵀ: the minimum-norm solution is x = Q [R₁⁻ᵀ Pᵀ b; 0]
    y = np.zeros(n)
    y[:m] = scipy.linalg.solve_triangular(qr[:m, :m], b[piv], trans="T", check_finite=False)
    out, _, _ = lapack.dormqr("L", "N", qr, tau, y[:, None], lwork=n)
    return out[:, 0]


def _force_distribution(g, Jc, normals, act, nv, mu):
    """min Σ‖f‖² s.t. the base rows of g = J_cᵀ λ, n·f ≥ 0, friction pyramid μ; then τ = g_a − (J_cᵀλ)_a."""
    import qpsolvers

    k = normals.shape[0]
    base = np.setdiff1d(np.arange(nv), act)
    A, b = Jc.T[base], g[base]
    G, h = [], []
    for i, n in enumerate(normals):
        t1 = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(n, t1)
        m = mu / np.sqrt(2.0)  # the pyramid inscribed in the cone ‖f_t‖ ≤ μ f_n
        for row in (-n, t1 - m * n, -t1 - m * n, t2 - m * n, -t2 - m * n):  # all ≤ 0
            r = np.zeros(3 * k)
            r[3 * i : 3 * i + 3] = row
            G.append(r)
            h.append(0.0)
    lam = qpsolvers.solve_qp(np.eye(3 * k), np.zeros(3 * k), np.array(G), np.array(h), A, b, solver="daqp")
    info = {"qp": "optimal"}
    if lam is None:  # no admissible distribution balances the base: least squares, flagged by the caller
        lam, _, _ = lstsq_and_null(A, b)
        info["qp"] = "infeasible: least-squares forces without the cone"
    tau = g[act] - (Jc.T @ lam)[act]
    return tau, info
