// wbqp native core: the strict-priority hierarchy solver (backend "native").
//
// Levels k = 1..p, level 1 highest. Level k has equality rows A x ≈ b and inequality rows
// l ≤ C x ≤ u with per-row weights, a damping λ ≥ 0, a step limit Δ > 0 and the parameters of
// the singular-value filter (LevelView; docs/hqp.md, "Damped levels"). Hard rows
// (equalities and l ≤ G x ≤ u) hold at every level. Level k minimises
//
//     f_k(x) = ½‖W (A x − b)‖² + ½‖W' v(x)‖²,  v(x) = max(0, l − C x) + max(0, C x − u),
//
// over the optimal set of the levels above; of the last optimal set x has the minimum norm
// (docs/hqp.md, the same problem as the Python backends).
//
// Method: a cascade in a shrinking orthonormal basis, x = x₀ + Z y (Kanoun's freezing rule
// made exact by elimination, docs/hqp.md). Each level's equality block is factored only in
// the coordinates the levels above left free, by column-pivoted Householder QR; a level
// whose least-squares point keeps every inequality is done with that one QR (and the first
// levels that fit in the free coordinates are taken as one block). Any other level is a
// convex QP in (y, s), s the slacks of its inequality rows, solved exactly by a primal
// active-set method on the working set's nullspace; its working set is kept between solves
// and warm-starts the next one.
//
// Written by hand because no maintained library solves this problem exactly: DAQP's
// hierarchical mode minimises its own row-normalised metric and cannot damp; proxsuite,
// OSQP and eiquadprog solve one strictly convex QP each, while a level's QP here is only
// semi-definite (its nullspace carries no cost). Eigen's decompositions re-allocate when
// the sizes change, which they do every active-set iteration, so the factorisations below
// work in place on buffers allocated once, with Eigen's Householder primitives.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace wbqp {

using Eigen::Index;
using MatrixXd = Eigen::MatrixXd;
using VectorXd = Eigen::VectorXd;
using VectorXi = Eigen::Matrix<Index, Eigen::Dynamic, 1>;
using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

constexpr double kInf = std::numeric_limits<double>::infinity();

/// One level (or the hard rows) as views on row-major arrays owned by the caller.
/// A (m_eq × n), b (m_eq); C (m_in × n), lower/upper (m_in, ±inf allowed);
/// weights (m_eq + m_in, equality rows first) or null for all ones.
struct LevelView {
  const double* A = nullptr;
  const double* b = nullptr;
  Index m_eq = 0;
  const double* C = nullptr;
  const double* lower = nullptr;
  const double* upper = nullptr;
  Index m_in = 0;
  const double* weights = nullptr;
  double damping = 0.0;     // λ, units of x
  double step_limit = kInf; // Δ, units of x
  // the singular-value filter (docs/hqp.md, "Damped levels"): with s the level's largest weighted
  // equality row norm, σ̂ the estimate of its smallest singular value in the free coordinates
  // (smallest_singular_value) and z_w the component of its exact step (of the whole x, as for the
  // step limit) along the weak direction that estimate found, the level is damped by
  //     λ_f = λ_max·s·√(1 − (σ̂/(ε s))²)·√(1 − (Δ₀/|z_w|)²)   when σ̂ < ε s and |z_w| > Δ₀,
  // else not at all. ε = singular_threshold, λ_max = singular_damping (dimensionless; either 0:
  // off), Δ₀ = singular_step (units of x; 0: no gate). λ_f adds to the constant damping:
  // λ² = damping² + λ_f², and a step limit may raise it further.
  double singular_threshold = 0.0;
  double singular_damping = 0.0;
  double singular_step = 0.0;
};

