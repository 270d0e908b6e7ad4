// wbqp._core: the Python binding of the native core (nanobind).
//
// Thin, after proxsuite's bindings: the Python side (wbqp/hqp/backends/native.py) validates
// every input and turns the result codes into wbqp's exceptions; this layer only maps
// arrays onto views, releases the GIL for the solve, and returns plain values. Any C++
// exception that still escapes becomes a RuntimeError, which the Python side reports as
// NoSolutionFound.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>

#include <pinocchio/config.hpp>
#include <Eigen/Core>
#include <cstring>
#include <string>
#include <vector>

#include "hqp.hpp"

namespace nb = nanobind;
using wbqp::Index;

namespace {

using OutArray = nb::ndarray<nb::numpy, double, nb::ndim<1>>;

OutArray to_numpy(const wbqp::VectorXd& v) {
  double* data = new double[static_cast<size_t>(v.size())];
  std::copy(v.data(), v.data() + v.size(), data);
  nb::capsule owner(data, [](void* p) noexcept { delete[] static_cast<double*>(p); });
  return OutArray(data, {static_cast<size_t>(v.size())}, owner);
}

// Arrays are read through the buffer protocol (about 0.1 µs each, against about 1 µs for an
// nb::ndarray import); the views stay held until the solve returns.
class Buffers {
 public:
  ~Buffers() { release(); }
  void reserve(size_t count) { held_.reserve(count); }  // no reallocation while views are held
  void release() {
    for (Py_buffer& b : held_) PyBuffer_Release(&b);
    held_.clear();
  }
  // a float64, C-contiguous array of `ndim` dimensions, or throws
  const double* get(nb::handle h, int ndim, Py_ssize_t* shape, const char* what) {
    held_.emplace_back();
    Py_buffer& b = held_.back();
    if (PyObject_GetBuffer(h.ptr(), &b, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) != 0) {
      held_.pop_back();
      PyErr_Clear();
      throw nb::type_error(what);
    }
    if (b.ndim != ndim || b.itemsize != 8 || !b.format || std::strcmp(b.format, "d") != 0) throw nb::type_error(what);
    for (int i = 0; i < ndim; ++i) shape[i] = b.shape[i];
    return static_cast<const double*>(b.buf);
  }

 private:
  std::vector<Py_buffer> held_;
};

const double* matrix(Buffers& bufs, nb::handle h, Index n, Index* rows, const char* what) {
  if (h.is_none()) {
    *rows = 0;
    return nullptr;
  }
  Py_ssize_t shape[2];
  const double* data = bufs.get(h, 2, shape, "a matrix must be a 2-d float64 C-contiguous array");
  if (static_cast<Index>(shape[1]) != n) throw nb::value_error(what);
  *rows = static_cast<Index>(shape[0]);
  return data;
}

const double* vector(Buffers& bufs, nb::handle h, Index size, const char* what) {
  if (h.is_none()) return nullptr;
  Py_ssize_t shape[1];
  const double* data = bufs.get(h, 1, shape, "a vector must be a 1-d float64 C-contiguous array");
  if (static_cast<Index>(shape[0]) != size) throw nb::value_error(what);
  return data;
}

// (A, b, C, lower, upper, weights, damping, step_limit): arrays float64, C-contiguous, or None
void fill(Buffers& bufs, wbqp::LevelView& v, nb::handle level, Index n) {
  nb::tuple t = nb::borrow<nb::tuple>(level);
  if (t.size() != 8) throw nb::value_error("a level is (A, b, C, lower, upper, weights, damping, step_limit)");
  v.A = matrix(bufs, t[0], n, &v.m_eq, "A must have n columns");
  v.b = vector(bufs, t[1], v.m_eq, "b must have A's rows");
  v.C = matrix(bufs, t[2], n, &v.m_in, "C must have n columns");
  v.lower = vector(bufs, t[3], v.m_in, "lower must have C's rows");
  v.upper = vector(bufs, t[4], v.m_in, "upper must have C's rows");
  v.weights = vector(bufs, t[5], v.m_eq + v.m_in, "weights must have one entry per row");
  v.damping = nb::cast<double>(t[6]);
  v.step_limit = nb::cast<double>(t[7]);
}

struct Solver {
  wbqp::HierarchySolver solver;
  std::vector<wbqp::LevelView> views;
  Buffers buffers;
  wbqp::Result result;

  explicit Solver(const wbqp::Settings& s) : solver(s) {}

