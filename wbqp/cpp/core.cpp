// wbqp native core: the compiled tick. See core.hpp.
#include "core.hpp"

#include <algorithm>
#include <cmath>

namespace wbqp {

namespace {
// finite rows, and bounds that admit a value: lower ≤ upper, no +inf lower, no −inf upper (NaN fails)
bool rows_ok(const RowMatrixXd& A, const VectorXd& b, const RowMatrixXd& C, const VectorXd& lower,
             const VectorXd& upper) {
  if (!std::isfinite(A.sum() + b.sum() + C.sum())) return false;
  for (Index r = 0; r < lower.size(); ++r)
    if (!(lower[r] <= upper[r]) || lower[r] == kInf || upper[r] == -kInf) return false;
  return true;
}
}  // namespace

Core::Core(Kinematics& kin, const Settings& settings) : kin_(kin), solver_(settings) {
  xdt_.setZero(kin.nv());
  empty_.E.setZero(1, kin.nv());
  empty_.e.setZero(1);
  empty_.m_eq = 1;
}

void Core::clear_plan() {
  entries_.clear();
  damping_.clear();
  step_limit_.clear();
  sv_eps_.clear();
  sv_lam_.clear();
  sv_step_.clear();
  planned_ = false;
}

void Core::add(Term* term, int level, const VectorXd& weight) {
  entries_.push_back(Entry{term, level, weight});
  planned_ = false;
}

void Core::set_damping(int level, double damping, double step_limit, double singular_threshold,
                       double singular_damping, double singular_step) {
  if (static_cast<int>(damping_.size()) <= level) {
    damping_.resize(static_cast<size_t>(level) + 1, 0.0);
    step_limit_.resize(static_cast<size_t>(level) + 1, kInf);
    sv_eps_.resize(static_cast<size_t>(level) + 1, 0.0);
    sv_lam_.resize(static_cast<size_t>(level) + 1, 0.0);
    sv_step_.resize(static_cast<size_t>(level) + 1, 0.0);
  }
  damping_[static_cast<size_t>(level)] = damping;
  step_limit_[static_cast<size_t>(level)] = step_limit;
  sv_eps_[static_cast<size_t>(level)] = singular_threshold;
  sv_lam_[static_cast<size_t>(level)] = singular_damping;
  sv_step_[static_cast<size_t>(level)] = singular_step;
  planned_ = false;
}

bool Core::layout_changed() const {
  if (!planned_) return true;
  for (const Entry& en : entries_)
    if (en.term->A.rows() != en.m_eq || en.term->C.rows() != en.m_in) return true;
  return false;
}

void Core::allocate() {
  int top = 0;
  for (const Entry& en : entries_) top = std::max(top, en.level);
  groups_.resize(static_cast<size_t>(top) + 1);  // the buffers keep their memory where the sizes stay
  for (Group& g : groups_) {
    g.m_eq = g.m_in = 0;
    g.damping = 0.0;
    g.step_limit = kInf;
    g.singular_threshold = g.singular_damping = g.singular_step = 0.0;
  }
  for (Entry& en : entries_) {
    en.m_eq = en.term->A.rows();
    en.m_in = en.term->C.rows();
    Group& g = groups_[static_cast<size_t>(en.level)];
    g.m_eq += en.m_eq;
    g.m_in += en.m_in;
  }
  const Index nv = kin_.nv();
  for (size_t k = 0; k < groups_.size(); ++k) {
    Group& g = groups_[k];
    g.E.setZero(g.m_eq, nv);
    g.e.setZero(g.m_eq);
    g.C.setZero(g.m_in, nv);
    g.lo.setZero(g.m_in);
    g.hi.setZero(g.m_in);
    g.w.setOnes(g.m_eq + g.m_in);
    if (k > 0 && k < damping_.size()) {
      g.damping = damping_[k];
      g.step_limit = step_limit_[k];
      g.singular_threshold = sv_eps_[k];
      g.singular_damping = sv_lam_[k];
      g.singular_step = sv_step_[k];
    }
  }
  views_.clear();
  numbers_.clear();
  for (size_t k = 1; k < groups_.size(); ++k) {
    Group& g = groups_[k];
    if (g.m_eq + g.m_in == 0) continue;
    LevelView v;
    v.A = g.m_eq ? g.E.data() : nullptr;
    v.b = g.m_eq ? g.e.data() : nullptr;
    v.m_eq = g.m_eq;
    v.C = g.m_in ? g.C.data() : nullptr;
    v.lower = g.m_in ? g.lo.data() : nullptr;
    v.upper = g.m_in ? g.hi.data() : nullptr;
    v.m_in = g.m_in;
    v.weights = g.w.data();
    v.damping = g.damping;
    v.step_limit = g.step_limit;
    v.singular_threshold = g.singular_threshold;
    v.singular_damping = g.singular_damping;
    v.singular_step = g.singular_step;
    views_.push_back(v);
    numbers_.push_back(static_cast<int>(k));
  }
  hard_view_ = LevelView();
  if (!groups_.empty()) {
    Group& h = groups_[0];
    if (h.m_eq) {
      hard_view_.A = h.E.data();
      hard_view_.b = h.e.data();
      hard_view_.m_eq = h.m_eq;
    }
    if (h.m_in) {
      hard_view_.C = h.C.data();
      hard_view_.lower = h.lo.data();
      hard_view_.upper = h.hi.data();
      hard_view_.m_in = h.m_in;
    }
  }
  if (views_.empty() && (hard_view_.m_eq + hard_view_.m_in) > 0) {  // hard rows only: min-norm x within them
    LevelView v;
    v.A = empty_.E.data();
    v.b = empty_.e.data();
    v.m_eq = 1;
    views_.push_back(v);
  }
  planned_ = true;
}

bool Core::fill(Index gi) {
  Group& g = groups_[static_cast<size_t>(gi)];
  Index i = 0, j = 0;
  // weights: equality rows first, then inequality rows (the stack's weight × the term's own)
  Index wi = 0, wj = g.m_eq;
  for (const Entry& en : entries_) {
    if (en.level != gi) continue;
    const Term& t = *en.term;
    if (en.m_eq) {
      g.E.middleRows(i, en.m_eq) = t.A;
      g.e.segment(i, en.m_eq) = t.b;
      i += en.m_eq;
    }
    if (en.m_in) {
      g.C.middleRows(j, en.m_in) = t.C;
      g.lo.segment(j, en.m_in) = t.lower;
      g.hi.segment(j, en.m_in) = t.upper;
      j += en.m_in;
    }
    if (gi == 0) continue;
    const VectorXd& own = t.row_weights();
    const Index m = en.m_eq + en.m_in;
    for (Index r = 0; r < m; ++r) {
      double w = en.weight.size() == 1 ? en.weight[0] : en.weight[r];
      if (own.size()) w *= own[r];
      if (r < en.m_eq) g.w[wi++] = w;
      else g.w[wj++] = w;
    }
  }
  return rows_ok(g.E, g.e, g.C, g.lo, g.hi);  // one finiteness check for every row of the level
}

int Core::first_bad(Index gi) const {
  for (size_t k = 0; k < entries_.size(); ++k) {
    const Entry& en = entries_[k];
    if (en.level != gi) continue;
    const Term& t = *en.term;
    if (!rows_ok(t.A, t.b, t.C, t.lower, t.upper)) return static_cast<int>(k);
  }
  return -1;
}

int Core::step(const double* q, double t, double dt, double* x, double* q_next) {
  const Index nv = kin_.nv(), nq = kin_.nq();
  Eigen::Map<VectorXd> xo(x, nv);
  Eigen::Map<VectorXd> qn(q_next, nq);
  bad_term_ = -1;
  xo.setZero();
  result_.code = kOk;
  result_.message.clear();
  if (!kin_.update(q)) {  // a non-finite entry, or a unit block off by more than kUnitTolerance
    qn = Eigen::Map<const VectorXd>(q, nq);  // never read: the caller raises
    return kTickBadQ;
  }
  for (size_t k = 0; k < entries_.size(); ++k)
    if (entries_[k].term->max_gain() * dt > 1.0 + 1e-12) {
      bad_term_ = static_cast<int>(k);
      qn = Eigen::Map<const VectorXd>(q, nq);
      return kTickBadGain;
    }
  for (int late = 0; late < 2; ++late)  // the terms that read others' state of this tick last
    for (size_t k = 0; k < entries_.size(); ++k) {
      Term& term = *entries_[k].term;
      if (term.late() != static_cast<bool>(late)) continue;
      term.compute(kin_, dt, t);
      if (!term.failure.empty()) {
        bad_term_ = static_cast<int>(k);
        qn = Eigen::Map<const VectorXd>(q, nq);
        return kTickTermFailed;
      }
    }
  if (layout_changed()) allocate();
  for (size_t g = 0; g < groups_.size(); ++g)
    if (!fill(static_cast<Index>(g))) {
      bad_term_ = first_bad(static_cast<Index>(g));
      kin_.integrate(kin_.q(), xo.data(), q_next);
      return kTickBadRows;
    }
  int code = kTickOk;
  if (!views_.empty()) {
    solver_.solve(nv, hard_view_, views_, result_);
    code = result_.code;
    if (code == kOk) xo = result_.x;
    else if (code == kLevelFailed && result_.failed_level > 1) xo = result_.partial;
  } else {
    result_.costs.resize(0);
    result_.iterations = 0;
  }
  xdt_ = xo * dt;
  kin_.integrate(kin_.q(), xdt_.data(), q_next);  // from the core's copy of q: q_next may alias q
  if (!qn.allFinite()) {  // a step too large to integrate: hold the configuration, never return NaN
    xo.setZero();
    qn = Eigen::Map<const VectorXd>(kin_.q(), nq);
    result_.code = kNonFinite;
    result_.message = "integrating the command gave a non-finite configuration";  // within its reserve
    return kTickNonFinite;
  }
  return code;
}

}  // namespace wbqp