/// An upper bound σ̂ ≥ σ_min on the smallest singular value of the upper-triangular R (k × k,
/// column-major, leading dimension ld): LINPACK's estimate (Rᵀy = e, each e_j = ±1 chosen to grow
/// y) refined by two steps of inverse iteration on (RᵀR)⁻¹, i.e. five triangular solves, O(k²).
/// Deterministic; 0 when R is numerically singular (a solve overflows), +inf for k = 0.
/// `a`, `b`: k entries each, written: on return (σ̂ > 0) the unit vectors of the last iteration,
/// a ≈ the left singular vector of σ_min (R = U Σ Vᵀ: U's column) and b ≈ the right one (V's).
double smallest_singular_value(const double* R, Index ld, Index k, double* a, double* b);

struct Settings {
  double rank_tol = 1e-9;        // |R_ii| ≤ rank_tol·|R_00|: dependent
  double feas_tol = 1e-10;       // a normalised row holds within feas_tol·(1 + |bound|)
  double violated_tol = 1e-9;    // a level row violated by more than this·(1 + |c x|) is frozen
  double hard_tol = 1e-9;        // hard rows infeasible beyond this·(1 + |bound|) (normalised rows)
  int max_iter_factor = 6;       // active-set iterations per level ≤ factor·(vars + rows) + 20
};

enum Code : int { kOk = 0, kLevelFailed = 1, kInfeasibleHard = 2, kNonFinite = 3 };

struct Result {
  int code = kOk;
  int failed_level = 0;     // 1-based level of a failure (p + 1: the final minimum-norm step)
  VectorXd x;               // (n,)
  VectorXd partial;         // the solution through failed_level − 1 (valid when code == kLevelFailed)
  VectorXd costs;           // (p,) f_k(x)
  VectorXd damping;         // (p,) the λ each level was solved with (0: exact; constant, filter and step limit)
  VectorXd conditioning;    // (p,) σ̂/s of each level the filter looked at (NaN: not estimated)
  VectorXd exact_step;      // (p,) |z_w| of each level the filter's gate looked at (NaN: not computed)
  bool filtered = false;    // some level has the singular-value filter on
  double hard_violation = 0.0;  // max raw violation of the hard rows at x
  int iterations = 0;       // active-set iterations, all levels
  int qp_levels = 0;        // levels (and the final step) that needed the active set
  bool least_squares = false;  // true: nothing needed the active set (qp_levels == 0)
  bool minimum_norm = true;
  bool cold_retry = false;  // the warm-started solve broke a hard row beyond hard_tol: solved again cold
  std::string message;
};

/// Column-pivoted Householder QR, A P = Q R, in place on buffers allocated once.
/// Stops at the numerical rank: the reflectors kept are exactly the first `rank` ones (a caller
/// may lower `rank` to `rank0` to use the largest pivot's rule alone).
struct PivotedQR {
  MatrixXd a;        // factored matrix (rows × cols block): R above, reflectors below
  VectorXd tau, norms, norms0, own, work;
  VectorXi perm;     // column j of the factorisation is column perm[j] of the input
  Index rows = 0, cols = 0, rank = 0, rank0 = 0;  // rank0 ≤ rank: see compute

  void reserve(Index max_rows, Index max_cols);
  /// Factor m (copied into the buffer); `pivot = false` keeps the column order (full column rank expected).
  /// A column is independent of those pivoted before it when what is left of it exceeds rank_tol
  /// times the largest pivot (rank0 of them). `graded`: the factorisation goes on past that, as
  /// long as some column keeps more than rank_tol of its own norm (rank, ≥ rank0): columns of
  /// norms 1e-8 beside 1e8, each accurate to its own scale (Householder QR is backward stable
  /// column by column). `block_ends` (ascending, the last = cols): columns pivot only within
  /// their block, and each block's rank is judged against its own largest pivot: the first
  /// reflectors of a block then factor it in the nullspace of the blocks before it.
  void compute(const Eigen::Ref<const MatrixXd>& m, double rank_tol, bool pivot = true,
               const Index* block_ends = nullptr, bool graded = false);
  /// Factor the transpose of m.
  void compute_transpose(const Eigen::Ref<const MatrixXd>& m, double rank_tol, const Index* block_ends = nullptr,
                         bool graded = false);
  /// v ← Qᵀ v or Q v (v: rows × k).
  void apply_qt(Eigen::Ref<MatrixXd> v) const;
  void apply_q(Eigen::Ref<MatrixXd> v, Index count = -1) const;  // the first `count` reflectors (−1: rank)
  /// z ← z·Q (z: k × rows).
  void apply_q_right(Eigen::Ref<MatrixXd> z, Index count = -1) const;
};

