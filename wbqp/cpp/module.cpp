// wbqp._core: the Python binding of the native core (nanobind).
//
// Thin, after proxsuite's bindings: the Python side (wbqp/hqp/backends/native.py) validates
// every input and turns the result codes into wbqp's exceptions; this layer only maps
// arrays onto views, releases the GIL for the solve, and returns plain values. Any C++
// exception that still escapes becomes a RuntimeError, which the Python side reports as
// NoSolutionFound.
#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/vector.h>

#include <pinocchio/config.hpp>
#include <Eigen/Core>
#include <cstring>
#include <string>
#include <vector>

#include "core.hpp"
#include "hqp.hpp"
#include "kinematics.hpp"
#include "terms.hpp"

namespace nb = nanobind;
using wbqp::Index;

namespace {

using OutArray = nb::ndarray<nb::numpy, double, nb::ndim<1>>;

// n entries copied into a new 1-D numpy array.
OutArray copy_vec(const double* data, wbqp::Index n) {
  double* out = new double[n > 0 ? static_cast<size_t>(n) : 1];
  if (n) std::copy(data, data + n, out);
  nb::capsule owner(out, [](void* p) noexcept { delete[] static_cast<double*>(p); });
  return OutArray(out, {static_cast<size_t>(n)}, owner);
}

OutArray to_numpy(const wbqp::VectorXd& v) { return copy_vec(v.data(), v.size()); }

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
  // a float64, C-contiguous array of `ndim` dimensions (writable if asked), or throws
  double* get(nb::handle h, int ndim, Py_ssize_t* shape, const char* what, bool writable = false) {
    held_.emplace_back();
    Py_buffer& b = held_.back();
    if (PyObject_GetBuffer(h.ptr(), &b, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0)) != 0) {
      held_.pop_back();
      PyErr_Clear();
      throw nb::type_error(what);
    }
    if (b.ndim != ndim || b.itemsize != 8 || !b.format || std::strcmp(b.format, "d") != 0) throw nb::type_error(what);
    for (int i = 0; i < ndim; ++i) shape[i] = b.shape[i];
    return static_cast<double*>(b.buf);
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

// (A, b, C, lower, upper, weights, damping, step_limit[, singular_threshold, singular_damping,
// singular_step]): arrays float64, C-contiguous, or None; the filter is off when its numbers are left out
void fill(Buffers& bufs, wbqp::LevelView& v, nb::handle level, Index n) {
  nb::tuple t = nb::borrow<nb::tuple>(level);
  if (t.size() != 8 && t.size() != 11)
    throw nb::value_error("a level is (A, b, C, lower, upper, weights, damping, step_limit[, singular_threshold, "
                          "singular_damping, singular_step])");
  v.A = matrix(bufs, t[0], n, &v.m_eq, "A must have n columns");
  v.b = vector(bufs, t[1], v.m_eq, "b must have A's rows");
  v.C = matrix(bufs, t[2], n, &v.m_in, "C must have n columns");
  v.lower = vector(bufs, t[3], v.m_in, "lower must have C's rows");
  v.upper = vector(bufs, t[4], v.m_in, "upper must have C's rows");
  v.weights = vector(bufs, t[5], v.m_eq + v.m_in, "weights must have one entry per row");
  v.damping = nb::cast<double>(t[6]);
  v.step_limit = nb::cast<double>(t[7]);
  if (t.size() == 11) {
    v.singular_threshold = nb::cast<double>(t[8]);
    v.singular_damping = nb::cast<double>(t[9]);
    v.singular_step = nb::cast<double>(t[10]);
  }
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
    info["damping"] = to_numpy(result.damping);
    if (result.filtered) {  // only then are they estimated (each array costs about a µs)
      info["conditioning"] = to_numpy(result.conditioning);
      info["exact_step"] = to_numpy(result.exact_step);
    }
    info["hard_violation"] = result.hard_violation;
    info["cold_retry"] = result.cold_retry;
    info["checked"] = true;
    return nb::make_tuple(result.code, to_numpy(result.x), info, result.failed_level, partial, result.message);
  }
};


