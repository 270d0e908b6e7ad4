// wbqp native core: one controller tick in compiled code (wbqp.IKController's compiled path).
//
//     kinematics at q → every term's rows → the levels → the strict-priority solve (hqp.hpp)
//     → q_next = q ⊕ q̇·dt on the configuration manifold
//
// The plan (which term sits at which level with which weight, the hard terms, each level's
// damping) comes from wbqp.Stack and changes only when the stack does. The row layout (each
// term's row counts) is checked every tick and the level buffers are re-sized only when it
// changes; a steady tick allocates nothing. Failures are codes, never exceptions: the Python
// side turns them into wbqp's exceptions and log lines (wbqp/controller.py), and the command
// is always finite (a failed solve degrades as documented there).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "hqp.hpp"
#include "terms.hpp"

namespace wbqp {

enum TickCode : int {
  kTickOk = 0,
  kTickLevelFailed = 1,     // Result::code kLevelFailed: x is the solution through the level above (or 0)
  kTickInfeasibleHard = 2,  // x = 0
  kTickNonFinite = 3,       // a breakdown in the solver, or a q_next that is not finite: x = 0, q_next = q
  kTickBadGain = 10,        // bad_term's gain·dt > 1 (nothing solved, x = 0)
  kTickBadRows = 11,        // bad_term wrote non-finite rows or bounds that admit no value (x = 0)
  kTickBadQ = 12,           // q is not finite, or a unit block is not unit (x = 0)
  kTickTermFailed = 13,     // bad_term could not compute its rows (its failure says why; x = 0)
};

class Core {
 public:
  Core(Kinematics& kin, const Settings& settings);

  // ---------------------------------------------------------------- the plan
  void clear_plan();
  /// `term` at stack level `level` (1-based; 0 = hard) with `weight` (1 entry: a scalar, else one per row).
  void add(Term* term, int level, const VectorXd& weight);
  /// Level `level`'s damping (≥ 1; the meaning of each parameter: LevelView in hqp.hpp).
  void set_damping(int level, double damping, double step_limit, double singular_threshold = 0.0,
                   double singular_damping = 0.0, double singular_step = 0.0);

  // ---------------------------------------------------------------- the tick
  /// One tick at q (nq) and time t [s] with step dt [s]: writes x (nv) and q_next (nq).
  /// Returns a TickCode; x and q_next are always finite.
  int step(const double* q, double t, double dt, double* x, double* q_next);

  // ---------------------------------------------------------------- after a tick
  const Result& result() const { return result_; }
  int bad_term() const { return bad_term_; }         // the plan index of the term a code names
  const std::vector<int>& level_numbers() const { return numbers_; }  // stack level of each solved level
  HierarchySolver& solver() { return solver_; }
  Index terms() const { return static_cast<Index>(entries_.size()); }
  Term* term(Index i) const { return entries_[static_cast<size_t>(i)].term; }
  /// The hierarchy the last step solved (views on this core's buffers, valid until the next step):
  /// the hard rows, and one level per entry of level_numbers() (first ones of levels()).
  const LevelView& hard_rows() const { return hard_view_; }
  const std::vector<LevelView>& levels() const { return views_; }
  Index nv() const { return kin_.nv(); }

 private:
  struct Entry {
    Term* term;
    int level;        // 0 hard, else the stack level
    VectorXd weight;  // 1 entry or one per row
    Index m_eq = -1, m_in = -1;  // the rows of the current layout
  };
  struct Group {  // one level's (or the hard rows') buffers
    RowMatrixXd E, C;
    VectorXd e, lo, hi, w;
    double damping = 0.0, step_limit = kInf, singular_threshold = 0.0, singular_damping = 0.0, singular_step = 0.0;
    Index m_eq = 0, m_in = 0;
  };
  bool layout_changed() const;
  void allocate();
  bool fill(Index g);  // copies the terms' rows into group g; false: non-finite or bad bounds
  int first_bad(Index g) const;

  Kinematics& kin_;
  HierarchySolver solver_;
  std::vector<Entry> entries_;  // by level (hard first), in the plan's order within a level
  std::vector<Group> groups_;   // index 0: hard; k: stack level k
  std::vector<double> damping_, step_limit_, sv_eps_, sv_lam_, sv_step_;  // by stack level (index 0 unused)
  std::vector<LevelView> views_;
  std::vector<int> numbers_;
  LevelView hard_view_;
  Group empty_;  // the one zero row solved when only hard rows exist
  Result result_;
  VectorXd xdt_;
  int bad_term_ = -1;
  bool planned_ = false;
};

}  // namespace wbqp