/// Minimum-norm least squares of a (m × c) block, with its nullspace, by one transposed QR:
/// Bᵀ P = Q R. The row space of B is span Q[:, :rank], its nullspace Q[:, rank:].
struct LeastSquares {
  PivotedQR qr;      // of Bᵀ
  PivotedQR qr2;     // of R[:k]ᵀ when B has dependent rows
  VectorXd rhs, u, tmp;
  MatrixXd gram;     // damped normal equations (k × k)
  VectorXd gram_rhs, w;

  void reserve(Index max_rows, Index max_cols);
  /// Factor B (m × c).
  void factor(const Eigen::Ref<const MatrixXd>& B, double rank_tol, const Index* block_ends = nullptr,
              bool graded = false);
  /// u (rank) with B Q₁ u = P R[:k]ᵀ u ≈ c in the least-squares sense; returns false if rank 0.
  void solve_row_space(const Eigen::Ref<const VectorXd>& c, Eigen::Ref<VectorXd> u_out);
  /// argmin ‖R[:k]ᵀu − Pᵀc‖² + λ'²‖u‖², λ' ≥ λ the smallest with ‖u‖ ≤ radius (Moré–Sorensen).
  double solve_damped(const Eigen::Ref<const VectorXd>& c_perm, double lam, double radius,
                      Eigen::Ref<VectorXd> u_out);
  /// z = Q [u; 0] (c,)
  void expand(const Eigen::Ref<const VectorXd>& u, Eigen::Ref<VectorXd> z);
  /// The minimum-norm least-squares z (c,) of ‖B z − c‖: for a B with at least as many rows as
  /// columns and full column rank one QR of B (B P = Q R); otherwise factor() and the row space.
  void min_norm(const Eigen::Ref<const MatrixXd>& B, const Eigen::Ref<const VectorXd>& c, double rank_tol,
                Eigen::Ref<VectorXd> z, bool graded = false);
};

/// The QR factorisation of the working set's rows, G_Wᵀ = Q [R; 0], kept up to date as rows
/// enter (a Householder reflection on Q's trailing columns) and leave (Givens rotations),
/// with K Q alongside: the nullspace of W is Q[:, |W|:] and the objective on it K Q[:, |W|:],
/// with no refactorisation per active-set iteration.
struct WorkingSetQR {
  MatrixXd Q, R, KQ;
  VectorXd v, work;
  Index nvar = 0, nk = 0, size = 0;

  void reserve(Index max_vars, Index max_k);
  void init(const Eigen::Ref<const MatrixXd>& K);  // W empty: Q = I, K Q = K
  /// Add row g; false (and nothing changes) when its part outside the span of W's rows is ≤ tol.
  bool add(const Eigen::Ref<const VectorXd>& g, double tol);
  void remove(Index j);  // the j-th row of W (in the order added)
  /// ‖Q[:, |W|:]ᵀ g‖: the part of g outside the span of W's rows
  double outside(const Eigen::Ref<const VectorXd>& g);
};

/// The persistent solver: a workspace allocated on the first call (and when sizes grow),
/// and each level's active set kept for the next call.
class HierarchySolver {
 public:
  explicit HierarchySolver(const Settings& settings = Settings()) : s_(settings) {}

  /// Solve; `levels` and `hard` are views valid for the call. Never throws on numerical
  /// failure: the code in `out` says what happened and out.x is always finite (kNonFinite:
  /// a breakdown that would have returned NaN or inf, x = 0).
  void solve(Index n, const LevelView& hard, const std::vector<LevelView>& levels, Result& out);