// ------------------------------------------------------------------ the compiled tick
// A view of one of a term's row buffers (valid until its next compute), kept alive by the term.
using RowsArray = nb::ndarray<nb::numpy, const double>;

RowsArray rows_view(const wbqp::RowMatrixXd& m) {
  return RowsArray(m.data(), {static_cast<size_t>(m.rows()), static_cast<size_t>(m.cols())}, nb::handle());
}
RowsArray vec_view(const wbqp::VectorXd& v) { return RowsArray(v.data(), {static_cast<size_t>(v.size())}, nb::handle()); }

// Core.step(q, t, dt, x, q_next) -> code; q, x, q_next float64 C-contiguous (−1: an array is not).
int core_step(wbqp::Core& core, const wbqp::Kinematics& kin, nb::handle q, double t, double dt, nb::handle x,
              nb::handle q_next) {
  Buffers bufs;
  bufs.reserve(3);
  Py_ssize_t sq, sx, sn;
  try {
    const double* pq = bufs.get(q, 1, &sq, "q");
    double* px = bufs.get(x, 1, &sx, "x", true);
    double* pn = bufs.get(q_next, 1, &sn, "q_next", true);
    if (sq != kin.nq() || sx != kin.nv() || sn != kin.nq()) return -1;
    nb::gil_scoped_release release;
    return core.step(pq, t, dt, px, pn);
  } catch (const nb::builtin_exception&) {  // Buffers::get: not a float64 C-contiguous 1-d array
    return -1;
  }
}

// A (rows × cols) row-major block copied into a new numpy array.
nb::ndarray<nb::numpy, double> copy_rows(const double* data, wbqp::Index rows, wbqp::Index cols) {
  const size_t size = static_cast<size_t>(rows * cols);
  double* out = new double[size > 0 ? size : 1];
  if (size) std::copy(data, data + size, out);
  nb::capsule owner(out, [](void* p) noexcept { delete[] static_cast<double*>(p); });
  return nb::ndarray<nb::numpy, double>(out, {static_cast<size_t>(rows), static_cast<size_t>(cols)}, owner);
}

// One level (or the hard rows) of the last step as a dict of copies (IKController.record): A, b, C,
// lower, upper (absent when the level has none), weights (equality rows first) and its damping.
nb::dict level_dict(const wbqp::LevelView& v, wbqp::Index n, bool hard) {
  nb::dict d;
  if (v.m_eq) {
    d["A"] = copy_rows(v.A, v.m_eq, n);
    d["b"] = copy_vec(v.b, v.m_eq);
  }
  if (v.m_in) {
    d["C"] = copy_rows(v.C, v.m_in, n);
    d["lower"] = copy_vec(v.lower, v.m_in);
    d["upper"] = copy_vec(v.upper, v.m_in);
  }
  if (!hard) {
    if (v.weights) d["weights"] = copy_vec(v.weights, v.m_eq + v.m_in);
    d["damping"] = v.damping;
    d["step_limit"] = v.step_limit;
    d["singular_threshold"] = v.singular_threshold;
    d["singular_damping"] = v.singular_damping;
    d["singular_step"] = v.singular_step;
  }
  return d;
}

nb::dict core_info(const wbqp::Core& core) {
  const wbqp::Result& r = core.result();
  nb::dict info;
  info["iterations"] = r.iterations;
  info["qp_levels"] = r.qp_levels;
  info["minimum_norm"] = r.minimum_norm;
  info["path"] = r.least_squares ? "least-squares" : "active-set";
  info["costs"] = to_numpy(r.costs);
  info["damping"] = to_numpy(r.damping);
  if (r.filtered) {
    info["conditioning"] = to_numpy(r.conditioning);
    info["exact_step"] = to_numpy(r.exact_step);
  }
  info["hard_violation"] = r.hard_violation;
  info["cold_retry"] = r.cold_retry;
  info["failed_level"] = r.failed_level;
  info["message"] = r.message;
  return info;
}

