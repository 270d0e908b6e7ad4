// wbqp native core: the strict-priority hierarchy solver. See hqp.hpp for the problem and
// the method, docs/hqp.md for the argument. Compile with -DWBQP_TRACE to print each
// active-set iteration to stderr (for debugging; never in the package build).
#include "hqp.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Householder>
#include <Eigen/Jacobi>
#include <algorithm>
#include <cmath>
#ifdef WBQP_TRACE
#include <cstdio>
#define TRACE(...) std::fprintf(stderr, __VA_ARGS__)
#else
#define TRACE(...)
#endif

namespace wbqp {

namespace {
constexpr double kSqrtEps = 1.4901161193847656e-08;
constexpr double kEps = 2.220446049250313e-16;
constexpr double kGradedGain = 1e-6;  // see graded_pays
// A level whose row norms (in cost units) span more than this is solved with the careful
// kernels: ranks by the rows first, residuals summed in long double, steps row by row
constexpr double kGradedSpan = 1e4;
constexpr double kEpsLong = 1.0842021724855044e-19;  // x86's 80-bit long double
constexpr double kConstantRow = 1e-9;  // see level_qp: a unit row with less in the free coordinates is constant there

inline bool holds(double gx, double lo, double hi, double tol) {
  return gx >= lo - tol * (1.0 + std::abs(lo)) && gx <= hi + tol * (1.0 + std::abs(hi));
}
inline void grow(MatrixXd& m, Index rows, Index cols) {
  if (m.rows() < rows || m.cols() < cols) m.resize(std::max(rows, m.rows()), std::max(cols, m.cols()));
}
inline void grow(VectorXd& v, Index size) {
  if (v.size() < size) v.resize(size);
}

// The Householder reflection H = I − τ v vᵀ, v = [1; ess] (ess: m − 1 entries), applied to the
// columns (left) or rows (right) of a column-major block, with Eigen's packet dot and axpy.
// On the small blocks of this solver they run fewer instructions than Eigen's
// applyHouseholderOn*, which goes through its general matrix-vector product and then a
// rank-1 update: 9 % fewer on a bounded solve of benchmarks/hqp_random.py (callgrind).
template <class Block>
inline void reflect_left(Block&& a, const double* ess, double tau) {
  const Index m = a.rows() - 1;
  if (tau == 0.0 || a.rows() == 0) return;
  const Eigen::Map<const VectorXd> v(ess, m);
  for (Index c = 0; c < a.cols(); ++c) {
    double* col = &a.coeffRef(0, c);
    Eigen::Map<VectorXd> tail(col + 1, m);
    const double s = tau * (col[0] + v.dot(tail));
    col[0] -= s;
    tail -= s * v;
  }
}
template <class Block>
inline void reflect_right(Block&& a, const double* ess, double tau, double* work) {
  const Index m = a.cols() - 1, k = a.rows();
  if (tau == 0.0 || a.cols() == 0) return;
  Eigen::Map<VectorXd> t(work, k);
  t = a.col(0);
  for (Index j = 0; j < m; ++j) t += ess[j] * a.col(j + 1);
  t *= tau;
  a.col(0) -= t;
  for (Index j = 0; j < m; ++j) a.col(j + 1) -= ess[j] * t;
}
}  // namespace

// ------------------------------------------------------------------ PivotedQR
void PivotedQR::reserve(Index max_rows, Index max_cols) {
  grow(a, max_rows, max_cols);
  grow(tau, max_cols);
  grow(norms, max_cols);
  grow(norms0, max_cols);
  grow(own, max_cols);
  grow(work, std::max(max_rows, max_cols) + 1);
  if (perm.size() < max_cols) perm.resize(max_cols);
}

void PivotedQR::compute(const Eigen::Ref<const MatrixXd>& m, double rank_tol, bool pivot, const Index* block_ends,
                        bool graded) {
  rows = m.rows();
  cols = m.cols();
  a.topLeftCorner(rows, cols) = m;
  auto A = a.topLeftCorner(rows, cols);
  const Index kmax = std::min(rows, cols);
  for (Index j = 0; j < cols; ++j) {
    perm[j] = j;
    norms[j] = norms0[j] = own[j] = A.col(j).norm();
  }
  rank = rank0 = 0;
  double r00 = 0.0;
  bool past0 = false;
  Index block_start = 0, block_end = block_ends ? *block_ends : cols;
  for (Index j = 0; j < kmax; ++j) {
    while (block_ends && j == block_end) {  // the next block: its own pivots and its own largest one
      block_start = j;
      block_end = *++block_ends;
    }
    Index p = j;
    if (pivot) {
      for (Index c = j + 1; c < block_end; ++c)
        if (norms[c] > norms[p]) p = c;
    }
    double cn = A.col(p).tail(rows - j).norm();
    if (j == block_start) r00 = cn;
    if (past0 || !(cn > rank_tol * r00) || cn == 0.0) {
      if (!graded) break;
      past0 = true;
      // past the largest pivot's rule: the largest column still above rank_tol of its own norm
      // (the first columns that pass are those the rule above would take, so rank0 is its rank)
      for (;;) {
        p = -1;
        for (Index c = j; c < block_end; ++c)
          if (norms[c] > rank_tol * own[c] && (p < 0 || norms[c] > norms[p])) p = c;
        if (p < 0) break;
        cn = A.col(p).tail(rows - j).norm();
        if (cn > rank_tol * own[p]) break;
        norms[p] = 0.0;  // its downdated norm was stale: dependent after all
      }
      if (p < 0) break;
    } else {
      rank0 = j + 1;
    }
    if (p != j) {
      A.col(j).swap(A.col(p));
      std::swap(perm[j], perm[p]);
      std::swap(norms[j], norms[p]);
      std::swap(norms0[j], norms0[p]);
      std::swap(own[j], own[p]);
    }
    double beta;
    A.col(j).tail(rows - j).makeHouseholderInPlace(tau[j], beta);
    A(j, j) = beta;
    if (j + 1 < cols)
      reflect_left(A.bottomRightCorner(rows - j, cols - j - 1), &A.coeffRef(j + 1, j), tau[j]);
    rank = j + 1;
    if (pivot) {  // LAPACK's norm downdate, recomputed where cancellation would spoil it
      for (Index c = j + 1; c < cols; ++c) {
        if (norms[c] == 0.0) continue;
        double t = std::abs(A(j, c)) / norms[c];
        t = std::max(0.0, (1.0 + t) * (1.0 - t));
        const double ratio = norms[c] / norms0[c];
        if (t * ratio * ratio <= kSqrtEps) {
          norms[c] = norms0[c] = A.col(c).tail(rows - j - 1).norm();
        } else {
          norms[c] *= std::sqrt(t);
        }
      }
    }
  }
}

void PivotedQR::compute_transpose(const Eigen::Ref<const MatrixXd>& m, double rank_tol, const Index* block_ends,
                                  bool graded) {
  // the transpose copied first, so that compute() sees a plain block
  grow(a, m.cols(), m.rows());
  rows = m.cols();
  cols = m.rows();
  a.topLeftCorner(rows, cols) = m.transpose();
  compute(a.topLeftCorner(rows, cols), rank_tol, true, block_ends, graded);
}

void PivotedQR::apply_qt(Eigen::Ref<MatrixXd> v) const {
  for (Index j = 0; j < rank; ++j)
    reflect_left(v.bottomRows(rows - j), a.col(j).data() + j + 1, tau[j]);
}

void PivotedQR::apply_q(Eigen::Ref<MatrixXd> v, Index count) const {
  for (Index j = (count >= 0 ? count : rank) - 1; j >= 0; --j)
    reflect_left(v.bottomRows(rows - j), a.col(j).data() + j + 1, tau[j]);
}

void PivotedQR::apply_q_right(Eigen::Ref<MatrixXd> z, Index count) const {
  for (Index j = 0; j < (count >= 0 ? count : rank); ++j)
    reflect_right(z.rightCols(rows - j), a.col(j).data() + j + 1, tau[j], const_cast<double*>(work.data()));
}

// ------------------------------------------------------------------ LeastSquares
void LeastSquares::reserve(Index max_rows, Index max_cols) {
  const Index big = std::max(max_rows, max_cols);
  qr.reserve(big, big);
  qr2.reserve(big, big);
  grow(rhs, big);
  grow(u, big);
  grow(tmp, big);
  grow(gram, big, big);
  grow(gram_rhs, big);
  grow(w, big);
}

void LeastSquares::factor(const Eigen::Ref<const MatrixXd>& B, double rank_tol, const Index* block_ends, bool graded) {
  qr.compute_transpose(B, rank_tol, block_ends, graded);
}

void LeastSquares::solve_row_space(const Eigen::Ref<const VectorXd>& c, Eigen::Ref<VectorXd> u_out) {
  const Index k = qr.rank, m = qr.cols;
  if (k == 0) return;
  for (Index j = 0; j < m; ++j) rhs[j] = c[qr.perm[j]];
  if (k == m) {  // independent rows: R₁₁ᵀ u = Pᵀc
    u_out.head(k) = rhs.head(k);
    qr.a.topLeftCorner(k, k).triangularView<Eigen::Upper>().transpose().solveInPlace(u_out.head(k));
    return;
  }
  // dependent rows: min ‖R[:k]ᵀ u − Pᵀc‖ with R[:k]ᵀ (m × k) of full column rank
  gram.topLeftCorner(k, m) = qr.a.topLeftCorner(k, m).triangularView<Eigen::Upper>();
  qr2.compute_transpose(gram.topLeftCorner(k, m), 0.0);
  tmp.head(m) = rhs.head(m);
  qr2.apply_qt(tmp.head(m));
  for (Index j = 0; j < k; ++j) w[j] = tmp[j];
  qr2.a.topLeftCorner(k, k).triangularView<Eigen::Upper>().solveInPlace(w.head(k));
  for (Index j = 0; j < k; ++j) u_out[qr2.perm[j]] = w[j];
}

double LeastSquares::solve_damped(const Eigen::Ref<const VectorXd>& c_perm, double lam, double radius,
                                  Eigen::Ref<VectorXd> u_out) {
  const Index k = qr.rank, m = qr.cols;
  // Rt = R[:k, :] (k × m), copied dense; normal equations (Rt Rtᵀ + α I) u = Rt c
  MatrixXd& L = qr2.a;  // scratch (qr2 is free here): Rt, then the Cholesky factor
  L.topLeftCorner(k, m) = qr.a.topLeftCorner(k, m).triangularView<Eigen::Upper>();
  gram_rhs.head(k).noalias() = L.topLeftCorner(k, m) * c_perm.head(m);
  MatrixXd& G = gram;
  G.topLeftCorner(k, k).noalias() = L.topLeftCorner(k, m) * L.topLeftCorner(k, m).transpose();
  for (Index i = 0; i < k; ++i) w[i] = G(i, i);
  double alpha = lam * lam;
  const double dmax = k ? w.head(k).maxCoeff() : 1.0;
  for (int it = 0; it < 30; ++it) {
    L.topLeftCorner(k, k) = G.topLeftCorner(k, k);
    for (Index i = 0; i < k; ++i) L(i, i) = w[i] + alpha;
    Eigen::Ref<MatrixXd> Lk(L.topLeftCorner(k, k));
    Eigen::LLT<Eigen::Ref<MatrixXd>> llt(Lk);
    if (llt.info() != Eigen::Success) {
      alpha = std::max(alpha * 10.0, 1e-12 * std::max(dmax, 1.0));
      continue;
    }
    u_out.head(k) = gram_rhs.head(k);
    llt.solveInPlace(u_out.head(k));
    const double nu = u_out.head(k).norm();
    if (nu <= radius * (1.0 + 1e-6)) return std::sqrt(alpha);
    tmp.head(k) = u_out.head(k);
    llt.matrixL().solveInPlace(tmp.head(k));
    alpha += (nu * nu / tmp.head(k).squaredNorm()) * (nu - radius) / radius;
  }
  return std::sqrt(alpha);
}

void LeastSquares::expand(const Eigen::Ref<const VectorXd>& uk, Eigen::Ref<VectorXd> z) {
  const Index k = qr.rank;
  z.head(k) = uk.head(k);
  z.tail(qr.rows - k).setZero();
  qr.apply_q(z);
}

void LeastSquares::min_norm(const Eigen::Ref<const MatrixXd>& B, const Eigen::Ref<const VectorXd>& c,
                            double rank_tol, Eigen::Ref<VectorXd> z, bool graded) {
  const Index m = B.rows(), n = B.cols();
  if (m >= n && !graded) {
    qr2.compute(B, rank_tol, true);
    if (qr2.rank == n) {  // z = P R⁻¹ (Qᵀc)[:n]
      tmp.head(m) = c;
      qr2.apply_qt(tmp.head(m));
      qr2.a.topLeftCorner(n, n).triangularView<Eigen::Upper>().solveInPlace(tmp.head(n));
      for (Index j = 0; j < n; ++j) z[qr2.perm[j]] = tmp[j];
      return;
    }
  }
  factor(B, rank_tol, nullptr, graded);
  z.setZero();
  if (qr.rank == 0) return;
  solve_row_space(c, u.head(qr.rank));
  expand(u.head(qr.rank), z);
}

// ------------------------------------------------------------------ smallest_singular_value
double smallest_singular_value(const double* R, Index ld, Index k, double* a, double* b) {
  if (k == 0) return kInf;
  auto at = [R, ld](Index i, Index j) { return R[i + j * ld]; };
  // v ← v/‖v‖; returns ‖v‖, or −1 when it is zero or not finite (a solve overflowed: R is singular)
  auto normalize = [k](double* v) {
    double sq = 0.0;
    for (Index i = 0; i < k; ++i) sq += v[i] * v[i];
    const double nrm = std::sqrt(sq);
    if (!(nrm > 0.0) || !std::isfinite(nrm)) return -1.0;
    for (Index i = 0; i < k; ++i) v[i] /= nrm;
    return nrm;
  };
  // LINPACK's start: Rᵀa = e, e_j = ±1 of the sign that makes |a_j| = (1 + |Σ_{i<j} R_ij a_i|)/|R_jj|
  for (Index j = 0; j < k; ++j) {
    double t = 0.0;
    for (Index i = 0; i < j; ++i) t += at(i, j) * a[i];
    a[j] = ((t >= 0.0 ? -1.0 : 1.0) - t) / at(j, j);
  }
  if (normalize(a) < 0.0) return 0.0;
  // two steps of inverse iteration: b = R⁻¹a, a = R⁻ᵀb; every ratio is a lower bound on ‖R⁻¹‖ = 1/σ_min
  double est = 0.0;
  for (int it = 0; it < 2; ++it) {
    for (Index j = k - 1; j >= 0; --j) {
      double t = a[j];
      for (Index i = j + 1; i < k; ++i) t -= at(j, i) * b[i];
      b[j] = t / at(j, j);
    }
    if (normalize(b) < 0.0) return 0.0;
    for (Index j = 0; j < k; ++j) {
      double t = b[j];
      for (Index i = 0; i < j; ++i) t -= at(i, j) * a[i];
      a[j] = t / at(j, j);
    }
    est = normalize(a);
    if (est < 0.0) return 0.0;
  }
  return 1.0 / est;
}

// ------------------------------------------------------------------ WorkingSetQR
void WorkingSetQR::reserve(Index max_vars, Index max_k) {
  grow(Q, max_vars, max_vars);
  grow(R, max_vars, max_vars);
  grow(KQ, max_k, max_vars);
  grow(v, max_vars);
  grow(work, std::max(max_vars, max_k) + 1);
}

void WorkingSetQR::init(const Eigen::Ref<const MatrixXd>& K) {
  nk = K.rows();
  nvar = K.cols();
  size = 0;
  Q.topLeftCorner(nvar, nvar).setIdentity();
  KQ.topLeftCorner(nk, nvar) = K;
}

bool WorkingSetQR::add(const Eigen::Ref<const VectorXd>& g, double tol) {
  const Index w = size;
  if (w >= nvar) return false;
  v.head(nvar).noalias() = Q.topLeftCorner(nvar, nvar).transpose() * g;
  const double tail = v.segment(w, nvar - w).norm();
  if (!(tail > tol)) return false;
  double tau, beta;
  v.segment(w, nvar - w).makeHouseholderInPlace(tau, beta);
  const Index m = nvar - w;
  reflect_right(Q.block(0, w, nvar, m), v.data() + w + 1, tau, work.data());
  if (nk) reflect_right(KQ.block(0, w, nk, m), v.data() + w + 1, tau, work.data());
  R.block(0, w, w, 1) = v.head(w);
  R(w, w) = beta;
  size = w + 1;
  return true;
}

void WorkingSetQR::remove(Index j) {
  const Index w = size;
  for (Index col = j; col + 1 < w; ++col) R.block(0, col, col + 2, 1) = R.block(0, col + 1, col + 2, 1);
  // R is upper Hessenberg from column j: rotate rows (i, i+1) back to triangular
  for (Index i = j; i + 1 < w; ++i) {
    Eigen::JacobiRotation<double> G;
    G.makeGivens(R(i, i), R(i + 1, i), &R(i, i));
    R(i + 1, i) = 0.0;
    if (i + 1 < w - 1) R.block(0, i + 1, w, w - 2 - i).applyOnTheLeft(i, i + 1, G.adjoint());
    Q.topLeftCorner(nvar, nvar).applyOnTheRight(i, i + 1, G);
    if (nk) KQ.topLeftCorner(nk, nvar).applyOnTheRight(i, i + 1, G);
  }
  size = w - 1;
}

double WorkingSetQR::outside(const Eigen::Ref<const VectorXd>& g) {
  const Index w = size;
  v.head(nvar - w).noalias() = Q.block(0, w, nvar, nvar - w).transpose() * g;
  return v.head(nvar - w).norm();
}

// ------------------------------------------------------------------ HierarchySolver
void HierarchySolver::reserve(Index n, const LevelView& hard, const std::vector<LevelView>& levels) {
  Index rows = hard.m_in, eq = 0, lvl_in = 0, lvl_eq = 0;
  for (const auto& l : levels) {
    rows += l.m_in;
    eq += l.m_eq;
    lvl_in = std::max(lvl_in, l.m_in);
    lvl_eq = std::max(lvl_eq, l.m_eq);
  }
  lvl_in = std::max(lvl_in, hard.m_in);  // phase 1 treats the hard rows as a level's own rows
  // every size a buffer depends on is a capacity here: a level with more equality rows than any
  // before grows the workspace even when the total does not (that once overran M_ and ls_)
  if (n <= cap_n_ && rows <= cap_rows_ && eq <= cap_eq_ && lvl_in <= cap_lvl_in_ && lvl_eq <= cap_lvl_eq_ &&
      hard.m_eq <= cap_hard_eq_ && level_row0_.capacity() >= levels.size() + 1 && warm_.size() >= levels.size() + 2)
    return;
  cap_n_ = std::max(n, cap_n_);
  cap_rows_ = std::max(rows, cap_rows_);
  cap_eq_ = std::max(eq, cap_eq_);
  cap_lvl_in_ = std::max(lvl_in, cap_lvl_in_);
  cap_lvl_eq_ = std::max(lvl_eq, cap_lvl_eq_);
  cap_hard_eq_ = std::max(hard.m_eq, cap_hard_eq_);
  const Index N = cap_n_, R = cap_n_ + cap_lvl_in_;
  const Index me = std::max<Index>(std::max(cap_lvl_eq_, cap_hard_eq_), 1);
  const Index nk = std::max(me, N) + cap_lvl_in_ + N;
  const Index nc = cap_rows_ + 1;
  grow(G_, cap_rows_ + 1, N);
  rows_.reserve(cap_rows_ + 1);
  grow(Aeq_, cap_eq_ + 1, N);
  grow(beq_, cap_eq_ + 1);
  grow(Ah_, cap_hard_eq_ + 1, N);
  grow(bh_, cap_hard_eq_ + 1);
  grow(ah_norm_, cap_hard_eq_ + 1);
  grow(x0_, N);
  grow(xfull_, N);
  grow(sv_a_, std::max(me, N) + 1);
  grow(sv_b_, std::max(me, N) + 1);
  grow(xtry_, N);
  grow(zx_, std::max(N, nc));
  grow(Z_, N, N);
  grow(Zalt_, N, N);
  grow(Zalt2_, N, N);
  grow(M_, std::max(me, N) + cap_lvl_in_, N);
  grow(c_, std::max(me, N) + cap_lvl_in_);
  grow(z_, N);
  grow(u_, std::max(me, N) + 1);
  grow(off_, std::max(me, N) + 1);
  ls_.reserve(std::max(me, N) + 1, N + 1);
  fqr_.reserve(N + 1, std::max(me, N) + cap_lvl_in_ + 1);
  kqr_.reserve(std::max(me, N) + 1, N + 1);
  grow(F_, std::max(me, N) + cap_lvl_in_ + 1, N + 1);
  grow(K_, nk, R);
  grow(d_, nk);
  grow(Gq_, nc, R);
  grow(loq_, nc);
  grow(hiq_, nc);
  grow(w_, R);
  grow(p_, R);
  grow(grad_, R);
  grow(gq_w_, nc);
  grow(gq_p_, nc);
  grow(target_, R + 1);
  grow(nu_, R + 1);
  cand_.reserve(nc);
  act_.reserve(nc);
  excluded_.reserve(nc);
  mu_.reserve(R + 1);
  grow(rgrad_, R);
  grow(ry_, R);
  grow(wsettle_, R);
  in_w_.reserve(nc);
  unproven_.reserve(nc);
  skipped_.reserve(nc);
  work_.reserve(R + 1);
  wqr_.reserve(R, nk);
  grow(res_, nk);
  if (acc_.size() < static_cast<size_t>(nk)) acc_.resize(nk);
  grow(v_, std::max(nk, R));
  eq_ls_.reserve(std::max(nk, R), R);
  level_row0_.reserve(levels.size() + 1);
  block_ends_.reserve(levels.size() + 1);
  level_rows_.reserve(levels.size() + 1);
  level_eq0_.reserve(levels.size() + 1);
  level_eqn_.reserve(levels.size() + 1);
  damping_.reserve(levels.size() + 1);
  step_limit_.reserve(levels.size() + 1);
  sv_eps_.reserve(levels.size() + 1);
  sv_lam_.reserve(levels.size() + 1);
  sv_step_.reserve(levels.size() + 1);
  row_scale_.reserve(levels.size() + 1);
  careful_.reserve(levels.size() + 1);
  lookup_.reserve(cap_rows_ + 1);
  own_.reserve(cap_rows_ + 1);
  grow(gx_, cap_rows_ + 1);
  grow(tmp_, std::max(R, nk) + 1);
  grow(tmp2_, R + 1);
  if (warm_.size() < levels.size() + 2) {
    warm_.resize(levels.size() + 2);
    warm_fails_.resize(levels.size() + 2, 0);
    warm_skip_.resize(levels.size() + 2, 0);
  }
  for (auto& w : warm_) w.reserve(R + 1);
  cap_levels_ = std::max<Index>(cap_levels_, static_cast<Index>(levels.size()));
  prev_work_.reserve(R + 1);
}

void HierarchySolver::load(Index n, const LevelView& hard, const std::vector<LevelView>& levels) {
  n_ = n;
  n_rows_ = 0;
  rows_.clear();
  hard_zero_infeasible_ = false;
  auto add_rows = [&](const double* C, const double* lo, const double* hi, Index m, const double* w, int owner) {
    for (Index i = 0; i < m; ++i) {
      Eigen::Map<const VectorXd> g(C + i * n, n);
      const double nrm = g.norm();
      const double weight = w ? w[i] : 1.0;
      Row row{lo ? lo[i] : -kInf, hi ? hi[i] : kInf, nrm, weight, owner, 0, -1, 1.0};
      Index nonzero = 0, at = -1;
      for (Index j = 0; j < n; ++j)
        if (g[j] != 0.0) {
          ++nonzero;
          at = j;
        }
      if (nonzero == 1) {
        row.unit = at;
        row.sign = g[at] > 0.0 ? 1.0 : -1.0;
      }
      if (owner >= 0 && !(weight > 0.0)) row.state = 2;  // a weightless row costs nothing and binds nothing
      if (nrm > 0.0) {
        G_.row(n_rows_).head(n) = g.transpose() / nrm;
        row.lo /= nrm;
        row.hi /= nrm;
        row.weight = weight * nrm;
      } else {
        G_.row(n_rows_).head(n).setZero();
        const bool ok = row.lo <= 0.0 && row.hi >= 0.0;
        if (owner < 0 && !ok) hard_zero_infeasible_ = true;
        row.state = 2;  // a zero row binds no x
      }
      rows_.push_back(row);
      ++n_rows_;
    }
  };
  add_rows(hard.C, hard.lower, hard.upper, hard.m_in, nullptr, -1);
  level_row0_.clear();
  level_rows_.clear();
  level_eq0_.clear();
  level_eqn_.clear();
  damping_.clear();
  step_limit_.clear();
  sv_eps_.clear();
  sv_lam_.clear();
  sv_step_.clear();
  row_scale_.clear();
  careful_.clear();
  Index eq = 0;
  for (size_t k = 0; k < levels.size(); ++k) {
    const LevelView& l = levels[k];
    level_row0_.push_back(n_rows_);
    level_rows_.push_back(l.m_in);
    add_rows(l.C, l.lower, l.upper, l.m_in, l.weights ? l.weights + l.m_eq : nullptr, static_cast<int>(k));
    level_eq0_.push_back(eq);
    level_eqn_.push_back(l.m_eq);
    // the span of the level's row norms in cost units (its damping counts as rows of norm λ)
    double lo = l.damping > 0.0 ? l.damping : kInf, hi = l.damping, scale = 0.0;
    for (Index i = 0; i < l.m_eq; ++i, ++eq) {
      const double w = l.weights ? l.weights[i] : 1.0;
      Eigen::Map<const VectorXd> a(l.A + i * n, n);
      Aeq_.row(eq).head(n) = w * a.transpose();
      beq_[eq] = w * l.b[i];
      const double nrm = std::abs(w) * a.norm();
      if (nrm > 0.0) lo = std::min(lo, nrm), hi = std::max(hi, nrm);
      scale = std::max(scale, nrm);
    }
    damping_.push_back(l.damping);
    step_limit_.push_back(l.step_limit);
    sv_eps_.push_back(l.singular_threshold);
    sv_lam_.push_back(l.singular_damping);
    sv_step_.push_back(l.singular_step);
    row_scale_.push_back(scale);  // s: the filter's scale, in the full space (a projection only shrinks rows)
    for (Index i = level_row0_.back(); i < n_rows_; ++i)
      if (rows_[i].weight > 0.0) lo = std::min(lo, rows_[i].weight), hi = std::max(hi, rows_[i].weight);
    careful_.push_back(hi > kGradedSpan * lo);
  }
  n_hard_eq_ = 0;
  for (Index i = 0; i < hard.m_eq; ++i) {
    Eigen::Map<const VectorXd> a(hard.A + i * n, n);
    const double nrm = a.norm();
    if (nrm > 0.0) {
      Ah_.row(n_hard_eq_).head(n) = a.transpose() / nrm;
      bh_[n_hard_eq_] = hard.b[i] / nrm;
      ah_norm_[n_hard_eq_] = nrm;
      ++n_hard_eq_;
    } else if (std::abs(hard.b[i]) > s_.hard_tol) {
      hard_zero_infeasible_ = true;
    }
  }
  raw_hard_ = hard;
}

bool HierarchySolver::feasible_rows(const Eigen::Ref<const VectorXd>& x, int owner, int state) {
  gx_.head(n_rows_).noalias() = G_.topLeftCorner(n_rows_, n_) * x;
  for (Index i = 0; i < n_rows_; ++i) {
    const Row& row = rows_[i];
    if (row.state != state || (owner != kAnyOwner && row.owner != owner)) continue;
    if (!holds(gx_[i], row.lo, row.hi, s_.feas_tol)) return false;
  }
  return true;
}

void HierarchySolver::shrink_basis(const PivotedQR& qr, Index count) {
  // Z ← Z·Q[:, k:], Q the first k reflectors of a factorisation of the frozen rows' transpose
  // (k = count, or its rank): by forming Q[:, k:] (then one product), or by applying the
  // reflectors to Z from the right, whichever costs fewer flops
  const Index k = count >= 0 ? count : qr.rank, n = n_, nf = r_ - k;
  if (k == 0) return;
  const bool form = z_identity_ || (k * nf + n * nf) < n * k;
  if (form) {
    auto Q2 = (z_identity_ ? Z_ : Zalt_).topLeftCorner(r_, nf);
    Q2.setZero();
    Q2.bottomRows(nf).setIdentity();
    qr.apply_q(Q2, k);
    if (!z_identity_) {
      Zalt2_.topLeftCorner(n, nf).noalias() = Z_.topLeftCorner(n, r_) * Q2;
      Z_.swap(Zalt2_);
    }
    z_identity_ = false;
  } else {
    qr.apply_q_right(Z_.topLeftCorner(n, r_), k);
    for (Index j = 0; j < nf; ++j) Z_.col(j).head(n) = Z_.col(k + j).head(n);
  }
  r_ = nf;
}

void HierarchySolver::to_free(const Eigen::Ref<const MatrixXd>& rows, Eigen::Ref<MatrixXd> out) const {
  if (z_identity_)
    out = rows;
  else
    out.noalias() = rows * Z_.topLeftCorner(n_, r_);
}

void HierarchySolver::free_coords(const Eigen::Ref<const VectorXd>& x, Eigen::Ref<VectorXd> out) const {
  if (z_identity_)
    out = x;
  else
    out.noalias() = Z_.topLeftCorner(n_, r_).transpose() * x;
}

void HierarchySolver::add_free_step(const Eigen::Ref<const VectorXd>& y, Eigen::Ref<VectorXd> x) const {
  if (z_identity_)
    x += y;
  else
    x.noalias() += Z_.topLeftCorner(n_, r_) * y;
}

double HierarchySolver::level_cost(int k, const Eigen::Ref<const VectorXd>& x) {
  double f = 0.0;
  const Index e0 = level_eq0_[k], me = level_eqn_[k];
  if (me) {
    res_.head(me) = -beq_.segment(e0, me);
    res_.head(me).noalias() += Aeq_.block(e0, 0, me, n_) * x;
    f += 0.5 * res_.head(me).squaredNorm();
  }
  const Index r0 = level_row0_[k], mi = level_rows_[k];
  for (Index i = r0; i < r0 + mi; ++i) {
    const Row& row = rows_[i];
    if (!(row.weight > 0.0)) continue;
    const double gx = row.norm > 0.0 ? G_.row(i).head(n_).dot(x) : 0.0;  // a zero row keeps its raw bounds
    const double wv = row.weight * (std::max(0.0, row.lo - gx) + std::max(0.0, gx - row.hi));
    f += 0.5 * wv * wv;
  }
  return f;
}

bool HierarchySolver::hard_rows_hold(const Eigen::Ref<const VectorXd>& x) const {
  const Index n = n_;
  for (Index i = 0; i < raw_hard_.m_eq; ++i) {
    const double b = raw_hard_.b[i];
    if (!(std::abs(Eigen::Map<const VectorXd>(raw_hard_.A + i * n, n).dot(x) - b) <= s_.hard_tol * (1.0 + std::abs(b))))
      return false;
  }
  for (Index i = 0; i < raw_hard_.m_in; ++i) {
    const double cx = Eigen::Map<const VectorXd>(raw_hard_.C + i * n, n).dot(x);
    if (raw_hard_.lower && cx < raw_hard_.lower[i] - s_.hard_tol * (1.0 + std::abs(raw_hard_.lower[i]))) return false;
    if (raw_hard_.upper && cx > raw_hard_.upper[i] + s_.hard_tol * (1.0 + std::abs(raw_hard_.upper[i]))) return false;
  }
  return true;
}

double HierarchySolver::hard_violation(const Eigen::Ref<const VectorXd>& x) const {
  const Index n = n_;
  double v = 0.0;
  for (Index i = 0; i < raw_hard_.m_eq; ++i)
    v = std::max(v, std::abs(Eigen::Map<const VectorXd>(raw_hard_.A + i * n, n).dot(x) - raw_hard_.b[i]));
  for (Index i = 0; i < raw_hard_.m_in; ++i) {
    const double cx = Eigen::Map<const VectorXd>(raw_hard_.C + i * n, n).dot(x);
    if (raw_hard_.lower) v = std::max(v, raw_hard_.lower[i] - cx);
    if (raw_hard_.upper) v = std::max(v, cx - raw_hard_.upper[i]);
  }
  return v;
}

void HierarchySolver::solve(Index n, const LevelView& hard, const std::vector<LevelView>& levels, Result& out) {
  solve_levels(n, hard, levels, out);
  if (out.code == kOk && !hard_rows_hold(out.x)) {
    // A warm start must not cost a hard row: if the warm-started solve left one beyond hard_tol,
    // solve again from no working sets (deterministic: the same inputs and state take the same path)
    reset();
    solve_levels(n, hard, levels, out);
    out.cold_retry = true;
  }
  // finite input gives finite x (the Python side refuses anything else); the guard below
  // keeps a numerical breakdown from ever reaching the caller as NaN
  const bool partial_bad = out.code == kLevelFailed && !out.partial.allFinite();
  if (!out.x.allFinite() || partial_bad) {
    out.code = kNonFinite;
    out.message = "the solve produced a non-finite x";
    out.x.setZero();
    out.costs.setZero();
    out.hard_violation = hard_violation(out.x);
  }
}

void HierarchySolver::solve_levels(Index n, const LevelView& hard, const std::vector<LevelView>& levels, Result& out) {
  reserve(n, hard, levels);
  load(n, hard, levels);
  const int p = static_cast<int>(levels.size());
  out.code = kOk;
  out.cold_retry = false;
  out.failed_level = 0;
  out.iterations = 0;
  out.qp_levels = 0;
  out.minimum_norm = true;
  out.message.clear();
  if (out.message.capacity() < 255) out.message.reserve(255);  // a failure's message allocates nothing
  out.x.resize(n);
  out.partial.resize(n);  // sized with x: a failed level's partial solution allocates nothing either
  out.costs.resize(p);
  out.damping.resize(p);
  out.conditioning.resize(p);
  out.exact_step.resize(p);
  out.damping.setZero();
  out.conditioning.setConstant(std::numeric_limits<double>::quiet_NaN());
  out.exact_step.setConstant(std::numeric_limits<double>::quiet_NaN());
  out.filtered = false;
  for (int k = 0; k < p; ++k) out.filtered = out.filtered || (sv_eps_[k] > 0.0 && sv_lam_[k] > 0.0);
  auto x0 = x0_.head(n);
  x0.setZero();
  r_ = n;
  z_identity_ = true;
  prev_work_.clear();

  auto infeasible = [&](const char* why) {
    out.code = kInfeasibleHard;
    out.message = why;
    out.x.setZero();
    out.costs.setZero();
    out.hard_violation = hard_violation(out.x);
  };
  if (hard_zero_infeasible_) return infeasible("a hard row with zero coefficients excludes its right-hand side");

  // 1. hard equalities: x₀ their minimum-norm solution, Z their nullspace
  if (n_hard_eq_) {
    ls_.factor(Ah_.topLeftCorner(n_hard_eq_, n), s_.rank_tol);
    if (ls_.qr.rank) {
      ls_.solve_row_space(bh_.head(n_hard_eq_), u_.head(ls_.qr.rank));
      ls_.expand(u_.head(ls_.qr.rank), x0);
    }
    for (Index i = 0; i < n_hard_eq_; ++i) {
      const double res = std::abs(Ah_.row(i).head(n).dot(x0) - bh_[i]);
      if (res > s_.hard_tol * (1.0 + std::abs(bh_[i])) * 100.0)
        return infeasible("the hard equality rows are inconsistent");
    }
    shrink_basis(ls_.qr);
  }

  // 2. the hard inequalities form the set 𝓘; if x₀ breaks them, phase 1 minimises their violation
  for (Index i = 0; i < hard.m_in; ++i)
    if (rows_[i].state == 0) rows_[i].state = 1;
  bool phase1 = false;
  if (hard.m_in && !feasible_rows(x0, kAnyOwner, 1)) {
    phase1 = true;
    for (Index i = 0; i < hard.m_in; ++i)
      if (rows_[i].state == 1) rows_[i].state = 0;
    if (!level_qp(-1, 0, 0.0, 0, false, out)) return infeasible("the search for a point of the hard rows did not converge");
    add_free_step(w_.head(r_), x0);
    gx_.head(hard.m_in).noalias() = G_.topLeftCorner(hard.m_in, n) * x0;
    for (Index i = 0; i < hard.m_in; ++i) {
      Row& row = rows_[i];
      if (row.state != 0) continue;
      if (!holds(gx_[i], row.lo, row.hi, s_.hard_tol)) return infeasible("the hard rows admit no solution");
      row.state = 1;
    }
  }

  // 3. the levels
  Index prefix_done = 0;
  {
    // the first undamped equality-only levels that fit in the free coordinates, as one block:
    // independent rows are all met exactly, whatever their order
    Index rows = 0, k = 0;
    double radius = kInf;
    while (k < p && level_rows_[k] == 0 && damping_[k] == 0.0 && rows + level_eqn_[k] <= r_) {
      rows += level_eqn_[k];
      radius = std::min(radius, step_limit_[k]);
      ++k;
    }
    // a step limit bounds the level's component of the whole x; phase 1 may have given x₀ one,
    // which the merged block's step does not see: then the levels go one by one
    if (k > 1 && rows > 0 && !(phase1 && radius < kInf)) {
      // one QR of the block's transpose, pivoting within each level's rows: its first s_j
      // reflectors factor levels 1..j as the cascade would, and the forward substitution's
      // first s_j entries are their least-squares step, so every prefix is read off it
      block_ends_.clear();
      for (int j = 0; j < k; ++j) block_ends_.push_back((j ? block_ends_.back() : 0) + level_eqn_[j]);
      const Index e0 = level_eq0_[0];
      to_free(Aeq_.block(e0, 0, rows, n), M_.topLeftCorner(rows, r_));
      c_.head(rows) = beq_.segment(e0, rows);
      c_.head(rows).noalias() -= Aeq_.block(e0, 0, rows, n) * x0;
      ls_.factor(M_.topLeftCorner(rows, r_), s_.rank_tol, block_ends_.data());
      if (ls_.qr.rank == rows) {
        // the filter: block j's diagonal block of R factors level j in the nullspace of the levels
        // before it (rank == rows), as the cascade would; a level it damps ends the prefix before it
        ls_.solve_row_space(c_.head(rows), u_.head(rows));
        int allowed = k;
        bool have_zx = false;
        const Index ld = ls_.qr.a.rows();
        for (int j = 0; j < k; ++j) {
          const Index s0 = j ? block_ends_[j - 1] : 0, mj = level_eqn_[j];
          double lam_f = filter_damping(j, ls_.qr.a.data() + s0 + s0 * ld, ld, mj, out);
          if (lam_f > 0.0 && sv_step_[j] > 0.0) {  // the gate: level j's exact step, x₀'s part included
            if (!have_zx) {
              free_coords(x0, zx_.head(r_));
              ls_.qr.apply_qt(zx_.head(r_));
              have_zx = true;
            }
            // independent rows: the row-space coordinates are R's, the weak direction sv_a_
            lam_f = filter_gate(j, std::abs(sv_a_.head(mj).dot(zx_.segment(s0, mj) + u_.segment(s0, mj))), lam_f, out);
          }
          if (lam_f > 0.0) {
            allowed = j;
            break;
          }
        }
        // the levels 1..j's point, if it keeps 𝓘 and their step limits
        auto prefix_holds = [&](int j) {
          const Index sj = block_ends_[j - 1];
          double lim = kInf;
          for (int i = 0; i < j; ++i) lim = std::min(lim, step_limit_[i]);
          if (u_.head(sj).squaredNorm() > lim * lim) return false;
          off_.head(rows).setZero();
          off_.head(sj) = u_.head(sj);
          ls_.expand(off_.head(rows), z_.head(r_));
          xtry_.head(n) = x0;
          add_free_step(z_.head(r_), xtry_.head(n));
          return feasible_rows(xtry_.head(n), kAnyOwner, 1);
        };
        int done = 0;
        if (allowed == k && prefix_holds(k)) {
          done = k;
        } else {
          const int top = allowed == k ? k - 1 : allowed;  // the longest prefix still to try
          while (done < top && prefix_holds(done + 1)) ++done;
          if (done) prefix_holds(done);  // xtry_ ← its point
        }
        if (done) {
          x0 = xtry_.head(n);
          shrink_basis(ls_.qr, block_ends_[done - 1]);
          prefix_done = done;
        }
      }
    }
  }
  for (int k = 0; k < p; ++k) {
    if (k < prefix_done) continue;
    const Index r0 = level_row0_[k], mi_all = level_rows_[k];
    Index mi = 0;
    for (Index i = r0; i < r0 + mi_all; ++i) mi += rows_[i].state == 0;
    const Index me = level_eqn_[k];
    if (r_ == 0 || (me == 0 && mi == 0)) continue;  // nothing this level can still change
    const Index e0 = level_eq0_[k];
    Index k_rank = 0;
    bool graded = false;  // the level takes rows below the largest pivot's rule (graded_pays)
    double lam = damping_[k];
    bool fills_free = false;  // M has full column rank: the level leaves no free coordinate
    bool damped_ls = false;   // the least-squares step was damped (zx_: Zᵀx₀ in the basis of M's QR)
    double lam_f = -1.0;      // the filter's λ_f once estimated (−1: not yet)
    z_.head(r_).setZero();
    if (me) {
      to_free(Aeq_.block(e0, 0, me, n), M_.topLeftCorner(me, r_));
      c_.head(me) = beq_.segment(e0, me);
      c_.head(me).noalias() -= Aeq_.block(e0, 0, me, n) * x0;
      // The rank is the rows' (the rule every freezing follows). On a level whose rows span
      // more than kGradedSpan a posture's QR of M can read it otherwise (seed 8 #57), so there
      // the rows decide first; on the others the QR of M alone decides a posture, as it agrees.
      const bool plain = damping_[k] == 0.0 && step_limit_[k] == kInf, posture = me >= r_ && plain;
      const bool rows_first = careful_[k] || !posture;
      if (rows_first) {
        ls_.factor(M_.topLeftCorner(me, r_), s_.rank_tol, nullptr, plain && careful_[k]);
        if (ls_.qr.rank > ls_.qr.rank0) graded = graded_pays(me);
        k_rank = ls_.qr.rank;
      }
      if (posture && (!rows_first || k_rank == r_)) {
        // at least as many rows as free coordinates and of full column rank: the level fixes
        // every free coordinate (nothing is left below it), by one QR of M
        PivotedQR& qr = ls_.qr2;
        qr.compute(M_.topLeftCorner(me, r_), rows_first ? 0.0 : s_.rank_tol, true);
        // σ(M) = σ(R): a level the filter damps takes the damped path below instead
        if (qr.rank == r_) {
          lam_f = filter_damping(k, qr.a.data(), qr.a.rows(), r_, out);
          v_.head(me) = c_.head(me);
          qr.apply_qt(v_.head(me));
          qr.a.topLeftCorner(r_, r_).triangularView<Eigen::Upper>().solveInPlace(v_.head(r_));
          for (Index j = 0; j < r_; ++j) z_[qr.perm[j]] = v_[j];
          if (lam_f > 0.0 && sv_step_[k] > 0.0) {
            // the level fixes every free coordinate: its step is Zᵀx₀ + z, and M's weak direction P sv_b_
            free_coords(x0, zx_.head(r_));
            double weak = 0.0;
            for (Index j = 0; j < r_; ++j) weak += sv_b_[j] * (zx_[qr.perm[j]] + z_[qr.perm[j]]);
            lam_f = filter_gate(k, std::abs(weak), lam_f, out);
          }
          if (lam_f == 0.0) {
            fills_free = true;
            k_rank = r_;
          } else {
            z_.head(r_).setZero();
          }
        }
      }
      if (!rows_first && !fills_free) {
        ls_.factor(M_.topLeftCorner(me, r_), s_.rank_tol);
        k_rank = ls_.qr.rank;
      }
      if (k_rank && !fills_free) {
        ls_.solve_row_space(c_.head(me), u_.head(k_rank));
        // damping and limit act on the level's component of the whole x (x₀'s included): off_
        bool have_off = false;
        auto level_offset = [&]() {
          if (have_off) return;
          free_coords(x0, zx_.head(r_));
          ls_.qr.apply_qt(zx_.head(r_));
          off_.head(k_rank) = zx_.head(k_rank);
          have_off = true;
        };
        if (lam_f < 0.0) {  // from the triangular factor solve_row_space used: R[:k] (independent rows) or R̃
          const PivotedQR& f = k_rank == me ? ls_.qr : ls_.qr2;
          lam_f = filter_damping(k, f.a.data(), f.a.rows(), k_rank, out);
          if (lam_f > 0.0 && sv_step_[k] > 0.0) {
            // the weak direction in the row-space coordinates u: sv_a_ for R (independent rows), else
            // P₂ sv_b_ for R̃ (R[:k]ᵀ P₂ = Q₂ R̃, u = P₂ w: R̃ maps w to the rows)
            level_offset();
            double weak = 0.0;
            if (k_rank == me) {
              weak = sv_a_.head(k_rank).dot(off_.head(k_rank) + u_.head(k_rank));
            } else {
              for (Index j = 0; j < k_rank; ++j) weak += sv_b_[j] * (off_[ls_.qr2.perm[j]] + u_[ls_.qr2.perm[j]]);
            }
            lam_f = filter_gate(k, std::abs(weak), lam_f, out);
          }
        }
        if (lam_f > 0.0) lam = std::hypot(damping_[k], lam_f);  // the two penalties add
        if (lam > 0.0 || step_limit_[k] < kInf) {
          level_offset();
          const double radius = step_limit_[k];
          if (lam > 0.0 || (off_.head(k_rank) + u_.head(k_rank)).squaredNorm() > radius * radius) {
            // Pᵀc + R[:k]ᵀ s: the right-hand side for u_total = s + u
            for (Index j = 0; j < me; ++j) v_[j] = c_[ls_.qr.perm[j]];
            v_.head(me).noalias() +=
                ls_.qr.a.topLeftCorner(k_rank, me).triangularView<Eigen::Upper>().transpose() * off_.head(k_rank);
            lam = ls_.solve_damped(v_.head(me), lam, radius, u_.head(k_rank));
            u_.head(k_rank) -= off_.head(k_rank);
            damped_ls = true;
          }
        }
        ls_.expand(u_.head(k_rank), z_.head(r_));
      }
    }
    xtry_.head(n) = x0;
    add_free_step(z_.head(r_), xtry_.head(n));
    bool ls_optimal = feasible_rows(xtry_.head(n), kAnyOwner, 1) && feasible_rows(xtry_.head(n), k, 0);
    if (ls_optimal && damped_ls && k_rank < r_) {
      // A damped level minimises ½λ²‖Zᵀx‖² over every free coordinate: its minimiser also puts
      // the part of Zᵀx outside M's row space at zero. The least-squares point (which leaves that
      // part to the levels below) is optimal only if that point keeps the rows too; otherwise a
      // row binds there and the QP prices it (held-out seed 8 #104: level 3, step-limited, at
      // 11.1127 on the least-squares point against 11.1061, the minimum with the bound it meets)
      v_.head(k_rank).setZero();
      v_.segment(k_rank, r_ - k_rank) = -zx_.segment(k_rank, r_ - k_rank);
      ls_.qr.apply_q(v_.head(r_));
      xfull_.head(n) = xtry_.head(n);
      add_free_step(v_.head(r_), xfull_.head(n));
      ls_optimal = feasible_rows(xfull_.head(n), kAnyOwner, 1) && feasible_rows(xfull_.head(n), k, 0);
    }
    if (ls_optimal) {
      // the least-squares point keeps 𝓘 and meets the level's inequalities: it is the optimum
      x0 = xtry_.head(n);
      for (Index i = r0; i < r0 + mi_all; ++i)
        if (rows_[i].state == 0) rows_[i].state = 1;
      out.damping[k] = damped_ls ? lam : 0.0;
      if (fills_free)
        r_ = 0;
      else if (k_rank)
        shrink_basis(ls_.qr);
      TRACE("after level %d least squares: hard violation %.3e, r %ld\n", k, hard_violation(x0), (long)r_);
      continue;
    }
    if (!level_qp(k, me, lam, k_rank, fills_free, out)) {
      out.code = kLevelFailed;
      out.failed_level = k + 1;
      out.partial = x0;
      out.message = "the active-set iterations did not converge";
      out.x = x0;
      for (int j = 0; j < p; ++j) out.costs[j] = level_cost(j, out.x);
      out.hard_violation = hard_violation(out.x);
      return;
    }
    add_free_step(w_.head(r_), x0);
    out.damping[k] = me && k_rank ? lam : 0.0;
    TRACE("after level %d QP: hard violation %.3e, r %ld\n", k, hard_violation(x0), (long)r_);
    // freeze: the equality residual, and the rows violated at the optimum keep their value
    Index nf = 0;
    if (me) {
      F_.topLeftCorner(me, r_) = M_.topLeftCorner(me, r_);
      nf = me;
    }
    Index violated = 0;
    if (mi) gx_.head(n_rows_).noalias() = G_.topLeftCorner(n_rows_, n) * x0;
    for (Index i = r0; i < r0 + mi_all; ++i) {
      Row& row = rows_[i];
      if (row.state != 0) continue;
      const double gx = gx_[i];
      if (holds(gx, row.lo, row.hi, s_.violated_tol)) {
        row.state = 1;
      } else {
        row.state = 2;
        to_free(G_.block(i, 0, 1, n), F_.block(nf, 0, 1, r_));
        F_.row(nf).head(r_) *= row.weight;  // in the units of the level's cost, as its equality rows
        ++nf;
        ++violated;
      }
    }
    if (violated == 0 && me && fills_free) {
      r_ = 0;
    } else if (violated == 0 && me) {
      // ls_ still holds the factorisation of M (the QP used its own workspaces)
      if (k_rank) shrink_basis(ls_.qr);
    } else if (nf) {
      fqr_.compute_transpose(F_.topLeftCorner(nf, r_), s_.rank_tol, nullptr, graded);
      shrink_basis(fqr_);
    }
  }

  // 4. the minimum-norm x of the last optimal set
  if (r_ > 0) {
    if (z_identity_) {
      xtry_.head(n).setZero();
    } else {
      zx_.head(r_).noalias() = Z_.topLeftCorner(n, r_).transpose() * x0;
      xtry_.head(n) = x0;
      xtry_.head(n).noalias() -= Z_.topLeftCorner(n, r_) * zx_.head(r_);
    }
    if (feasible_rows(xtry_.head(n), kAnyOwner, 1)) {
      x0 = xtry_.head(n);
    } else {
      if (level_qp(p, 0, 0.0, 0, false, out)) {
        add_free_step(w_.head(r_), x0);
      } else {
        out.minimum_norm = false;  // x₀ is optimal for every level; only the regularisation is missing
      }
    }
  }
  out.x = x0;
  for (int j = 0; j < p; ++j) out.costs[j] = level_cost(j, out.x);
  out.hard_violation = hard_violation(out.x);
  out.least_squares = out.qp_levels == 0;  // phase 1 and the final step count too
}

double HierarchySolver::filter_gate(int k, double step, double lam_f, Result& out) {
  // a weak direction that is not finite comes from an R the estimate found singular (σ̂ = 0): its
  // step is unbounded, and the gate is open
  if (!std::isfinite(step)) step = kInf;
  out.exact_step[k] = step;
  const double t = sv_step_[k] / step;
  return t < 1.0 ? lam_f * std::sqrt(1.0 - t * t) : 0.0;
}

double HierarchySolver::filter_damping(int k, const double* R, Index ld, Index size, Result& out) {
  const double eps = sv_eps_[k], lam_max = sv_lam_[k], scale = row_scale_[k];
  if (!(eps > 0.0 && lam_max > 0.0 && scale > 0.0) || size == 0) return 0.0;
  const double ratio = smallest_singular_value(R, ld, size, sv_a_.data(), sv_b_.data()) / scale;
  out.conditioning[k] = ratio;
  if (!(ratio < eps)) return 0.0;
  const double t = ratio / eps;
  return lam_max * scale * std::sqrt(1.0 - t * t);
}

// A level whose rows span from 1e8 down to 1e-8 has directions below rank_tol of its largest
// pivot that its own rows still determine to many digits (seed 9 #107 of the degenerate
// benchmark: singular values 5.3e8 … 0.128, and the direction of 0.128 carries 15 of the
// level's 83). Those rows are taken (the level is graded: its freezing judges each row against
// its own norm too) when they lower the level's least-squares cost by more than
// kGradedGain·max(1, f); otherwise the level keeps the largest-pivot rule and leaves them to the
// levels below: a level must not spend freedom on a gain no comparison at 1e-6 can see.
bool HierarchySolver::graded_pays(Index me) {
  PivotedQR& qr = ls_.qr;
  const Index k1 = qr.rank, k0 = qr.rank0;
  auto cost = [&](Index k) {
    qr.rank = k;
    z_.head(r_).setZero();
    if (k) {
      ls_.solve_row_space(c_.head(me), u_.head(k));
      ls_.expand(u_.head(k), z_.head(r_));
    }
    v_.head(me) = c_.head(me);
    v_.head(me).noalias() -= M_.topLeftCorner(me, r_) * z_.head(r_);
    return 0.5 * v_.head(me).squaredNorm();
  };
  const double f1 = cost(k1), f0 = cost(k0);
  const bool pays = f0 - f1 > kGradedGain * std::max(1.0, f1);
  qr.rank = pays ? k1 : k0;
  return pays;
}

// ------------------------------------------------------------------ the level QP
//
// Variables w = [y; s] (r free coordinates, m slacks of the level's own inequality rows, each
// weight × violation). min ½‖K w − d‖² s.t. the rows of 𝓘 (in y) and l ≤ C(x₀ + Z y) − s/ω ≤ u
// (ω the slack weights). A primal active-set method: w = 0 with s the current weighted
// violations is feasible (x₀ keeps 𝓘). Each iteration solves the equality-constrained
// problem on the working set W in the nullspace of its rows (the minimum-norm step), steps
// to it or to the first row it would break
// (which joins W), and at a minimiser drops the row whose multiplier has the wrong sign.
// The objective is only semi-definite; the least-squares step of a working set is still
// well defined and the objective falls strictly on every non-degenerate step.
bool HierarchySolver::level_qp(int level, Index me, double lam, Index k_rank, bool m_factored, Result& out) {
  ++out.qp_levels;
  const Index r = r_, n = n_;
  const bool final_step = level == static_cast<int>(level_eqn_.size());
  careful_qp_ = level >= 0 && !final_step && careful_[level];
  const int owner = final_step ? kNoOwner : level;
  // An own row that x₀ violates and whose part in the free coordinates is below kConstantRow
  // (rows are unit vectors in x) depends on the rows the levels above froze: no y moves it but
  // round-off, so it is no candidate and keeps its violation (phase 1 then finds the hard rows
  // infeasible). As a candidate its round-off let phase 1 step 9e11 along it, where nothing
  // prices y (../shared/data/hqp_cases/fuzz_123: a hard inequality contradicting a hard equality
  // by 1e-3). A row that holds stays a candidate, for the ratio test to keep it where it is.
  gx_.head(n_rows_).noalias() = G_.topLeftCorner(n_rows_, n) * x0_.head(n);  // every row's value at x₀
  auto constant_violated = [&](Index i) {
    const Row& row = rows_[i];
    if (z_identity_ || holds(gx_[i], row.lo, row.hi, s_.feas_tol)) return false;
    if (row.unit >= 0) return !(Z_.block(row.unit, 0, 1, r).norm() > kConstantRow);
    tmp2_.head(r).noalias() = Z_.topLeftCorner(n, r).transpose() * G_.row(i).head(n).transpose();
    return !(tmp2_.head(r).norm() > kConstantRow);
  };
  // own rows
  own_.clear();
  for (Index i = 0; i < n_rows_; ++i)
    if (rows_[i].owner == owner && rows_[i].state == 0 && !constant_violated(i)) own_.push_back(static_cast<int>(i));
  const Index m = static_cast<Index>(own_.size());
  const Index nvar = r + m;
  // the objective rows
  Index nk = 0;
  if (final_step) {
    K_.topLeftCorner(r, nvar).setIdentity();  // ‖x₀ + Z y‖ = ‖y − d‖ on the free part, d = −Zᵀx₀
    free_coords(x0_.head(n), d_.head(r));
    d_.head(r) *= -1.0;
    nk = r;
  } else {
    if (me) {
      // more rows than free coordinates: M P = Q [R; 0] with all r columns reduced, and
      // ‖M y − c‖² = ‖R Pᵀ y − (Qᵀc)[:r]‖² + ‖(Qᵀc)[r:]‖²: the same QP on r rows instead of me
      const PivotedQR* mq = nullptr;
      if (me > r) {
        if (m_factored) {
          mq = &ls_.qr2;  // the posture shortcut's QR of M, of rank r
        } else {
          kqr_.compute(M_.topLeftCorner(me, r), 0.0, true);  // rank_tol 0: stops only at an exactly zero block
          if (kqr_.rank == r) mq = &kqr_;
        }
      }
      if (mq) {
        K_.topLeftCorner(r, nvar).setZero();
        for (Index j = 0; j < r; ++j) K_.col(mq->perm[j]).head(j + 1) = mq->a.col(j).head(j + 1);
        v_.head(me) = c_.head(me);
        mq->apply_qt(v_.head(me));
        d_.head(r) = v_.head(r);
        nk = r;
      } else {
        K_.topLeftCorner(me, r) = M_.topLeftCorner(me, r);
        K_.block(0, r, me, m).setZero();
        d_.head(me) = c_.head(me);
        nk = me;
      }
    }
    if (m) {
      K_.block(nk, 0, m, r).setZero();
      K_.block(nk, r, m, m).setZero();
      // phase 1 looks only for a zero of the hard rows' violations, each in its unit row's units:
      // weighted by the rows' norms (1e-3 beside 2e7) the step's rank test dropped the light ones
      // and phase 1 stopped short of a point the rows admit (../shared/data/hqp_cases/fuzz_324, 727)
      for (Index j = 0; j < m; ++j) K_(nk + j, r + j) = 1.0;
      d_.segment(nk, m).setZero();
      nk += m;
    }
    if (lam > 0.0 && k_rank) {
      // ½λ²‖Zᵀx₀ + y‖² (docs/hqp.md, "Damped levels"): every free coordinate the level moves, at the λ its
      // step limit chose. Without a binding row only the part in the row space of M differs from
      // the least-squares path's, and the levels below re-decide the rest; where a bound binds it
      // also prices the motion the bound forces elsewhere (a leg driven fast at a near-singular
      // contact to gain 1e-7 on the pelvis level)
      K_.block(nk, 0, r, r).setIdentity();
      K_.block(nk, 0, r, r) *= lam;
      K_.block(nk, r, r, m).setZero();
      free_coords(x0_.head(n), d_.segment(nk, r));
      d_.segment(nk, r) *= -lam;
      nk += r;
    }
  }
  // the candidate rows: 𝓘, then the level's own rows
  Index nc = 0;
  cand_.clear();
  lookup_.assign(n_rows_, -1);
  auto add_candidate = [&](Index i) {
    const Row& row = rows_[i];
    if (row.unit >= 0) {  // a bound on one variable: its row of Z
      if (z_identity_) {
        Gq_.block(nc, 0, 1, r).setZero();
        Gq_(nc, row.unit) = row.sign;
      } else {
        Gq_.block(nc, 0, 1, r) = row.sign * Z_.block(row.unit, 0, 1, r);
      }
    } else {
      to_free(G_.block(i, 0, 1, n), Gq_.block(nc, 0, 1, r));
    }
    Gq_.block(nc, r, 1, m).setZero();
    loq_[nc] = rows_[i].lo - gx_[i];
    hiq_[nc] = rows_[i].hi - gx_[i];
    lookup_[i] = static_cast<int>(nc);
    cand_.push_back(static_cast<int>(i));
    ++nc;
  };
  for (Index i = 0; i < n_rows_; ++i)
    if (rows_[i].state == 1) add_candidate(i);
  w_.head(nvar).setZero();
  for (Index j = 0; j < m; ++j) {
    const Index i = own_[j];
    add_candidate(i);
    // a level's slack in the units of its cost, weight × violation: slack weights span the row
    // norms (1e-6 beside 1e6 on the degenerate benchmark), and as entries of K they made the
    // step's rank test drop the light slacks and stop a level 1.3e-5 above its optimum. Phase 1
    // (the hard rows' violation) keeps its slacks in the rows' units: it only looks for a zero
    const double wt = level >= 0 ? rows_[i].weight : 1.0;
    Gq_(nc - 1, r + j) = -1.0 / wt;
    const double gx = gx_[i];
    w_[r + j] = wt * (gx - std::min(std::max(gx, rows_[i].lo), rows_[i].hi));  // the violation: the row holds
    if (level >= 0) {  // the row in (y, s) back to unit norm, as the tolerances and the span tests expect
      const double nu = Gq_.row(nc - 1).head(nvar).norm();
      Gq_.row(nc - 1).head(nvar) /= nu;
      loq_[nc - 1] /= nu;
      hiq_[nc - 1] /= nu;
    }
  }
  in_w_.assign(nc, 0);
  excluded_.assign(nc, 0);
  unproven_.assign(nc, 0);

  auto side_ok = [&](Index c, int side) {
    return (side <= 0 && std::isfinite(loq_[c])) || (side >= 0 && std::isfinite(hiq_[c]));
  };
  auto try_add = [&](Index c, int side) {
    // rows are unit vectors in x: a row whose part outside W's span is below 1e-9 depends on W
    // (or was made constant by the levels above) and would only bring round-off into the steps
    tmp2_.head(nvar) = Gq_.row(c).head(nvar).transpose();
    if (!wqr_.add(tmp2_.head(nvar), 1e-9)) return false;
    work_.push_back({static_cast<int>(c), side});
    in_w_[c] = side + 2;
    return true;
  };
  // at_w: only the rows that hold their bound at w = 0 (the iterations keep W's rows on their
  // bounds, and the ratio test relies on it). A row the level above ended with need not: its
  // slack may have been nonzero there.
  auto set_work = [&](const std::vector<Active>& from_rows, bool at_w) {
    work_.clear();
    wqr_.init(K_.topLeftCorner(nk, nvar));
    for (const Active& a : from_rows) {
      if (a.row < 0 || a.row >= n_rows_) continue;
      const int c = lookup_[a.row];
      if (c < 0 || in_w_[c]) continue;
      int side = a.side;
      if (loq_[c] == hiq_[c]) side = 0;
      if (side == 0 && loq_[c] != hiq_[c]) continue;
      if (!side_ok(c, side)) continue;
      if (at_w) {
        const Row& row = rows_[a.row];
        const double bound = side > 0 ? row.hi : row.lo, off = side > 0 ? hiq_[c] : loq_[c];
        if (std::abs(off) > s_.feas_tol * (1.0 + std::abs(bound))) continue;
      }
      try_add(c, side);
    }
  };
  auto clear_work = [&]() {
    for (const Active& a : work_) in_w_[a.row] = 0;
    work_.clear();
    wqr_.init(K_.topLeftCorner(nk, nvar));
  };
  auto feasible_all = [&](const Eigen::Ref<const VectorXd>& w) {
    gq_w_.head(nc).noalias() = Gq_.topLeftCorner(nc, nvar) * w;
    for (Index c = 0; c < nc; ++c)
      if (!holds(gq_w_[c], loq_[c], hiq_[c], s_.feas_tol)) return false;
    return true;
  };

  // initial working set: the last solve's at this level, if its equality-constrained point is
  // feasible (not tried for 2^f − 1 calls after f failures in a row, f ≤ 4, so that unrelated
  // consecutive problems do not pay for it every time); else those of the rows the level above
  // left active that are on their bound at w = 0
  auto try_start = [&](const std::vector<Active>& from) {
    set_work(from, false);
    if (work_.empty()) return false;
    eqp_step(nvar, nk);
    tmp_.head(nvar) = w_.head(nvar) + p_.head(nvar);
    if (feasible_all(tmp_.head(nvar))) {
      w_.head(nvar) = tmp_.head(nvar);
      return true;
    }
    clear_work();
    return false;
  };
  const size_t slot = static_cast<size_t>(level + 1);
  std::vector<Active>& warm = warm_[slot];
  bool started = false;
  wqr_.init(K_.topLeftCorner(nk, nvar));
  work_.clear();
  if (!warm.empty()) {
    if (warm_skip_[slot] > 0) {
      --warm_skip_[slot];
    } else {
      started = try_start(warm);
      if (started)
        for (const Active& a : work_) unproven_[a.row] = 1;
      warm_fails_[slot] = started ? 0 : std::min(warm_fails_[slot] + 1, 4);
      warm_skip_[slot] = (1 << warm_fails_[slot]) - 1;
    }
  }
  if (!started) set_work(prev_work_, true);

  const int max_iter = s_.max_iter_factor * static_cast<int>(nvar + nc) + 20;
  bool converged = false;
  // the ratio test of the step p_ from w_ over the rows not in W: the first row it reaches
  // (block, its side) and the step fraction alpha ≤ 1; rows in the span of W's rows are skipped.
  // skip_broken: a skipped row ends beyond its bound's tolerance at w + alpha·p (see below)
  bool skip_broken = false;
  auto ratio_test = [&](double pn, double& alpha, Index& block, int& block_side) {
    gq_w_.head(nc).noalias() = Gq_.topLeftCorner(nc, nvar) * w_.head(nvar);
    gq_p_.head(nc).noalias() = Gq_.topLeftCorner(nc, nvar) * p_.head(nvar);
    const double eps = 1e-13 * pn;
    for (;;) {
      alpha = 1.0;
      block = -1;
      for (Index c = 0; c < nc; ++c) {
        if (in_w_[c]) continue;
        const double gp = gq_p_[c];
        double a;
        int side;
        if (gp < -eps && std::isfinite(loq_[c])) {
          a = (loq_[c] - gq_w_[c]) / gp;
          side = -1;
        } else if (gp > eps && std::isfinite(hiq_[c])) {
          a = (hiq_[c] - gq_w_[c]) / gp;
          side = 1;
        } else {
          continue;
        }
        a = std::max(a, 0.0);
        if (a < alpha) {
          alpha = a;
          block = c;
          block_side = loq_[c] == hiq_[c] ? 0 : side;
        }
      }
      if (block < 0 || work_.empty()) break;
      // a row in the span of W's rows cannot block (its g·p is round-off, since W's rows are on
      // their bounds and p is in their nullspace): skip it this step
      tmp_.head(nvar) = Gq_.row(block).head(nvar).transpose();
      if (wqr_.outside(tmp_.head(nvar)) > 1e-9) break;  // the tolerance of try_add
      TRACE("  skip row %d (outside %.3e)\n", cand_[block], wqr_.outside(tmp_.head(nvar)));
      in_w_[block] = kSkip;
      skipped_.push_back(static_cast<int>(block));
    }
    skip_broken = false;
    for (int s : skipped_) {
      in_w_[s] = 0;
      const Row& row = rows_[cand_[s]];
      const double gv = gq_w_[s] + alpha * gq_p_[s];
      if (gv < loq_[s] - s_.feas_tol * (1.0 + std::abs(row.lo)) || gv > hiq_[s] + s_.feas_tol * (1.0 + std::abs(row.hi)))
        skip_broken = true;
    }
    skipped_.clear();
  };
  // res_ ← K w − d and grad_ ← Kᵀ res_, the objective's gradient at w
  auto gradient = [&]() {
    residual(nk, nvar, w_.head(nvar), res_.head(nk));
    grad_.head(nvar).noalias() = K_.topLeftCorner(nk, nvar).transpose() * res_.head(nk);
  };
  // At a minimiser on W the multipliers decide, ∇ = G_Wᵀν. W's rows of the wrong sign leave and
  // the active rows outside W join, as Lawson–Hanson's NNLS does on the cone of the rows active at
  // w (warm-started on W, its multipliers kept sign-correct by interpolation), until the gradient
  // projected on W's nullspace, r = Q₂Q₂ᵀ∇, leaves every active row: then −r is a descent
  // direction no active row blocks, or r = 0 and w is optimal. Once a row has left, the verdict
  // rests on r and on the rows' values, both computed in the orthogonal factor: dropping one row
  // at a time by multipliers that an ill-conditioned W (rows dependent but for round-off) makes
  // 1e16 stopped the posture level at twice its optimum (#31). A W whose multipliers all have
  // their sign is still taken as optimal at once, and an ill-conditioned W can fool that test
  // (#31's open cases: tests/test_hqp_sequences.py, OPEN). Returns 0: optimal; 1: W changed;
  // −1: no verdict within its bound of passes.
  auto settle = [&]() -> int {
    gradient();
    // The round-off of ∇ per variable: a running error bound of ∇ = Kᵀ(K w − d),
    // ε·|K|ᵀ(|K||w| + |d| + |r|) (rows of norm 1e9 make it reach 1e2, seen on the degenerate
    // benchmark), carried to each ν_j through |Q_W|ᵀ and R_jj: a multiplier below it says nothing
    // about its sign. A bound per multiplier, not one for all: a large weight on one slack must
    // not hide the multipliers of the rows it does not touch.
    const auto K = K_.topLeftCorner(nk, nvar);
    v_.head(nk) = d_.head(nk).cwiseAbs();
    for (Index j = 0; j < nvar; ++j) {
      const double wj = std::abs(w_[j]);
      if (wj != 0.0)
        for (Index i = 0; i < nk; ++i) v_[i] += std::abs(K(i, j)) * wj;
    }
    if (careful_qp_) v_.head(nk) *= kEpsLong / kEps;  // the residual's sum ran in long double
    v_.head(nk) += res_.head(nk).cwiseAbs();
    double gnoise = 0.0;
    for (Index j = 0; j < nvar; ++j) {
      double t = 0.0;
      for (Index i = 0; i < nk; ++i) t += std::abs(K(i, j)) * v_[i];
      tmp_[j] = t;
      gnoise = std::max(gnoise, t);
    }
    const double noise = 10.0 * static_cast<double>(nk + nvar) * 2.2e-16;
    const double gfloor = 1e-9 * std::max(grad_.head(nvar).cwiseAbs().maxCoeff(), 1e-300);
    const double r_tol = std::max(gfloor, noise * gnoise);
    // the rows active at w outside W, each on the side it is on
    gq_w_.head(nc).noalias() = Gq_.topLeftCorner(nc, nvar) * w_.head(nvar);
    act_.clear();
    for (Index c = 0; c < nc; ++c) {
      excluded_[c] = 0;
      if (in_w_[c]) continue;
      const Row& row = rows_[cand_[c]];
      const bool lo_on = std::isfinite(loq_[c]) && gq_w_[c] <= loq_[c] + s_.feas_tol * (1.0 + std::abs(row.lo));
      const bool hi_on = std::isfinite(hiq_[c]) && gq_w_[c] >= hiq_[c] - s_.feas_tol * (1.0 + std::abs(row.hi));
      if (!lo_on && !hi_on) continue;
      int side = lo_on ? -1 : 1;
      if (loq_[c] == hiq_[c]) side = 0;
      else if (lo_on && hi_on) side = gq_w_[c] - loq_[c] < hiq_[c] - gq_w_[c] ? -1 : 1;
      act_.push_back({static_cast<int>(c), side});
    }
    bool pruned = false, feasible_mu = false;  // feasible_mu: mu_ holds sign-correct multipliers of W
    const int passes = 3 * static_cast<int>(nvar + nc) + 10;
    for (int pass = 0; pass < passes; ++pass) {
      const Index kw = wqr_.size;
      nu_.head(kw).noalias() = wqr_.Q.topLeftCorner(nvar, kw).transpose() * grad_.head(nvar);
      wqr_.R.topLeftCorner(kw, kw).triangularView<Eigen::Upper>().solveInPlace(nu_.head(kw));
      for (Index j = 0; j < kw; ++j) {
        double t = 0.0;
        for (Index i = 0; i < nvar; ++i) t += std::abs(wqr_.Q(i, j)) * tmp_[i];
        tmp2_[j] = std::max(gfloor, noise * t / std::abs(wqr_.R(j, j)));  // the sign threshold of ν_j
        TRACE("   nu row %d side %d nu %.6e thr %.3e Rjj %.3e\n", cand_[work_[j].row], work_[j].side, nu_[j], tmp2_[j], wqr_.R(j, j));
      }
      // A row the warm start put in W and no step of this problem has reached is held by the last
      // problem's answer, not by this one's: when no multiplier is wrong beyond its round-off, such
      // a row with a wrong sign below it (rows of norm 1e8 make that bound large) leaves, once. A
      // cold start would not have had it; kept, a damped level of the degenerate benchmark stopped
      // 1.5e-5 above its optimum (seed 1 #7, warm-started from #6).
      Index worst = -1, stale = -1;
      double worst_val = 0.0, stale_val = 0.0, alpha = kInf;
      for (Index j = 0; j < kw; ++j) {
        const int side = work_[j].side;
        const double wrong = side < 0 ? -nu_[j] : (side > 0 ? nu_[j] : 0.0);
        if (!(wrong > 0.0)) continue;
        if (wrong > tmp2_[j]) {
          if (feasible_mu) {  // Lawson–Hanson: back from the last sign-correct μ, the first to reach 0 leaves
            const double a = mu_[j] / (mu_[j] + wrong);
            if (a < alpha) alpha = a, worst = j;
          } else if (wrong > worst_val) {
            worst_val = wrong;
            worst = j;
          }
        } else if (!feasible_mu && unproven_[work_[j].row] && wrong > stale_val) {
          stale_val = wrong;
          stale = j;
        }
      }
      if (worst < 0 && stale >= 0) {
        worst = stale;
        unproven_[work_[worst].row] = 0;
      }
      if (worst >= 0) {
        if (feasible_mu) {
          for (Index j = 0; j < kw; ++j) {
            const int side = work_[j].side;
            if (side == 0) continue;
            const double mj = side < 0 ? nu_[j] : -nu_[j];
            mu_[j] = std::max(0.0, mu_[j] + alpha * (mj - mu_[j]));
          }
          if (alpha == 0.0) excluded_[work_[worst].row] = 1;  // a row that joined and left at once: not again
          mu_.erase(mu_.begin() + worst);
        }
        TRACE("  drop row %d nu %.3e (threshold %.3e)\n", cand_[work_[worst].row], nu_[worst], tmp2_[worst]);
        in_w_[work_[worst].row] = 0;
        bool listed = false;  // still on its bound: −r must not break it either
        for (const Active& a : act_) listed = listed || a.row == work_[worst].row;
        if (!listed) act_.push_back(work_[worst]);  // (each candidate once: act_ never outgrows nc)
        work_.erase(work_.begin() + worst);
        wqr_.remove(worst);
        pruned = true;
        continue;
      }
      if (!pruned) return 0;  // sign-correct multipliers at a minimiser on W: optimal
      mu_.resize(kw);
      for (Index j = 0; j < kw; ++j) {
        const int side = work_[j].side;
        mu_[j] = side == 0 ? 0.0 : std::max(0.0, side < 0 ? nu_[j] : -nu_[j]);
      }
      feasible_mu = true;
      // r = Q₂Q₂ᵀ∇, the gradient on W's nullspace
      const Index nf = nvar - kw;
      ry_.head(nf).noalias() = wqr_.Q.block(0, kw, nvar, nf).transpose() * grad_.head(nvar);
      rgrad_.head(nvar).noalias() = wqr_.Q.block(0, kw, nvar, nf) * ry_.head(nf);
      const double rmax = nvar ? rgrad_.head(nvar).cwiseAbs().maxCoeff() : 0.0;
      if (!(rmax > r_tol)) return 0;  // the rows that left had multipliers of round-off: optimal
      // the active row outside W that −r would break most joins (side 0: an equality, either way)
      Index best = -1;
      int best_side = 0;
      double best_val = 1e-14 * rmax;  // below it, no ratio test sees the row move (ratio_test's 1e-13·|p|)
      for (const Active& a : act_) {
        if (in_w_[a.row] || excluded_[a.row]) continue;
        const double gr = Gq_.row(a.row).head(nvar).dot(rgrad_.head(nvar));
        const double breaks = a.side < 0 ? gr : (a.side > 0 ? -gr : std::abs(gr));
        if (breaks > best_val) best_val = breaks, best = a.row, best_side = a.side;
      }
      if (best < 0) return 1;
      TRACE("  join row %d (breaks %.3e, |r| %.3e)\n", cand_[best], best_val, rmax);
      if (!try_add(best, best_side)) {
        excluded_[best] = 1;  // in the span of W: r is orthogonal to it but for round-off
        continue;
      }
      mu_.push_back(0.0);
    }
    return -1;
  };
  // After settle changed W, the EQP step on the new W; if an active row outside W blocks it at
  // once, the steepest descent on W's nullspace instead, which settle made sure no active row
  // blocks. Either way the objective falls strictly, so no working set recurs at a minimiser:
  // the iterations end (docs/hqp.md, "Termination"), and max_iter only guards against round-off.
  bool changed = false;
  int stalls = 0;
  wsettle_.head(nvar).setConstant(kInf);
  for (int it = 0; it < max_iter; ++it) {
    ++out.iterations;
    const bool after_change = changed;
    changed = false;
    eqp_step(nvar, nk);
    const double wn = w_.head(nvar).cwiseAbs().maxCoeff();
    const double pn0 = nvar ? p_.head(nvar).cwiseAbs().maxCoeff() : 0.0;
    TRACE("level %d it %d |W| %zu (qr %ld) |p| %.3e |w| %.3e\n", level, it, work_.size(), (long)wqr_.size, pn0, wn);
#ifdef WBQP_TRACE
    for (const Active& a : work_) {
      const double gv = Gq_.row(a.row).head(nvar).dot(w_.head(nvar) + p_.head(nvar));
      const double t = a.side > 0 ? hiq_[a.row] : loq_[a.row];
      if (std::abs(gv - t) > 1e-8) TRACE("   W row %d off by %.3e\n", cand_[a.row], gv - t);
    }
#endif
    // a step below 1e-10·(1 + |w|) is round-off of the minimiser: none
    double pn = pn0;
    if (pn > 1e-10 * (1.0 + wn)) {
      double alpha = 1.0;
      Index block = -1;
      int block_side = 0;
      ratio_test(pn, alpha, block, block_side);
      if (skip_broken && wqr_.size) {
        // A row in W's span is skipped because the part of p in W's nullspace cannot move it; but
        // p also carries the correction that puts W's rows back on their bounds, which moves such a
        // row by βᵀ(t_W − G_W w) (g = G_Wᵀβ). That is not round-off when a row joined W off its
        // bound within tolerance (set_work, a block at alpha 0) and W is ill-conditioned: a
        // correction of 2.8e-11 through |R_jj| down to 6.5e-5 broke a skipped velocity bound by
        // 4.7e-5 (tests/data/hqp_skipped_row.npz). Nor when a row joined W beyond its bound, at
        // alpha 0: a skipped row's creep had left it 1.4e-9 past 8.8 (tolerance 9.8e-10), and its
        // correction through |R_jj| 6.8e-5 broke a skipped row by 8.9e-6, which joined W in turn
        // and broke the next, up to 4.8e-3 (tests/data/hqp_creep_sequence.npz, its last solve). Then the step corrects no row
        // of W: p in W's nullspace moves a skipped row only by its part outside W's span, and a
        // row of W off its bound stays off by what it was rather than push its span's rows out.
        eqp_step(nvar, nk, true);
        pn = nvar ? p_.head(nvar).cwiseAbs().maxCoeff() : 0.0;
        TRACE("  a skipped row broken: step without W's corrections, |p| %.3e\n", pn);
        if (pn > 1e-10 * (1.0 + wn)) {
          ratio_test(pn, alpha, block, block_side);
        } else {
          p_.head(nvar).setZero();
          alpha = 1.0;
          block = -1;
        }
      }
      bool descent = false;  // p_ is a steepest-descent step, not the minimiser on W
      if (block >= 0 && after_change && alpha * pn <= 1e-15 * (1.0 + wn)) {
        // The objective is only semi-definite: the minimum-norm minimiser on the W settle left
        // may move back across a row that left it, or into another active row, at once. The
        // steepest descent on W's nullspace, p = −t Q₂Q₂ᵀ∇ = −t r, breaks no active row (settle)
        // and lowers the objective; t is its exact step, ∇ᵀp = −t‖Q₂ᵀ∇‖², pᵀKᵀKp = t²‖K r‖².
        const Index kw = wqr_.size, nf = nvar - kw;
        gradient();
        tmp2_.head(nf).noalias() = wqr_.Q.block(0, kw, nvar, nf).transpose() * grad_.head(nvar);
        tmp2_.head(nf) *= -1.0;
        p_.head(nvar).noalias() = wqr_.Q.block(0, kw, nvar, nf) * tmp2_.head(nf);
        res_.head(nk).noalias() = K_.topLeftCorner(nk, nvar) * p_.head(nvar);
        const double curv = res_.head(nk).squaredNorm(), slope = tmp2_.head(nf).squaredNorm();
        if (curv > 0.0 && slope > 0.0) {
          p_.head(nvar) *= slope / curv;
          pn = p_.head(nvar).cwiseAbs().maxCoeff();
          descent = true;
          TRACE("  steepest descent: |p| %.3e\n", pn);
          ratio_test(pn, alpha, block, block_side);
        }
      }
      TRACE("  block %ld (row %d side %d) alpha %.3e\n", (long)block, block >= 0 ? cand_[block] : -1, block_side, alpha);
      if (block >= 0) {
        w_.head(nvar) += alpha * p_.head(nvar);
        if (try_add(block, block_side)) unproven_[block] = 0;  // it blocked this problem's step: proven
        continue;
      }
      w_.head(nvar) += p_.head(nvar);
      if (descent) continue;  // a lower point, not yet the minimiser on W
    }
    // a minimiser on W
    if (work_.empty()) {
      converged = true;
      break;
    }
    // Three minimisers in a row at the same w (no step round-off can tell from none between
    // them): the multipliers settle acts on are noise (W's factor ill-conditioned: steps of 1e18
    // on held-out seed 11 #36 of the degenerate benchmark, which cycled to the cap), and w is
    // optimal as far as this arithmetic can tell
    const double moved = (w_.head(nvar) - wsettle_.head(nvar)).cwiseAbs().maxCoeff();
    stalls = moved <= 1e-15 * (1.0 + w_.head(nvar).cwiseAbs().maxCoeff()) ? stalls + 1 : 0;
    wsettle_.head(nvar) = w_.head(nvar);
    const int verdict = stalls >= 3 ? 0 : settle();
    if (verdict == 0) {
      converged = true;
      break;
    }
    if (verdict < 0) break;
    changed = true;
  }
  if (!converged) return false;
  // keep the working set for the next solve (global rows) and for the level below
  warm.clear();
  prev_work_.clear();
  for (const Active& a : work_) {  // rows frozen below are no candidates there, and drop out
    warm.push_back({cand_[a.row], a.side});
    prev_work_.push_back({cand_[a.row], a.side});
  }
  return true;
}

// r = K w − d; on a careful level each row summed in long double: rows of norm 1e8 beside rows
// of norm 1e-8 cancel to a residual far below their terms, and in double its round-off
// (ε·|K||w|) would swamp the gradient of the light rows and so the multipliers' signs (seed 9
// #107 of the degenerate benchmark). The steps of such a level go through the rows (min_norm's
// graded path), each judged against its own norm: the damping's rows of norm 1 beside rows of
// 1.7e9 are not dependent (seed 0 #34).
void HierarchySolver::residual(Index nk, Index nvar, const Eigen::Ref<const VectorXd>& w, Eigen::Ref<VectorXd> r) {
  if (!careful_qp_) {
    r.head(nk) = -d_.head(nk);
    r.head(nk).noalias() += K_.topLeftCorner(nk, nvar) * w.head(nvar);
    return;
  }
  long double* acc = acc_.data();
  for (Index i = 0; i < nk; ++i) acc[i] = -static_cast<long double>(d_[i]);
  for (Index j = 0; j < nvar; ++j) {
    const long double wj = w[j];
    if (wj == 0.0L) continue;
    const double* col = K_.col(j).data();
    for (Index i = 0; i < nk; ++i) acc[i] += col[i] * wj;
  }
  for (Index i = 0; i < nk; ++i) r[i] = static_cast<double>(acc[i]);
}

// The step p from w to the minimiser of ‖K w − d‖ on {G_W w = t_W} (minimum-norm), with the
// working set's updated factorisation G_Wᵀ = Q [R; 0]: the correction that puts W's rows on
// their targets, then the least-squares step on the nullspace Q[:, |W|:]. nullspace_only: no
// correction, the step lies in W's nullspace and leaves W's rows (and the rows in their span)
// where they are (see level_qp, skip_broken).
void HierarchySolver::eqp_step(Index nvar, Index nk, bool nullspace_only) {
  const Index nw = wqr_.size, nf = nvar - nw;
  p_.head(nvar).setZero();
  if (nw && !nullspace_only) {  // Rᵀ u = t − G_W w, corr = Q[:, :|W|] u
    for (Index j = 0; j < nw; ++j) {
      const Active& a = work_[j];
      const double t = a.side > 0 ? hiq_[a.row] : loq_[a.row];
      target_[j] = t - Gq_.row(a.row).head(nvar).dot(w_.head(nvar));
    }
    wqr_.R.topLeftCorner(nw, nw).triangularView<Eigen::Upper>().transpose().solveInPlace(target_.head(nw));
    p_.head(nvar).noalias() = wqr_.Q.topLeftCorner(nvar, nw) * target_.head(nw);
  }
  if (nf == 0 || nk == 0) return;
  tmp_.head(nvar) = w_.head(nvar) + p_.head(nvar);
  residual(nk, nvar, tmp_.head(nvar), res_.head(nk));
  res_.head(nk) *= -1.0;
  eq_ls_.min_norm(wqr_.KQ.block(0, nw, nk, nf), res_.head(nk), s_.rank_tol, tmp_.head(nf), careful_qp_);
  p_.head(nvar).noalias() += wqr_.Q.block(0, nw, nvar, nf) * tmp_.head(nf);
}

}  // namespace wbqp