  /// Forget the kept active sets (the next solve starts cold).
  void reset() {
    for (auto& w : warm_) w.clear();  // the vectors keep their capacity
    std::fill(warm_fails_.begin(), warm_fails_.end(), 0);
    std::fill(warm_skip_.begin(), warm_skip_.end(), 0);
  }
  const Settings& settings() const { return s_; }

 private:
  struct Row {     // one inequality row, normalised: lo ≤ g·x ≤ hi with ‖g‖ = 1
    double lo, hi, norm, weight;
    int owner;     // −1 hard, else the 0-based level
    int state;     // 0 pending, 1 in the set 𝓘, 2 frozen or ignored
    Index unit;    // ≥ 0: the row is ±e_unit (a bound on one variable), else −1
    double sign;   // its sign
  };
  struct Active { int row; int side; };  // side −1 lower, +1 upper, 0 both (lo == hi)

  static constexpr int kAnyOwner = -3;  // feasible_rows: rows of any owner
  static constexpr int kNoOwner = -2;   // the final step has no rows of its own

  void solve_levels(Index n, const LevelView& hard, const std::vector<LevelView>& levels, Result& out);
  void reserve(Index n, const LevelView& hard, const std::vector<LevelView>& levels);
  void load(Index n, const LevelView& hard, const std::vector<LevelView>& levels);
  // every row with this state (and owner, unless kAnyOwner) holds at x within feas_tol
  bool feasible_rows(const Eigen::Ref<const VectorXd>& x, int owner, int state);
  void shrink_basis(const PivotedQR& qr, Index count = -1);  // Z ← (Z Q)[:, k:], k = count or the rank
  void to_free(const Eigen::Ref<const MatrixXd>& rows, Eigen::Ref<MatrixXd> out) const;  // rows·Z
  void free_coords(const Eigen::Ref<const VectorXd>& x, Eigen::Ref<VectorXd> out) const;  // Zᵀx
  void add_free_step(const Eigen::Ref<const VectorXd>& y, Eigen::Ref<VectorXd> x) const;  // x += Z y
  // The active-set QP of one level (−1: phase 1 on the hard rows, p: the final minimum-norm
  // step) in (y, s); its solution in w_. Returns false when the iterations do not converge.
  // m_factored: ls_.qr2 holds a pivoted QR of the level's M of full column rank.
  bool level_qp(int level, Index me, double lam, Index k_rank, bool m_factored, Result& out);
  void eqp_step(Index nvar, Index nk, bool nullspace_only = false);  // nullspace_only: see hqp.cpp
  bool graded_pays(Index me);
  // The filter's λ_f of level k from the upper-triangular factor R (size × size, leading dimension
  // ld) of its rows in the free coordinates; records σ̂/s in out.conditioning. 0 when the filter is
  // off or σ̂ ≥ ε s.
  double filter_damping(int k, const double* R, Index ld, Index size, Result& out);
  // λ_f gated by |z_w| = `step` (units of x), level k's exact step along its weak direction; records it
  double filter_gate(int k, double step, double lam_f, Result& out);
  void residual(Index nk, Index nvar, const Eigen::Ref<const VectorXd>& w, Eigen::Ref<VectorXd> r);
  double level_cost(int level, const Eigen::Ref<const VectorXd>& x);
  double hard_violation(const Eigen::Ref<const VectorXd>& x) const;
  bool hard_rows_hold(const Eigen::Ref<const VectorXd>& x) const;  // each within hard_tol·(1 + |bound|)

  Settings s_;
  Index n_ = 0, cap_levels_ = 0, cap_n_ = -1, cap_rows_ = -1, cap_eq_ = -1, cap_lvl_in_ = -1, cap_lvl_eq_ = -1, cap_hard_eq_ = -1;

