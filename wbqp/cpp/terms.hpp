// wbqp native core: the built-in terms' math (the compiled twins of wbqp.tasks and
// wbqp.constraints).
//
// Each Python term class (the interface: arguments, validation, errors, docs) holds one of
// these and forwards every change to it; this is the one implementation of its rows. A term
// computes its rows at the Kinematics' configuration into its own buffers:
//
//     equality rows    A q̇ ≈ b            (A: m_eq × nv, row-major)
//     inequality rows  lower ≤ C q̇ ≤ upper (C: m_in × nv)
//
// and the Core (core.hpp) copies them into the level they belong to. Buffers are sized when
// the row layout changes (indices, wheels), never in a steady tick. The equations are the
// report's (CENTAURO D2.4), numbered beside each term; the derivations and the report's slips
// are in the Python classes' docstrings.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "kinematics.hpp"

namespace wbqp {

using VectorXd = Eigen::VectorXd;
using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Matrix23d = Eigen::Matrix<double, 2, 3>;
using IndexVector = std::vector<Index>;

/// The base of every compiled term: its rows after compute().
class Term {
 public:
  virtual ~Term() = default;
  /// This tick's rows at kin's configuration (kin.update(q) done); t [s], dt [s].
  virtual void compute(Kinematics& kin, double dt, double t) = 0;
  /// The largest gain [1/s] (the tick checks gain·dt ≤ 1).
  virtual double max_gain() const { return 0.0; }
  /// The term's own per-row weights (multiplied by the stack's), or empty for all ones.
  const VectorXd& row_weights() const { return row_weights_; }
  /// Computed after every other term of the tick (it reads their state: Steering).
  virtual bool late() const { return false; }

  RowMatrixXd A, C;
  VectorXd b, lower, upper;
  bool computed = false;
  /// Why the last compute could not write rows (empty: it did); the tick then stops with it.
  std::string failure;

 protected:
  VectorXd row_weights_;
};

/// A term whose rows are computed elsewhere (a Python term): set_rows before each tick.
class ExternalTerm : public Term {
 public:
  void compute(Kinematics&, double, double) override { computed = true; }
  double max_gain() const override { return gain_; }
  void set_gain(double g) { gain_ = g; }
  void set_row_weights(const VectorXd& w) { row_weights_ = w; }

 private:
  double gain_ = 0.0;
};

/// A task: rows J[rows]·q̇ = v_ff[rows] + K·ẽ[rows] with e = x_des − x (report eq. 17, with
/// the sign that converges), ẽ the error the gain multiplies (e, or a bounded form of it),
/// the columns of `mask` zeroed.
class Task : public Term {
 public:
  Task(Index dim, Index nv);
  Index dim() const { return dim_; }
  void set_indices(const IndexVector& idx);   // rows of e, 0-based, distinct
  void set_gain(double k);                    // [1/s]
  void set_gains(const VectorXd& k);          // one per selected row [1/s]
  void set_mask(const IndexVector& columns);  // q̇ columns left alone
  void set_velocity(const VectorXd& v);       // the feed-forward ė_des (dim), or empty for zero
  double max_gain() const override;
  /// e and J at kin's configuration without writing rows (nor advancing a command): the error's value.
  void evaluate_at(Kinematics& kin) {
    failure.clear();
    evaluate(kin);
  }
  double gain(Index row) const { return gains_.size() ? gains_[row] : gain_; }  // of a selected row [1/s]
  void compute(Kinematics& kin, double dt, double t) override;
  const VectorXd& error() const { return e_; }
  const RowMatrixXd& jacobian() const { return J_; }  // J (dim × nv), before the row selection and the mask
  const IndexVector& indices() const { return idx_; }

 protected:
  /// e (dim) and J (dim × nv) with ė = ė_des − J q̇, at kin's configuration.
  virtual void evaluate(Kinematics& kin) = 0;
  /// ẽ: the error the gain multiplies (default e).
  virtual void scale_error(VectorXd& out) const { out = e_; }
  /// ė_des in the error's coordinates into out; false when it is zero.
  virtual bool feedforward(VectorXd& out) const;
  /// A = J[rows] with the masked columns zeroed (b is the caller's).
  void select_rows();