void bind_tick(nb::module_& m) {
  using namespace wbqp;
  nb::class_<Kinematics>(m, "Kinematics", "The compiled core's copy of a robot's pinocchio model, and its data.")
      .def(nb::init<>())
      .def("add_joint", &Kinematics::add_joint)
      .def("set_inertia", &Kinematics::set_inertia)
      .def("add_frame", &Kinematics::add_frame)
      .def("finalize", &Kinematics::finalize)
      .def_prop_ro("nq", &Kinematics::nq)
      .def_prop_ro("nv", &Kinematics::nv)
      .def_prop_ro("njoints", &Kinematics::njoints)
      .def_prop_ro("nframes", &Kinematics::nframes)
      .def("idx_q", &Kinematics::idx_q)
      .def("idx_v", &Kinematics::idx_v)
      .def("update", [](Kinematics& k, nb::handle q) {  // false: q refused (see Kinematics::update)
        Buffers bufs;
        return k.update(vector(bufs, q, k.nq(), "q must have nq entries"));
      })
      .def("translation", [](const Kinematics& k, Index f) { return Vector3d(k.translation(f)); })
      .def("rotation", [](const Kinematics& k, Index f) { return Matrix3d(k.rotation(f)); })
      .def("frame_jacobian", [](const Kinematics& k, Index f) {
        Matrix6Xd J(6, k.nv());
        k.frame_jacobian(f, J);
        return Eigen::MatrixXd(J);
      })
      .def("com", [](Kinematics& k) { return Vector3d(k.com()); })
      .def("com_jacobian", [](Kinematics& k) { return Eigen::MatrixXd(k.com_jacobian()); });

  nb::class_<Term>(m, "Term", "A compiled term: its rows after compute (views, valid until the next compute).")
      .def("compute", &Term::compute, nb::arg("kin"), nb::arg("dt"), nb::arg("t"))
      .def_prop_ro("A", [](const Term& t) { return rows_view(t.A); }, nb::rv_policy::reference_internal)
      .def_prop_ro("b", [](const Term& t) { return vec_view(t.b); }, nb::rv_policy::reference_internal)
      .def_prop_ro("C", [](const Term& t) { return rows_view(t.C); }, nb::rv_policy::reference_internal)
      .def_prop_ro("lower", [](const Term& t) { return vec_view(t.lower); }, nb::rv_policy::reference_internal)
      .def_prop_ro("upper", [](const Term& t) { return vec_view(t.upper); }, nb::rv_policy::reference_internal)
      .def_prop_ro("max_gain", &Term::max_gain)
      .def_prop_ro("row_weights", [](const Term& t) { return VectorXd(t.row_weights()); })
      .def_rw("computed", &Term::computed)
      .def_ro("failure", &Term::failure);
  nb::class_<ExternalTerm, Term>(m, "ExternalTerm", "A term whose rows Python computes (set_rows before each tick).")
      .def(nb::init<>())
      .def("set_rows", [](ExternalTerm& t, nb::handle A, nb::handle b, nb::handle C, nb::handle lo, nb::handle hi) {
        // float64 C-contiguous arrays (or None); assigned in place while the shapes stay the same
        Buffers bufs;
        bufs.reserve(5);
        Py_ssize_t sa[2] = {0, 0}, sv[1] = {0};
        if (A.is_none()) {
          t.A.resize(0, 0);
          t.b.resize(0);
        } else {
          const double* pa = bufs.get(A, 2, sa, "A must be a 2-d float64 C-contiguous array");
          const double* pb = bufs.get(b, 1, sv, "b must be a 1-d float64 C-contiguous array");
          if (sv[0] != sa[0]) throw nb::value_error("b must have A's rows");
          t.A = Eigen::Map<const wbqp::RowMatrixXd>(pa, sa[0], sa[1]);
          t.b = Eigen::Map<const wbqp::VectorXd>(pb, sv[0]);
        }
        if (C.is_none()) {
          t.C.resize(0, 0);
          t.lower.resize(0);
          t.upper.resize(0);
        } else {
          Py_ssize_t sl[1] = {0}, su[1] = {0};
          const double* pc = bufs.get(C, 2, sa, "C must be a 2-d float64 C-contiguous array");
          const double* pl = bufs.get(lo, 1, sl, "lower must be a 1-d float64 C-contiguous array");
          const double* pu = bufs.get(hi, 1, su, "upper must be a 1-d float64 C-contiguous array");
          if (sl[0] != sa[0] || su[0] != sa[0]) throw nb::value_error("lower and upper must have C's rows");
          t.C = Eigen::Map<const wbqp::RowMatrixXd>(pc, sa[0], sa[1]);
          t.lower = Eigen::Map<const wbqp::VectorXd>(pl, sl[0]);
          t.upper = Eigen::Map<const wbqp::VectorXd>(pu, su[0]);
        }
      }, nb::arg("A").none(), nb::arg("b").none(), nb::arg("C").none(), nb::arg("lower").none(),
           nb::arg("upper").none())
      .def("set_gain", &ExternalTerm::set_gain)
      .def("set_row_weights", &ExternalTerm::set_row_weights);
  nb::class_<Task, Term>(m, "Task", "A compiled task (rows J q̇ = v_ff + K e).")
      .def("set_indices", &Task::set_indices)
      .def("set_gain", &Task::set_gain)
      .def("set_gains", &Task::set_gains)
      .def("set_mask", &Task::set_mask)
      .def("set_velocity", &Task::set_velocity)
      .def("evaluate", &Task::evaluate_at, nb::arg("kin"))
      .def_prop_ro("dim", &Task::dim)
      .def_prop_ro("error", [](const Task& t) { return VectorXd(t.error()); })
      .def_prop_ro("jacobian", [](const Task& t) { return rows_view(t.jacobian()); }, nb::rv_policy::reference_internal);
  nb::class_<FrameTask, Task>(m, "FrameTask")
      .def(nb::init<Index, Index, Index, bool, bool>(), nb::arg("nv"), nb::arg("frame"), nb::arg("base"),
           nb::arg("position"), nb::arg("orientation"))
      .def("set_point", &FrameTask::set_point)
      .def("set_hold_offset", &FrameTask::set_hold_offset)
      .def("set_position_target", &FrameTask::set_position_target)
      .def("set_pose_target", &FrameTask::set_pose_target)
      .def("set_position_checked", &FrameTask::set_position_checked)
      .def("set_rotation_target", &FrameTask::set_rotation_target)
      .def("clear_targets", &FrameTask::clear_targets)
      .def("set_twist", &FrameTask::set_twist)
      .def("position_target", [](const FrameTask& t) -> nb::object {
        return t.has_position_target() ? nb::cast(Vector3d(t.position_target())) : nb::none();
      })
      .def("rotation_target", [](const FrameTask& t) -> nb::object {
        return t.has_rotation_target() ? nb::cast(Matrix3d(t.rotation_target())) : nb::none();
      })
      .def_prop_ro("w_e", &FrameTask::w_e);
  nb::class_<CoMTask, Task>(m, "CoMTask")
      .def(nb::init<Index>(), nb::arg("nv"))
      .def("set_target", &CoMTask::set_target)
      .def("set_target_checked", &CoMTask::set_target_checked)
      .def("target", [](const CoMTask& t) -> nb::object {
        return t.has_target() ? nb::cast(Vector3d(t.target())) : nb::none();
      });
  nb::class_<PostureTask, Task>(m, "PostureTask")
      .def(nb::init<Index, Index, const IndexVector&>(), nb::arg("nv"), nb::arg("nq"), nb::arg("v"))
      .def("set_reference", &PostureTask::set_reference)
      .def("set_joint_weights", &PostureTask::set_joint_weights);
  nb::class_<JointVelocityTask, Task>(m, "JointVelocityTask")
      .def(nb::init<Index, const IndexVector&>(), nb::arg("nv"), nb::arg("v"));
  nb::class_<ContactTask, Task>(m, "ContactTask")
      .def(nb::init<Index, const IndexVector&, double, bool>(), nb::arg("nv"), nb::arg("frames"), nb::arg("radius"),
           nb::arg("rolling"))
      .def("set_normal", &ContactTask::set_normal)
      .def("set_anchor", &ContactTask::set_anchor)
      .def("clear_anchor", &ContactTask::clear_anchor)
      .def("set_tilt", &ContactTask::set_tilt)
      .def("set_anchor_rotation", &ContactTask::set_anchor_rotation)
      .def("anchor", [](const ContactTask& t, Index i) -> nb::object {
        return t.anchored(i) ? nb::cast(Vector3d(t.anchor(i))) : nb::none();
      })
      .def("anchor_rotation", [](const ContactTask& t, Index i) -> nb::object {
        return t.rotation_anchored(i) ? nb::cast(Matrix3d(t.anchor_rotation(i))) : nb::none();
      })
      .def("plane", [](const ContactTask& t) { return Eigen::MatrixXd(t.plane()); });
  nb::class_<CamberTask, Task>(m, "CamberTask")
      .def(nb::init<Index, const IndexVector&, const std::vector<Vector3d>&>(), nb::arg("nv"), nb::arg("frames"),
           nb::arg("axes"))
      .def("set_normal", &CamberTask::set_normal);
  using Points = Eigen::Matrix<double, Eigen::Dynamic, 2>;
  nb::class_<WheelFootprintTask, Task>(m, "WheelFootprintTask")
      .def(nb::init<Index, const IndexVector&, Index>(), nb::arg("nv"), nb::arg("frames"), nb::arg("base"))
      .def("set_target", &WheelFootprintTask::set_target)
      .def("target", [](const WheelFootprintTask& t) -> nb::object {
        return t.has_target() ? nb::cast(VectorXd(t.target())) : nb::none();
      });
  nb::class_<SupportPolygon, Term>(m, "SupportPolygon")
      .def(nb::init<Index, const IndexVector&, const std::vector<Vector3d>&>(), nb::arg("nv"), nb::arg("frames"),
           nb::arg("offsets"))
      .def("set_points", &SupportPolygon::set_points, nb::arg("frames"), nb::arg("offsets"))
      .def_prop_ro("points", [](const SupportPolygon& t) { return Points(t.points()); })
      .def("set_gain", &SupportPolygon::set_gain)
      .def("set_margin", &SupportPolygon::set_margin)
      .def_prop_ro("value", [](const SupportPolygon& t) { return VectorXd(t.value()); })
      .def_prop_ro("order", [](const SupportPolygon& t) { return t.order(); })
      .def_static("hull", [](const Points& pts) -> nb::object {
        std::vector<Index> order;
        return SupportPolygon::hull(pts, order) ? nb::cast(order) : nb::none();
      });
  nb::class_<SteeringTask::Wheel>(m, "SteeringWheel")
      .def(nb::init<>())
      .def_rw("frame", &SteeringTask::Wheel::frame)
      .def_rw("axis", &SteeringTask::Wheel::axis)
      .def_rw("sign", &SteeringTask::Wheel::sign)
      .def_rw("steer_v", &SteeringTask::Wheel::steer_v)
      .def_rw("steer_q", &SteeringTask::Wheel::steer_q)
      .def_rw("lo", &SteeringTask::Wheel::lo)
      .def_rw("hi", &SteeringTask::Wheel::hi);
  nb::class_<SteeringTask, Task>(m, "SteeringTask")
      .def(nb::init<Index, const std::vector<SteeringTask::Wheel>&, Index, double>(), nb::arg("nv"), nb::arg("wheels"),
           nb::arg("base"), nb::arg("radius"))
      .def("set_normal", &SteeringTask::set_normal)
      .def("set_params", &SteeringTask::set_params)
      .def("set_twist", &SteeringTask::set_twist)
      .def("set_twist_source", &SteeringTask::set_twist_source, nb::arg("source").none(), nb::keep_alive<1, 2>())
      .def("set_footprint_source", &SteeringTask::set_footprint_source, nb::arg("source").none(), nb::arg("index"),
           nb::keep_alive<1, 2>())
      .def("set_preview", &SteeringTask::set_preview)
      .def("set_footprint", &SteeringTask::set_footprint)
      .def("reset", &SteeringTask::reset)
      .def("command", [](const SteeringTask& t) -> nb::object {
        return t.has_command() ? nb::cast(VectorXd(t.command())) : nb::none();
      })
      .def("footprint", [](const SteeringTask& t) -> nb::object {
        return t.has_footprint() ? nb::cast(Points(t.footprint())) : nb::none();
      })
      .def_prop_ro("desired", [](const SteeringTask& t) { return VectorXd(t.desired()); })
      .def_prop_ro("heading", [](const SteeringTask& t) { return VectorXd(t.heading()); })
      .def_prop_ro("points", [](const SteeringTask& t) { return Points(t.points()); })
      .def_prop_ro("limits", [](const SteeringTask& t) { return Points(t.limits()); })
      .def_prop_ro("desired_twist", [](const SteeringTask& t) { return Vector3d(t.desired_twist()); });
  m.def("wrap_angle", &wrap_angle);
  m.def("orientation_error", [](const Matrix3d& R_des, const Matrix3d& R) {
    Vector3d e;
    const double we = orientation_error(R_des, R, e);
    return std::make_pair(e, we);
  }, "Report eq. 19 with the short-path sign: (e, w_e) of the rotation from R to R_des (the terms' own).");
  m.def("steering_angles", [](const Vector3d& twist, const Points& points, const Points& relative,
                              const VectorXd& current, const Points& limits, double dead_zone) {
    VectorXd out(points.rows());
    steering_angles(twist, points, relative, current, limits, dead_zone, out);
    return out;
  });
  nb::class_<JointLimits, Term>(m, "JointLimits")
      .def(nb::init<Index, const IndexVector&, const IndexVector&, const VectorXd&, const VectorXd&, bool>(),
           nb::arg("nv"), nb::arg("q"), nb::arg("v"), nb::arg("lower"), nb::arg("upper"), nb::arg("velocity"))
      .def("set_gain", &JointLimits::set_gain)
      .def("set_bounds", &JointLimits::set_bounds)
      .def("set_speed_range", &JointLimits::set_speed_range)
      .def_prop_ro("value", [](const JointLimits& t) { return VectorXd(t.value()); });

  nb::class_<Core>(m, "Core", "One controller tick in compiled code (wbqp.IKController's compiled path).")
      .def(nb::init<Kinematics&, const Settings&>(), nb::arg("kin"), nb::arg("settings"), nb::keep_alive<1, 2>())
      .def("clear_plan", &Core::clear_plan)
      .def("add", &Core::add, nb::arg("term"), nb::arg("level"), nb::arg("weight"))
      .def("set_damping", &Core::set_damping)
      .def("reset", [](Core& c) { c.solver().reset(); })
      .def("info", &core_info)
      .def_prop_ro("bad_term", &Core::bad_term)
      .def_prop_ro("level_numbers", [](const Core& c) { return c.level_numbers(); })
      .def("x", [](const Core& c) { return to_numpy(c.result().x); })
      .def("hierarchy", [](const Core& c) {  // (hard rows or None, [one dict per level_numbers entry])
        const LevelView& h = c.hard_rows();
        nb::object hard = h.m_eq + h.m_in ? nb::object(level_dict(h, c.nv(), true)) : nb::none();
        nb::list levels;
        for (size_t k = 0; k < c.level_numbers().size(); ++k) levels.append(level_dict(c.levels()[k], c.nv(), false));
        return nb::make_tuple(hard, levels);
      }, "The hierarchy the last step solved, copied (IKController.record).");
  m.def("core_step", &core_step, nb::arg("core"), nb::arg("kin"), nb::arg("q"), nb::arg("t"), nb::arg("dt"),
        nb::arg("x"), nb::arg("q_next"), "One compiled tick: returns its code (−1: an array is not float64 contiguous).");
}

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
  bind_tick(m);
  nb::dict tick;
  tick["OK"] = static_cast<int>(wbqp::kTickOk);
  tick["LEVEL_FAILED"] = static_cast<int>(wbqp::kTickLevelFailed);
  tick["INFEASIBLE_HARD"] = static_cast<int>(wbqp::kTickInfeasibleHard);
  tick["NON_FINITE"] = static_cast<int>(wbqp::kTickNonFinite);
  tick["BAD_GAIN"] = static_cast<int>(wbqp::kTickBadGain);
  tick["BAD_ROWS"] = static_cast<int>(wbqp::kTickBadRows);
  tick["BAD_Q"] = static_cast<int>(wbqp::kTickBadQ);
  tick["TERM_FAILED"] = static_cast<int>(wbqp::kTickTermFailed);
  m.attr("TICK") = tick;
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