  nb::tuple solve(Index n, nb::handle hard, nb::list levels) {
    if (n <= 0) throw nb::value_error("n must be positive");
    struct Release {  // the views are released on every path out
      Buffers& b;
      ~Release() { b.release(); }
    } release_views{buffers};
    const size_t p = levels.size();
    buffers.reserve(6 * (p + 1));
    wbqp::LevelView hv;
    if (!hard.is_none()) fill(buffers, hv, hard, n);
    views.resize(p);
    for (size_t k = 0; k < p; ++k) {
      views[k] = wbqp::LevelView();
      fill(buffers, views[k], levels[k], n);
    }
    {
      nb::gil_scoped_release release;
      solver.solve(n, hv, views, result);
    }
    nb::object partial = nb::none();
    if (result.code == wbqp::kLevelFailed && result.failed_level > 1) partial = nb::cast(to_numpy(result.partial));
    // info as Solver returns it: the figures, and what the core has checked (finite x, hard
    // rows on their scaled tolerance) and computed (the level costs), so Python adds nothing
    nb::dict info;
    info["iterations"] = result.iterations;
    info["qp_levels"] = result.qp_levels;
    info["minimum_norm"] = result.minimum_norm;
    info["path"] = result.least_squares ? "least-squares" : "active-set";
    info["costs"] = to_numpy(result.costs);
    info["hard_violation"] = result.hard_violation;
    info["checked"] = true;
    return nb::make_tuple(result.code, to_numpy(result.x), info, result.failed_level, partial, result.message);
  }
};

}  // namespace

// The same source builds two modules (CMakeLists.txt): wbqp._core for any x86-64 (SSE2) and,
// where the compiler can, wbqp._core_avx2 with AVX2 and FMA (x86-64-v3), which
// wbqp/hqp/backends/native.py loads on a CPU that has them: 30 % fewer instructions per solve.
#ifndef WBQP_MODULE
#define WBQP_MODULE _core
#endif
#define WBQP_STR2(x) #x
#define WBQP_STR(x) WBQP_STR2(x)

NB_MODULE(WBQP_MODULE, m) {
  m.doc() = "wbqp's native core (C++): the strict-priority hierarchy solver. Use it through wbqp.hqp.";
  m.def("cpu_has_avx2_fma", []() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
    return false;
#endif
  }, "True when this CPU runs the AVX2 + FMA build (wbqp._core_avx2).");
  nb::class_<wbqp::Settings>(m, "Settings")
      .def(nb::init<>())
      .def_rw("rank_tol", &wbqp::Settings::rank_tol)
      .def_rw("feas_tol", &wbqp::Settings::feas_tol)
      .def_rw("violated_tol", &wbqp::Settings::violated_tol)
      .def_rw("hard_tol", &wbqp::Settings::hard_tol)
      .def_rw("max_iter_factor", &wbqp::Settings::max_iter_factor);
  nb::class_<Solver>(m, "HierarchySolver")
      .def(nb::init<const wbqp::Settings&>(), nb::arg("settings") = wbqp::Settings())
      .def("solve", &Solver::solve, nb::arg("n"), nb::arg("hard").none(), nb::arg("levels"),
           "Solve; returns (code, x, info, failed_level, partial, message).")
      .def("reset", [](Solver& s) { s.solver.reset(); }, "Forget the kept active sets.");
  m.attr("OK") = static_cast<int>(wbqp::kOk);
  m.attr("LEVEL_FAILED") = static_cast<int>(wbqp::kLevelFailed);
  m.attr("INFEASIBLE_HARD") = static_cast<int>(wbqp::kInfeasibleHard);
  m.attr("NON_FINITE") = static_cast<int>(wbqp::kNonFinite);
  nb::dict build;
  build["build_type"] = WBQP_BUILD_TYPE;
  build["native_arch"] = static_cast<bool>(WBQP_NATIVE_ARCH);
  build["module"] = WBQP_STR(WBQP_MODULE);
#if defined(__AVX2__) && defined(__FMA__)
  build["isa"] = "avx2+fma";
#else
  build["isa"] = "baseline";
#endif
  build["eigen"] = std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                   std::to_string(EIGEN_MINOR_VERSION);
  build["pinocchio_headers"] = PINOCCHIO_VERSION;
#ifdef NDEBUG
  build["assertions"] = false;
#else
  build["assertions"] = true;
#endif
  m.attr("build_info") = build;
}