  Index dim_, nv_;
  VectorXd e_;
  RowMatrixXd J_;
  VectorXd ff_;
  bool ff_zero_ = true;

 private:
  void resize_rows();
  IndexVector idx_, mask_;
  double gain_ = 1.0;
  VectorXd gains_;  // per row (empty: gain_)
  VectorXd scaled_, ffbuf_;
};

/// A frame's pose in a base frame (report eq. 17–19): position rows e_p = p_des − p [m] and
/// orientation rows the quaternion error's vector part e_o (eq. 19, short path), with the
/// bounded law E J_ω q̇ = K·w_e·e_o (wbqp/tasks/frame.py). Pelvis (eq. 22–23) is this on the
/// root link in the world.
class FrameTask : public Task {
 public:
  /// frame: the task's frame; base: −1 for the world or a frame index; point [m, frame axes].
  FrameTask(Index nv, Index frame, Index base, bool position, bool orientation);
  void set_point(const Vector3d& p) { point_ = p; has_point_ = !p.isZero(0.0); }
  void set_hold_offset(const Vector3d& p) { hold_offset_ = p; }
  void set_position_target(const Vector3d& p) { p_des_ = p; has_p_ = true; }
  /// The target pose (p [m], R), if p is finite and R a rotation (orthonormal within 1e-6,
  /// determinant +1): set_target's fast path. Returns whether it was taken.
  bool set_pose_target(const Vector3d& p, const Matrix3d& R);
  /// The target position, if finite. Returns whether it was taken.
  bool set_position_checked(const Vector3d& p);
  void set_rotation_target(const Matrix3d& R) { R_des_ = R; has_R_ = true; }
  void clear_targets() { has_p_ = has_R_ = false; }
  void set_twist(const Eigen::Matrix<double, 6, 1>& v) { twist_ = v; moving_ = !v.isZero(0.0); }
  bool has_position_target() const { return has_p_; }
  bool has_rotation_target() const { return has_R_; }
  const Vector3d& position_target() const { return p_des_; }
  const Matrix3d& rotation_target() const { return R_des_; }
  double w_e() const { return we_; }
  bool position() const { return position_; }
  bool orientation() const { return orientation_; }
  bool world() const { return base_ < 0; }
  const Eigen::Matrix<double, 6, 1>& twist() const { return twist_; }

 protected:
  void evaluate(Kinematics& kin) override;
  void scale_error(VectorXd& out) const override;
  bool feedforward(VectorXd& out) const override;

 private:
  Index frame_, base_;
  bool position_, orientation_;
  Vector3d point_ = Vector3d::Zero(), hold_offset_ = Vector3d::Zero(), p_des_ = Vector3d::Zero();
  bool has_point_ = false, has_p_ = false, has_R_ = false, moving_ = false;
  Matrix3d R_des_ = Matrix3d::Identity();
  Eigen::Matrix<double, 6, 1> twist_ = Eigen::Matrix<double, 6, 1>::Zero();
  double we_ = 1.0;
  Matrix6Xd Jf_, Jb_;
  Matrix3Xd Jt_;  // scratch
};

/// The whole-body CoM (report eq. 20–21, with the m_j/M weights): e = c_des − c [m, world].
class CoMTask : public Task {
 public:
  explicit CoMTask(Index nv) : Task(3, nv) {}
  /// The target [m, world]; NaN entries are taken from the first tick's CoM.
  void set_target(const Vector3d& c) { target_ = c; has_target_ = true; }
  bool set_target_checked(const Vector3d& c) {  // a target within ±kMaxPosition: set_target's fast path
    if (!within(c, kMaxPosition)) return false;
    set_target(c);
    return true;
  }
  bool has_target() const { return has_target_; }
  const Vector3d& target() const { return target_; }

 protected:
  void evaluate(Kinematics& kin) override;

 private:
  Vector3d target_ = Vector3d::Zero();
  bool has_target_ = false;
};

/// Joint positions towards a reference: e_j = (q_ref ⊖ q)_j [rad], J the selection.
class PostureTask : public Task {
 public:
  /// v: the v index of each row's joint.
  PostureTask(Index nv, Index nq, const IndexVector& v);
  void set_reference(const VectorXd& q_ref) { ref_ = q_ref; }
  const VectorXd& reference() const { return ref_; }
  void set_joint_weights(const VectorXd& w);  // per joint (dim), dimensionless

