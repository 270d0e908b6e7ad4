// wbqp native core: the robot's kinematics for the compiled tick (pinocchio C++).
//
// The compiled core's own copy of the robot's pinocchio model, taken field by field from the
// Python pin.Model (wbqp/robot.py: native_kinematics), and its Data. Not shared with the
// pin wheel's library as a C++ object: that library is built for SSE2 and this module also
// for AVX2, where Eigen aligns some fixed-size types differently, so one object laid out by
// both would not be the same object. Every pinocchio algorithm used here is instantiated in
// kinematics.cpp, the only translation unit that includes pinocchio.
//
// Conventions are wbqp's (wbqp/robot.py): q, v in pinocchio order; "world" Jacobians are
// LOCAL_WORLD_ALIGNED (the frame origin's velocity and the angular velocity, world axes).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace wbqp {

using Eigen::Index;
using Matrix3d = Eigen::Matrix3d;
using Vector3d = Eigen::Vector3d;
using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Matrix3Xd = Eigen::Matrix<double, 3, Eigen::Dynamic>;

/// How far from 1 the norm of q's unit blocks (a free-flyer's quaternion, a continuous joint's
/// (cos, sin)) may be: within it update() normalises them, beyond it q is refused.
/// wbqp.robot.UNIT_TOLERANCE is the same number.
constexpr double kUnitTolerance = 1e-3;
/// The largest magnitude of a position [m] or an angle [rad] the core accepts, in q and in
/// targets; beyond it the input is refused (wbqp.terms.MAX_POSITION is the same number).
constexpr double kMaxPosition = 1e4;

/// Every entry of v finite and of magnitude at most `bound` (false for NaN).
template <typename Derived>
bool within(const Eigen::MatrixBase<Derived>& v, double bound) {
  return (v.array().abs() <= bound).all();
}

/// A build error (an unsupported joint type, a bad index): its message is for the user.
struct ModelError {
  std::string message;
};

class Kinematics {
 public:
  Kinematics();
  ~Kinematics();
  Kinematics(const Kinematics&) = delete;
  Kinematics& operator=(const Kinematics&) = delete;

  // ---------------------------------------------------------------- building (once)
  /// Joint `name` of pinocchio type `kind` ("JointModelRZ", "JointModelFreeFlyer", ...; `axis`
  /// for the unaligned ones) under joint `parent`, placed at (R, p) in it; limits per q / v entry.
  /// Returns "" or the reason it cannot be added.
  std::string add_joint(const std::string& kind, const Vector3d& axis, int parent, const Matrix3d& R,
                        const Vector3d& p, const std::string& name, const Eigen::VectorXd& effort,
                        const Eigen::VectorXd& velocity, const Eigen::VectorXd& lower,
                        const Eigen::VectorXd& upper);
  /// The inertia of joint `joint`'s body (0: the links welded to the universe): mass [kg],
  /// centre of mass [m, joint axes], rotational inertia about it [kg m², joint axes].
  void set_inertia(int joint, double mass, const Vector3d& lever, const Matrix3d& I);
  /// Frame `name` on joint `parent_joint` (parent frame `parent_frame`) at (R, p); `type` is
  /// pinocchio's FrameType value. Frame 0 (the universe) exists already.
  void add_frame(const std::string& name, int parent_joint, int parent_frame, const Matrix3d& R,
                 const Vector3d& p, int type);
  /// Done: allocates the Data. Returns "" or the reason the model is unusable.
  std::string finalize();

  Index nq() const;
  Index nv() const;
  int njoints() const;
  int nframes() const;
  Index idx_q(int joint) const;
  Index idx_v(int joint) const;

  // ---------------------------------------------------------------- per tick
  /// Joint Jacobians and frame placements at q (nq), its unit blocks normalised; the CoM is
  /// computed on first use. Returns false, and changes nothing, if q has an entry that is not
  /// finite or beyond ±kMaxPosition, or a unit block whose norm is further than kUnitTolerance
  /// from 1.
  bool update(const double* q);
  const double* q() const;  // the configuration of the last update, normalised
  const Matrix3d& rotation(Index frame) const;     // of frame in the world
  const Vector3d& translation(Index frame) const;  // [m, world]
  /// The frame's LOCAL_WORLD_ALIGNED Jacobian (6 × nv), rows [linear; angular].
  void frame_jacobian(Index frame, Matrix6Xd& J) const;
  /// The whole-body CoM [m, world] and its Jacobian (3 × nv), links welded to the world
  /// counted (as wbqp.RobotModel.com does).
  const Vector3d& com();
  const Matrix3Xd& com_jacobian();
  /// q1 ⊖ q0 (nv): the tangent vector carrying q0 to q1 in unit time.
  void difference(const double* q0, const double* q1, double* out) const;
  /// q ⊕ v (nq), out may not alias q.
  void integrate(const double* q, const double* v, double* out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wbqp
