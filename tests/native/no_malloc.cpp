// The no-allocation check of the native solver (run by tests/test_native_core.py).
//
// Built with EIGEN_RUNTIME_NO_MALLOC and assertions on: after a first solve of each size (which
// allocates the workspace), Eigen's heap allocations are forbidden and every other allocation
// (std::vector growth, new) is counted by the operator new below. The solves then run on
// different random hierarchies, cold and warm, equality-only and with inequality levels, hard
// equalities and bounds, damping, step limits and the singular-value filter; one in seven is smaller (n = 12 in a workspace
// sized for 20), which the assertions check for blocks written at the workspace's width.
#include <cstdio>
#include <cstdlib>
#include <new>
#include <random>

#include "hqp.hpp"
#include "counting_new.hpp"

using namespace wbqp;

struct Problem {
  std::vector<RowMatrixXd> A, C;
  std::vector<VectorXd> b, lo, hi, w;
  RowMatrixXd Ah, Ch;
  VectorXd bh, loh, hih;
  std::vector<LevelView> levels;
  LevelView hard;
};

static void make(Problem& P, std::mt19937& gen, Index n, double bound, bool ineq, bool damped) {
  std::normal_distribution<double> nd;
  const Index sizes[4] = {6, 3, 6, n};
  P.A.resize(4); P.C.resize(4); P.b.resize(4); P.lo.resize(4); P.hi.resize(4); P.w.resize(4); P.levels.resize(4);
  for (int k = 0; k < 4; ++k) {
    P.A[k].resize(sizes[k], n);
    for (Index i = 0; i < P.A[k].size(); ++i) P.A[k].data()[i] = nd(gen);
    P.b[k].resize(sizes[k]);
    for (Index i = 0; i < sizes[k]; ++i) P.b[k][i] = nd(gen);
    const Index mi = (ineq && k == 1) ? 4 : 0;
    P.C[k].resize(mi, n);
    for (Index i = 0; i < P.C[k].size(); ++i) P.C[k].data()[i] = nd(gen);
    P.lo[k] = VectorXd::Constant(mi, 0.5);
    P.hi[k] = VectorXd::Constant(mi, kInf);
    P.w[k] = VectorXd::Constant(sizes[k] + mi, 1.0);
    LevelView& v = P.levels[k];
    v = LevelView();
    v.A = P.A[k].data(); v.b = P.b[k].data(); v.m_eq = sizes[k];
    if (mi) { v.C = P.C[k].data(); v.lower = P.lo[k].data(); v.upper = P.hi[k].data(); v.m_in = mi; }
    v.weights = P.w[k].data();
    if (damped && k == 2) { v.damping = 0.1; v.step_limit = 0.5; }
    // the singular-value filter on the others, ungated and with a high threshold so that it damps often
    if (damped && k != 2) { v.singular_threshold = 0.3; v.singular_damping = 0.2; v.singular_step = 0.0; }
  }
  P.Ah.resize(2, n);
  for (Index i = 0; i < P.Ah.size(); ++i) P.Ah.data()[i] = nd(gen);
  P.bh = VectorXd::Zero(2);
  P.Ch = RowMatrixXd::Identity(n, n);
  P.loh = VectorXd::Constant(n, -bound);
  P.hih = VectorXd::Constant(n, bound);
  P.hard = LevelView();
  P.hard.A = P.Ah.data(); P.hard.b = P.bh.data(); P.hard.m_eq = 2;
  P.hard.C = P.Ch.data(); P.hard.lower = P.loh.data(); P.hard.upper = P.hih.data(); P.hard.m_in = n;
}

int main() {
  std::mt19937 gen(2017);
  const Index n = 20;
  HierarchySolver solver;
  Result out;
  Problem P;
  long solves = 0, qp = 0;
  const Index n_small = 12;
  Result out_small;  // a Result per size: resizing its x would allocate (the solver's workspace does not)
  // the first solve of the largest case allocates the workspace, the first small one its Result
  make(P, gen, n, 0.05, true, true);
  solver.solve(n, P.hard, P.levels, out);
  make(P, gen, n_small, 0.05, true, true);
  solver.solve(n_small, P.hard, P.levels, out_small);
  for (int round = 0; round < 200; ++round) {
    const double bound = (round % 3 == 0) ? 10.0 : (round % 3 == 1 ? 0.3 : 0.05);
    const Index size = round % 7 == 3 ? n_small : n;
    make(P, gen, size, bound, round % 2 == 0, round % 4 < 2);
    if (round % 5 == 0) solver.reset();
    Result& res = size == n ? out : out_small;
    Eigen::internal::set_is_malloc_allowed(false);
    g_counting = true;
    solver.solve(size, P.hard, P.levels, res);
    g_counting = false;
    Eigen::internal::set_is_malloc_allowed(true);
    ++solves;
    qp += !res.least_squares;
    if (res.code != kOk || !res.x.allFinite()) {
      std::printf("solve %d failed: code %d %s\n", round, res.code, res.message.c_str());
      return 2;
    }
  }
  std::printf("solves %ld (%ld with the active set), allocations %ld\n", solves, qp, g_allocations);
  return g_allocations == 0 ? 0 : 1;
}