 protected:
  void evaluate(Kinematics& kin) override;

 private:
  IndexVector v_;
  VectorXd ref_, diff_, weights_;
  void update_row_weights();
  friend class Task;
};

/// Joint velocities towards a target (regularisation): rows q̇_j = v_des,j [rad/s].
class JointVelocityTask : public Task {
 public:
  JointVelocityTask(Index nv, const IndexVector& v);

 protected:
  void evaluate(Kinematics&) override {}
};

/// Wheels held at fixed ground points (report eq. 4–7): per wheel rows x, y, z (the contact
/// point p_c = c − r·n, eq. 5) and ta, tb (no turn about the ground plane's axes).
/// Rolling (eq. 5–8): per wheel rows ta, tb (the rim point at the contact does not slip) and n
/// (the contact height held).
class ContactTask : public Task {
 public:
  /// frames: the wheel links; rolling: RollingContact's rows.
  ContactTask(Index nv, const IndexVector& frames, double radius, bool rolling);
  void set_normal(const Vector3d& n);                 // unit, world
  void set_anchor(Index wheel, const Vector3d& p);    // the contact point [m, world]
  void set_anchor_rotation(Index wheel, const Matrix3d& R);  // the wheel link's rotation to hold
  void clear_anchor(Index wheel);                      // taken at the next tick
  bool anchored(Index wheel) const { return has_p_[static_cast<size_t>(wheel)]; }
  bool rotation_anchored(Index wheel) const { return has_R_[static_cast<size_t>(wheel)]; }
  const Vector3d& anchor(Index wheel) const { return p_ref_[static_cast<size_t>(wheel)]; }
  const Matrix3d& anchor_rotation(Index wheel) const { return R_ref_[static_cast<size_t>(wheel)]; }
  void set_tilt(bool tilt) { tilt_ = tilt; }          // whether a tilt row is selected
  const Matrix23d& plane() const { return T_; }

 protected:
  void evaluate(Kinematics& kin) override;

 private:
  IndexVector frames_;
  double r_;
  bool rolling_, tilt_ = true;
  Vector3d n_ = Vector3d::UnitZ();
  Matrix23d T_;
  std::vector<Vector3d> p_ref_;
  std::vector<Matrix3d> R_ref_;
  std::vector<char> has_p_, has_R_;
  Matrix6Xd Jf_;
  Matrix3Xd Jt_;  // scratch
};

/// Each wheel's spin axis parallel to the ground (§3.2): e = −nᵀu, J = (u × n)ᵀ J_ω.
class CamberTask : public Task {
 public:
  /// axes: each wheel's spin axis in its link's axes.
  CamberTask(Index nv, const IndexVector& frames, const std::vector<Vector3d>& axes);
  void set_normal(const Vector3d& n) { n_ = n; }

 protected:
  void evaluate(Kinematics& kin) override;

 private:
  IndexVector frames_;
  std::vector<Vector3d> axes_;
  Vector3d n_ = Vector3d::UnitZ();
  Matrix6Xd Jf_;
};

/// The wheel centres' x, y in a base frame (report eq. 24–25): e = X_des − X [m], J their
/// velocity Jacobian's x, y rows (the steering and spin columns masked by default, eq. 25).
class WheelFootprintTask : public Task {
 public:
  WheelFootprintTask(Index nv, const IndexVector& frames, Index base);
  void set_target(const VectorXd& X) { target_ = X; has_target_ = true; }  // (2f) [m, base axes]
  bool has_target() const { return has_target_; }
  const VectorXd& target() const { return target_; }

 protected:
  void evaluate(Kinematics& kin) override;