  // problem data (normalised inequality rows of every level and the hard ones)
  MatrixXd G_;                 // (rows × n)
  std::vector<Row> rows_;
  Index n_rows_ = 0;
  std::vector<Index> level_row0_, level_rows_;  // first row and count of each level's inequality rows
  MatrixXd Aeq_;               // the equality rows of all levels, weighted (m × n)
  VectorXd beq_;
  std::vector<Index> level_eq0_, level_eqn_;
  std::vector<Index> block_ends_;  // the merged prefix's level boundaries (rows)
  std::vector<double> damping_, step_limit_;
  std::vector<double> sv_eps_, sv_lam_, sv_step_, row_scale_;  // per level: the filter's ε, λ_max, Δ₀ and s
  std::vector<char> careful_;  // per level: its rows span more than kGradedSpan
  bool hard_zero_infeasible_ = false;
  LevelView raw_hard_;         // the caller's hard rows, for the raw violation
  VectorXd gx_;                // G x for every row
  std::vector<int> lookup_;    // global row → candidate index in the current QP (−1: none)
  std::vector<int> own_;       // the current QP's own rows
  std::vector<Active> prev_work_;  // the working set the level above ended with (global rows)
  MatrixXd Ah_;                // hard equalities, normalised
  VectorXd bh_, ah_norm_;
  Index n_hard_eq_ = 0;

  // cascade state
  VectorXd x0_, xtry_, zx_;
  MatrixXd Z_;                 // (n × r) orthonormal basis of the free coordinates
  MatrixXd Zalt_, Zalt2_;      // scratch of Z's size (swapped with Z, never re-allocated)
  Index r_ = 0;
  bool z_identity_ = true;
  bool careful_qp_ = false;   // the level QP being solved is careful_: residuals in long double, steps by rows
  MatrixXd M_;                 // the level's equality block in the free coordinates (me × r)
  VectorXd c_, z_, u_, off_;
  LeastSquares ls_;
  PivotedQR fqr_;              // frozen rows, to shrink the basis
  MatrixXd F_;

  // the active-set QP (variables w = [y; s])
  MatrixXd K_;                 // objective rows (nk × nvar): ‖K w − d‖²
  VectorXd d_;
  MatrixXd Gq_;                // candidate constraint rows (nc × nvar)
  VectorXd loq_, hiq_, w_, p_, grad_, gq_w_, gq_p_, target_, nu_;
  std::vector<int> cand_;      // global row of each candidate
  std::vector<int> in_w_;      // per candidate: 0 not in W, else side code + 2
  std::vector<int> unproven_;  // per candidate: 1 while a row the warm start put in W has not blocked a step
  std::vector<Active> work_;   // the working set (candidate indices)
  std::vector<int> skipped_;   // rows left out of one ratio test (in the span of W)
  std::vector<Active> act_;    // settle: the rows active at w outside W (candidate, side)
  std::vector<char> excluded_; // settle: per candidate, a row that may not join again this pass
  std::vector<double> mu_;     // settle: W's last sign-correct multipliers (Lawson–Hanson)
  VectorXd rgrad_, ry_;        // settle: r = Q₂Q₂ᵀ∇ and Q₂ᵀ∇
  VectorXd wsettle_;           // w at the last minimiser (level_qp: minimisers with no step between them)
  static constexpr int kSkip = 9;
  WorkingSetQR wqr_;           // of G_Wᵀ, updated
  VectorXd res_, v_, tmp_, tmp2_;
  VectorXd xfull_;             // a damped level's point with its free part outside M's row space at zero
  VectorXd sv_a_, sv_b_;       // smallest_singular_value's scratch
  std::vector<long double> acc_;  // the residual's long-double sums
  LeastSquares eq_ls_;
  PivotedQR kqr_;              // M's rows compressed to r (level_qp)
  std::vector<std::vector<Active>> warm_;  // per level (and the final step): global rows and sides
  std::vector<int> warm_fails_, warm_skip_;  // per slot: failed warm starts in a row, calls to skip
};

}  // namespace wbqp
