// The no-allocation check of the compiled tick (run by tests/test_native_tick.py).
//
// Built with EIGEN_RUNTIME_NO_MALLOC and assertions on, every operator new counted. The robot
// comes from a file the test writes from the Python pin.Model (joints, inertias, frames: what
// wbqp.native.build_kinematics passes), and is built through Kinematics as the module builds
// it. Two controllers run on it, alternately, after a first tick each (which sizes the
// workspaces): the reference tick's stack (contacts hard, pelvis and CoM, both hands with a
// step limit, posture, joint limits) and the wheeled stack (rolling contacts and camber,
// pelvis, footprint and steering, posture, the support polygon), with moving targets. Eigen
// aborts on any heap allocation, and the program fails on any other. In the last 1000 ticks the
// reference pelvis is sent 25 cm down at 50 1/s, so that its velocity limits bind.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <new>
#include <sstream>
#include <string>

#include "core.hpp"
#include "counting_new.hpp"

using namespace wbqp;

namespace {
// a number token, "inf" and "-inf" included (operator>> reads neither)
double num(std::istream& in) {
  std::string tok;
  in >> tok;
  return std::strtod(tok.c_str(), nullptr);
}
template <int N>
Eigen::Matrix<double, N, 1> read_vec(std::istream& in) {
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = num(in);
  return v;
}
Matrix3d read_mat(std::istream& in) {
  Matrix3d R;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) R(i, j) = num(in);
  return R;
}
VectorXd read_dyn(std::istream& in) {
  int n;
  in >> n;
  VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = num(in);
  return v;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return 3;
  std::ifstream file(argv[1]);
  Kinematics kin;
  std::map<std::string, Index> frames;
  std::vector<SteeringTask::Wheel> wheels;
  IndexVector wheel_frames, actuated_v, limited_q, limited_v, spin_v, steer_v;
  std::vector<Vector3d> axes;
  VectorXd lo, hi, vmax, home;
  double radius = 0.0;
  Index nframes = 1;
  std::string line;
  while (std::getline(file, line)) {
    std::istringstream in(line);
    std::string kind;
    in >> kind;
    if (kind == "joint") {
      std::string type, name;
      int parent;
      in >> type >> parent >> name;
      const Vector3d axis = read_vec<3>(in);
      const Matrix3d R = read_mat(in);
      const Vector3d p = read_vec<3>(in);
      const VectorXd effort = read_dyn(in), velocity = read_dyn(in), lower = read_dyn(in), upper = read_dyn(in);
      const std::string why = kin.add_joint(type, axis, parent, R, p, name, effort, velocity, lower, upper);
      if (!why.empty()) {
        std::printf("%s\n", why.c_str());
        return 3;
      }
    } else if (kind == "inertia") {
      int j;
      in >> j;
      const double m = num(in);
      const Vector3d c = read_vec<3>(in);
      kin.set_inertia(j, m, c, read_mat(in));
    } else if (kind == "frame") {
      std::string name;
      int pj, pf, type;
      in >> name >> pj >> pf >> type;
      const Matrix3d R = read_mat(in);
      kin.add_frame(name, pj, pf, R, read_vec<3>(in), type);
      if (!frames.count(name)) frames[name] = nframes;
      ++nframes;
    } else if (kind == "wheel") {  // frame name, spin axis (link axes), forward sign, steer v, q, limits; spin v
      std::string name;
      SteeringTask::Wheel w;
      Index spin;
      in >> name;
      w.frame = frames.at(name);
      w.axis = read_vec<3>(in);
      w.sign = num(in);
      in >> w.steer_v >> w.steer_q;
      w.lo = num(in);
      w.hi = num(in);
      in >> spin;
      wheels.push_back(w);
      wheel_frames.push_back(w.frame);
      axes.push_back(w.axis);
      spin_v.push_back(spin);
      steer_v.push_back(w.steer_v);
    } else if (kind == "home") {
      home = read_dyn(in);
    } else if (kind == "radius") {
      radius = num(in);
    } else if (kind == "actuated") {  // v index, q index, nq, lower, upper, velocity limit
      Index v, q, nq;
      in >> v >> q >> nq;
      const double l = num(in), u = num(in), vl = num(in);
      actuated_v.push_back(v);
      vmax.conservativeResize(vmax.size() + 1);
      vmax[vmax.size() - 1] = vl;
      if (nq == 1) {
        limited_q.push_back(q);
        limited_v.push_back(v);
        lo.conservativeResize(lo.size() + 1);
        hi.conservativeResize(hi.size() + 1);
        lo[lo.size() - 1] = l;
        hi[hi.size() - 1] = u;
      }
    }
  }
  if (!kin.finalize().empty()) return 3;
  const Index nv = kin.nv(), nq = kin.nq();
  Settings settings;

  // the reference tick: contacts (points only) hard, [pelvis z rx ry rz, CoM x y], [hands, step limit], [posture]
  ContactTask contacts(nv, wheel_frames, radius, false);
  contacts.set_indices({0, 1, 2, 5, 6, 7, 10, 11, 12, 15, 16, 17});
  contacts.set_gain(10.0);
  FrameTask pelvis(nv, frames.at("pelvis"), -1, true, true);
  pelvis.set_indices({2, 3, 4, 5});
  pelvis.set_gain(10.0);
  CoMTask com(nv);
  com.set_indices({0, 1});
  com.set_gain(10.0);
  FrameTask arm1(nv, frames.at("arm1_8"), -1, true, true), arm2(nv, frames.at("arm2_8"), -1, true, true);
  arm1.set_gain(10.0);
  arm2.set_gain(10.0);
  PostureTask posture(nv, nq, actuated_v);
  JointLimits limits(nv, limited_q, limited_v, lo, hi, false);
  JointLimits velocity(nv, actuated_v, actuated_v, -vmax, vmax, true);
  Core ref(kin, settings);
  const VectorXd one = VectorXd::Ones(1);
  ref.add(&contacts, 0, one);
  ref.add(&limits, 0, one);
  ref.add(&velocity, 0, one);
  ref.add(&pelvis, 1, one);
  ref.add(&com, 1, one);
  ref.add(&arm1, 2, one);
  ref.add(&arm2, 2, one);
  ref.add(&posture, 3, one);
  ref.set_damping(2, 0.0, 1.5);

  // the wheeled stack: [rolling, camber], [pelvis, footprint, steering], [posture], the support polygon hard
  ContactTask rolling(nv, wheel_frames, radius, true);
  rolling.set_gain(50.0);
  CamberTask camber(nv, wheel_frames, axes);
  FrameTask pelvis_w(nv, frames.at("pelvis"), -1, true, true);
  pelvis_w.set_gain(5.0);
  WheelFootprintTask footprint(nv, wheel_frames, frames.at("pelvis"));
  IndexVector masked = spin_v;
  masked.insert(masked.end(), steer_v.begin(), steer_v.end());
  footprint.set_mask(masked);
  footprint.set_gain(2.0);
  SteeringTask steering(nv, wheels, frames.at("pelvis"), radius);
  steering.set_twist_source(&pelvis_w);
  steering.set_footprint_source(&footprint, {0, 1, 2, 3});
  PostureTask posture_w(nv, nq, actuated_v);
  posture_w.set_mask(masked);
  // points offset in their frames (a sole's corners are): the offset path allocates nothing either
  SupportPolygon polygon(nv, wheel_frames, std::vector<Vector3d>(wheel_frames.size(), Vector3d(0.0, 0.0, 0.01)));
  Core wheeled(kin, settings);
  wheeled.add(&rolling, 1, one);
  wheeled.add(&camber, 1, one);
  wheeled.add(&pelvis_w, 2, one);
  wheeled.add(&footprint, 2, VectorXd::Constant(1, 0.1));
  wheeled.add(&steering, 2, one);
  wheeled.add(&posture_w, 3, one);
  wheeled.add(&polygon, 0, one);
  wheeled.add(&velocity, 0, one);

  VectorXd q_ref = home, q_wh = home, x(nv), q_next(nq);
  posture.set_reference(home);
  posture_w.set_reference(home);
  const double z0 = 0.72;
  long ticks = 0, qp = 0, failed = 0;
  for (int k = 0; k < 2200; ++k) {
    const double t = 1e-3 * k;
    const bool counting = k >= 200;
    if (counting) {
      Eigen::internal::set_is_malloc_allowed(false);
      g_counting = true;
    }
    if (k < 1200) {
      pelvis.set_position_target(Vector3d(0.0, 0.0, z0 + 0.05 * std::sin(M_PI * t)));
    } else {  // the pelvis 25 cm down at 50 1/s: the velocity limits bind, the active set runs
      pelvis.set_gain(50.0);
      pelvis.set_position_target(Vector3d(0.0, 0.0, z0 - 0.25));
    }
    Eigen::Matrix<double, 6, 1> twist;
    twist << 0.3 * std::min(1.0, t), 0.0, 0.0, 0.0, 0.0, 0.2 * std::min(1.0, t);
    pelvis_w.set_twist(twist);
    int code = ref.step(q_ref.data(), t, 1e-3, x.data(), q_next.data());
    q_ref = q_next;
    qp += !ref.result().least_squares;
    const int code2 = wheeled.step(q_wh.data(), t, 1e-3, x.data(), q_next.data());
    q_wh = q_next;
    if (counting) {
      g_counting = false;
      Eigen::internal::set_is_malloc_allowed(true);
    }
    failed += code == kTickLevelFailed;  // the documented degradation (its path must not allocate either)
    if ((code != kTickOk && code != kTickLevelFailed) || code2 != kTickOk || !q_ref.allFinite() || !q_wh.allFinite()) {
      std::printf("tick %d: codes %d %d (%s%s)\n", k, code, code2, ref.result().message.c_str(),
                  wheeled.result().message.c_str());
      return 2;
    }
    ticks += 2;
  }
  std::printf("ticks %ld (%ld reference ticks with the active set, %ld with a failed level), allocations %ld\n", ticks,
              qp, failed, g_allocations);
  return g_allocations == 0 ? 0 : 1;
}