 private:
  IndexVector frames_;
  Index base_;
  VectorXd target_;
  bool has_target_ = false;
  Matrix6Xd Jf_, Jb_;
  Matrix3Xd Jt_;  // scratch
};

/// The CoM's ground projection inside the support polygon shrunk by a margin (report §2.5):
/// per counter-clockwise hull edge e (from a to b, outward unit normal n_e) the row
/// ∂g_e/∂q q̇ ≤ K (−margin − g_e), g_e = n_eᵀ(c − a) [m] (wbqp/constraints/support_polygon.py).
/// The polygon's points are points fixed in frames: p_i = o_i + R_i·offset_i (a wheel centre:
/// offset 0; a sole's corners: their offsets in the sole's frame).
class SupportPolygon : public Term {
 public:
  SupportPolygon(Index nv, const IndexVector& frames, const std::vector<Vector3d>& offsets);
  /// A new point set (one offset [m, frame axes] per frame entry): the hull is recomputed at the next tick.
  void set_points(const IndexVector& frames, const std::vector<Vector3d>& offsets);
  void set_gain(double k) { gain_ = k; }
  void set_margin(double m) { margin_ = m; }
  double max_gain() const override { return gain_; }
  void compute(Kinematics& kin, double dt, double t) override;
  const VectorXd& value() const { return value_; }
  const std::vector<Index>& order() const { return order_; }  // hull vertices, counter-clockwise
  /// The points' (x, y) [m, world] at the last tick.
  const Eigen::Matrix<double, Eigen::Dynamic, 2>& points() const { return pts_; }
  /// The hull of the points (xy), counter-clockwise (Andrew's monotone chain); false if they are collinear.
  static bool hull(const Eigen::Matrix<double, Eigen::Dynamic, 2>& pts, std::vector<Index>& order);

 private:
  bool order_holds() const;
  IndexVector frames_;
  std::vector<Vector3d> offsets_;
  double gain_ = 20.0, margin_ = 0.05;
  std::vector<Index> order_;
  Eigen::Matrix<double, Eigen::Dynamic, 2> pts_;
  VectorXd value_;
  std::vector<Matrix6Xd> Jw_;
  Index nv_;
};

/// Each wheel's heading to its ICR steering angle (report §3.2, eq. 26–29): the rows
/// J_ψ q̇ = sat(β̇ + K·wrap(β − ψ), ±rate_limit·|∂ψ/∂q_steer|), β the rate-limited command
/// towards the ICR angles of the desired twist (wbqp/tasks/steering.py).
class SteeringTask : public Task {
 public:
  struct Wheel {
    Index frame;       // the wheel link
    Vector3d axis;     // its spin axis in the link's axes
    double sign;       // the forward sign of the spin
    Index steer_v, steer_q;
    double lo, hi;     // the steering joint's limits [rad]
  };
  SteeringTask(Index nv, const std::vector<Wheel>& wheels, Index base, double radius);
  void set_normal(const Vector3d& n);
  void set_params(double rate_limit, double dead_zone, double regulation_gain, double limit_margin, bool feedback);
  void set_twist(const Vector3d& t) { twist_ = t; }
  void set_twist_source(const FrameTask* src) { twist_src_ = src; }  // null: the own twist
  /// The footprint source and, per wheel, its index among the source's wheels (null: none).
  void set_footprint_source(const WheelFootprintTask* src, const IndexVector& index) {
    fp_src_ = src;
    fp_index_ = index;
  }
  void set_preview(const Vector3d& t, bool on) { preview_ = t; has_preview_ = on; }
  void set_footprint(const Eigen::Matrix<double, Eigen::Dynamic, 2>& f) { footprint_ = f; has_footprint_ = true; }
  void reset() { has_command_ = has_footprint_ = false; }
  bool late() const override { return true; }
  void compute(Kinematics& kin, double dt, double t) override;

  // this tick's state
  const VectorXd& command() const { return command_; }    // β [rad]
  bool has_command() const { return has_command_; }
  const VectorXd& desired() const { return desired_; }    // β_des [rad]
  const VectorXd& heading() const { return heading_; }    // ψ [rad]
  const Eigen::Matrix<double, Eigen::Dynamic, 2>& points() const { return points_; }  // [m, base heading frame]
  const Eigen::Matrix<double, Eigen::Dynamic, 2>& footprint() const { return footprint_; }
  bool has_footprint() const { return has_footprint_; }
  const Vector3d& desired_twist() const { return used_twist_; }  // [m/s, m/s, rad/s], base heading frame
  const Eigen::Matrix<double, Eigen::Dynamic, 2>& limits() const { return limits_; }

 protected:
  void evaluate(Kinematics& kin) override;

 private:
  void twist_now(Vector3d& out) const;
  void reachable(Kinematics& kin);
  std::vector<Wheel> wheels_;
  Index base_;
  double r_;
  Vector3d n_ = Vector3d::UnitZ();
  Matrix23d T_;
  double rate_limit_ = 2.0, dead_zone_ = 0.01, regulation_gain_ = 1.0, limit_margin_ = 0.05;
  bool feedback_ = true;
  Vector3d twist_ = Vector3d::Zero(), preview_ = Vector3d::Zero(), used_twist_ = Vector3d::Zero();
  bool has_preview_ = false, has_command_ = false, has_footprint_ = false;
  const FrameTask* twist_src_ = nullptr;
  const WheelFootprintTask* fp_src_ = nullptr;
  IndexVector fp_index_;
  Vector3d h_ = Vector3d::UnitX(), lat_ = Vector3d::UnitY();  // the base's heading frame
  VectorXd command_, desired_, heading_, step_;
  Eigen::Matrix<double, Eigen::Dynamic, 2> points_, footprint_, rel_, limits_;
  Matrix6Xd Jf_;
  Eigen::RowVectorXd row_b_;  // ψ̇_b's row
};

/// Report eq. 19 with the short-path sign: e (the vector part) and w_e ≥ 0 (the scalar part,
/// returned) of the quaternion of R_des Rᵀ, the rotation from R to R_des; ‖e‖ = sin(θ/2).
double orientation_error(const Matrix3d& R_des, const Matrix3d& R, Vector3d& e);

/// Wrap angles to [−π, π) (Python's (a + π) % 2π − π).
double wrap_angle(double a);

/// ICR steering (report eq. 27–29, eq. 28's sign corrected; wbqp/control/steering.py): each
/// wheel's rolling-direction angle [rad] for the twist (v_x, v_y, ω) at the points (n × 2) [m],
/// with ṗ_rel (n × 2, may be empty), the current angles (may be empty) and reachable ranges
/// (n × 2, may be empty), the dead zone [m/s].
void steering_angles(const Vector3d& twist, const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 2>>& points,
                     const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 2>>& relative,
                     const Eigen::Ref<const VectorXd>& current,
                     const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 2>>& limits, double dead_zone,
                     Eigen::Ref<VectorXd> out);

/// Bounds on joint positions at the velocity level: K (q_min − q) ≤ q̇ ≤ K (q_max − q), and
/// on velocities: −s v_max ≤ q̇ ≤ s v_max (gain 0). A joint outside its range is brought back
/// at its speed limit v (set_speed_range) and crosses the last stretch d in one step: the
/// violated side's bound is min(d/dt, v), the other side's no tighter. The rows then stay
/// feasible with velocity limits of v, and the joint is inside after ⌈d/(v dt)⌉ steps.
class JointLimits : public Term {
 public:
  /// q, v: each row's joint's q and v index; lo, hi: its bounds [rad] or [rad/s].
  JointLimits(Index nv, const IndexVector& q, const IndexVector& v, const VectorXd& lo, const VectorXd& hi,
              bool velocity);
  void set_gain(double k) { gain_ = k; }
  void set_bounds(const VectorXd& lo, const VectorXd& hi) { lo_ = lo; hi_ = hi; }
  /// Position limits: each joint's speed range [rad/s] (v_lo ≤ 0 ≤ v_hi; ±inf: unbounded).
  void set_speed_range(const VectorXd& v_lo, const VectorXd& v_hi) { v_lo_ = v_lo; v_hi_ = v_hi; }
  double max_gain() const override { return velocity_ ? 0.0 : gain_; }
  void compute(Kinematics& kin, double dt, double t) override;
  const VectorXd& value() const { return value_; }

 private:
  IndexVector q_, v_;
  VectorXd lo_, hi_, value_, v_lo_, v_hi_;
  bool velocity_;
  double gain_ = 20.0;
};

}  // namespace wbqp
