// wbqp native core: the built-in terms' rows. See terms.hpp; each term's derivation is in the
// docstring of its Python class (wbqp/tasks/*.py, wbqp/constraints/*.py).
#include "terms.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace wbqp {

namespace {
inline Matrix3d skew(const Vector3d& v) {
  Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

// Report eq. 19 with the short-path sign: the vector part e and scalar part w_e of the
// quaternion of R_des Rᵀ, w_e ≥ 0 (wbqp.tasks._kinematics.orientation_error).
inline double orientation_error(const Matrix3d& R_des, const Matrix3d& R, Vector3d& e) {
  const Eigen::Quaterniond q(Matrix3d(R_des * R.transpose()));
  if (q.w() < 0.0) {
    e = -q.vec();
    return -q.w();
  }
  e = q.vec();
  return q.w();
}

// ė = −E ω with E = ½(w_e I + [e]×) (the rate map of the orientation error)
inline Matrix3d error_rate_map(const Vector3d& e, double we) {
  const double x = 0.5 * e.x(), y = 0.5 * e.y(), z = 0.5 * e.z(), w = 0.5 * we;
  Matrix3d E;
  E << w, -z, y, z, w, -x, -y, x, w;
  return E;
}

// ė = F ω_des for a target turning at ω_des, F = ½(w_e I − [e]×)
inline Matrix3d target_rate_map(const Vector3d& e, double we) {
  const double x = 0.5 * e.x(), y = 0.5 * e.y(), z = 0.5 * e.z(), w = 0.5 * we;
  Matrix3d F;
  F << w, z, -y, -z, w, x, y, -x, w;
  return F;
}

// An orthonormal basis (t_a, t_b) of the plane ⊥ n, t_a × t_b = n (wbqp.tasks._kinematics.plane_basis).
inline Matrix23d plane_basis(const Vector3d& n) {
  const Vector3d a = std::abs(n.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  Vector3d ta = a - n * n.dot(a);
  ta /= ta.norm();
  Matrix23d T;
  T.row(0) = ta.transpose();
  T.row(1) = n.cross(ta).transpose();
  return T;
}
}  // namespace

// ------------------------------------------------------------------ Task
Task::Task(Index dim, Index nv) : dim_(dim), nv_(nv), e_(VectorXd::Zero(dim)), J_(RowMatrixXd::Zero(dim, nv)),
                                  ff_(VectorXd::Zero(dim)), scaled_(dim), ffbuf_(dim) {
  idx_.resize(static_cast<size_t>(dim));
  for (Index i = 0; i < dim; ++i) idx_[static_cast<size_t>(i)] = i;
  resize_rows();
}

void Task::resize_rows() {
  const Index m = static_cast<Index>(idx_.size());
  A.setZero(m, nv_);
  b.setZero(m);
}

void Task::set_indices(const IndexVector& idx) {
  idx_ = idx;
  if (gains_.size() && gains_.size() != static_cast<Index>(idx_.size())) gains_.resize(0);
  resize_rows();
}

void Task::set_gain(double k) {
  gain_ = k;
  gains_.resize(0);
}

void Task::set_gains(const VectorXd& k) { gains_ = k; }

void Task::set_mask(const IndexVector& columns) { mask_ = columns; }

void Task::set_velocity(const VectorXd& v) {
  if (v.size() == 0) {
    ff_.setZero();
    ff_zero_ = true;
  } else {
    ff_ = v;
    ff_zero_ = v.isZero(0.0);
  }
}

double Task::max_gain() const { return gains_.size() ? gains_.maxCoeff() : gain_; }

bool Task::feedforward(VectorXd& out) const {
  if (ff_zero_) return false;
  out = ff_;
  return true;
}

void Task::compute(Kinematics& kin, double, double) {
  evaluate(kin);
  scale_error(scaled_);
  const bool ff = feedforward(ffbuf_);
  const Index m = static_cast<Index>(idx_.size());
  for (Index r = 0; r < m; ++r) {
    const Index i = idx_[static_cast<size_t>(r)];
    const double k = gains_.size() ? gains_[r] : gain_;
    b[r] = ff ? k * scaled_[i] + ffbuf_[i] : k * scaled_[i];
    A.row(r) = J_.row(i);
  }
  for (Index c : mask_) A.col(c).setZero();
  computed = true;
}

// ------------------------------------------------------------------ FrameTask (eq. 17–19, 22–23)
FrameTask::FrameTask(Index nv, Index frame, Index base, bool position, bool orientation)
    : Task(3 * (Index(position) + Index(orientation)), nv), frame_(frame), base_(base), position_(position),
      orientation_(orientation), Jf_(6, nv), Jb_(6, nv) {}

bool FrameTask::set_pose_target(const Vector3d& p, const Matrix3d& R) {
  const bool rotation = R.allFinite() && (R.transpose() * R - Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-6 &&
                        R.determinant() > 0.0;
  if (!rotation || !p.allFinite()) return false;
  set_position_target(p);
  set_rotation_target(R);
  return true;
}

bool FrameTask::set_position_checked(const Vector3d& p) {
  if (!p.allFinite()) return false;
  set_position_target(p);
  return true;
}

void FrameTask::evaluate(Kinematics& kin) {
  // the task point in the world: p = o + R·point, J_v = J_v,o − [R·point]× J_ω
  kin.frame_jacobian(frame_, Jf_);
  Matrix3d R = kin.rotation(frame_);
  Vector3d p = kin.translation(frame_);
  if (has_point_) {
    const Vector3d r = R * point_;
    Jf_.topRows<3>() -= skew(r) * Jf_.bottomRows<3>();
    p += r;
  }
  if (base_ >= 0) {  // relative to the base: R_bᵀ(p − p_b), R_bᵀR, R_bᵀ(J_v − J_v,b + [p − p_b]× J_ω,b), R_bᵀ(J_ω − J_ω,b)
    kin.frame_jacobian(base_, Jb_);
    const Matrix3d& Rb = kin.rotation(base_);
    const Vector3d d = p - kin.translation(base_);
    Jf_.topRows<3>() += skew(d) * Jb_.bottomRows<3>() - Jb_.topRows<3>();
    Jf_.bottomRows<3>() -= Jb_.bottomRows<3>();
    Jf_.topRows<3>() = Rb.transpose() * Jf_.topRows<3>();  // a product: evaluated before it is assigned
    Jf_.bottomRows<3>() = Rb.transpose() * Jf_.bottomRows<3>();
    p = Rb.transpose() * d;
    R = Rb.transpose() * R;
  }
  if (!has_p_) {  // hold the first tick's pose (moved by the hold offset)
    p_des_ = p + hold_offset_;
    has_p_ = true;
  }
  if (!has_R_) {
    R_des_ = R;
    has_R_ = true;
  }
  Index o = 0;
  if (position_) {
    J_.topRows<3>() = Jf_.topRows<3>();
    e_.head<3>() = p_des_ - p;
    o = 3;
  }
  if (orientation_) {
    Vector3d eo;
    we_ = orientation_error(R_des_, R, eo);
    J_.middleRows<3>(o) = error_rate_map(eo, we_) * Jf_.bottomRows<3>();
    e_.segment<3>(o) = eo;
  }
}

void FrameTask::scale_error(VectorXd& out) const {
  out = e_;
  if (orientation_) out.tail<3>() *= we_;  // the bounded law: K·w_e·e_o
}

bool FrameTask::feedforward(VectorXd& out) const {
  if (!moving_) return false;
  if (position_) out.head<3>() = twist_.head<3>();
  if (orientation_) out.tail<3>() = target_rate_map(e_.tail<3>(), we_) * twist_.tail<3>();
  return true;
}

// ------------------------------------------------------------------ CoMTask (eq. 20–21)
void CoMTask::evaluate(Kinematics& kin) {
  const Vector3d& c = kin.com();
  if (!has_target_) {
    target_ = c;
    has_target_ = true;
  } else {
    for (int i = 0; i < 3; ++i)
      if (std::isnan(target_[i])) target_[i] = c[i];  // an xy target set before the first tick: hold z
  }
  e_ = target_ - c;
  J_ = kin.com_jacobian();
}

// ------------------------------------------------------------------ PostureTask
PostureTask::PostureTask(Index nv, Index nq, const IndexVector& v)
    : Task(static_cast<Index>(v.size()), nv), v_(v), ref_(VectorXd::Zero(nq)), diff_(nv),
      weights_(VectorXd::Ones(static_cast<Index>(v.size()))) {
  for (size_t i = 0; i < v_.size(); ++i) J_(static_cast<Index>(i), v_[i]) = 1.0;
}

void PostureTask::set_joint_weights(const VectorXd& w) { weights_ = w; }

void PostureTask::update_row_weights() {
  const IndexVector& idx = indices();
  bool ones = true;
  for (Index i : idx) ones = ones && weights_[i] == 1.0;
  if (ones) {
    row_weights_.resize(0);
    return;
  }
  row_weights_.resize(static_cast<Index>(idx.size()));
  for (size_t r = 0; r < idx.size(); ++r) row_weights_[static_cast<Index>(r)] = weights_[idx[r]];
}

void PostureTask::evaluate(Kinematics& kin) {
  kin.difference(kin.q(), ref_.data(), diff_.data());  // q_ref ⊖ q: continuous joints wrap
  for (size_t i = 0; i < v_.size(); ++i) e_[static_cast<Index>(i)] = diff_[v_[i]];
  update_row_weights();
}

// ------------------------------------------------------------------ JointVelocityTask
JointVelocityTask::JointVelocityTask(Index nv, const IndexVector& v) : Task(static_cast<Index>(v.size()), nv) {
  for (size_t i = 0; i < v.size(); ++i) J_(static_cast<Index>(i), v[i]) = 1.0;
  set_gain(0.0);
}

// ------------------------------------------------------------------ ContactTask (eq. 4–8)
ContactTask::ContactTask(Index nv, const IndexVector& frames, double radius, bool rolling)
    : Task((rolling ? 3 : 5) * static_cast<Index>(frames.size()), nv), frames_(frames), r_(radius), rolling_(rolling),
      T_(plane_basis(Vector3d::UnitZ())), p_ref_(frames.size(), Vector3d::Zero()),
      R_ref_(frames.size(), Matrix3d::Identity()), has_p_(frames.size(), 0), has_R_(frames.size(), 0), Jf_(6, nv) {}

void ContactTask::set_normal(const Vector3d& n) {
  // the anchored contact points move with the normal so that the anchored centres stay put
  for (size_t i = 0; i < p_ref_.size(); ++i)
    if (has_p_[i]) p_ref_[i] += r_ * (n_ - n);
  n_ = n;
  T_ = plane_basis(n);
}

void ContactTask::set_anchor(Index wheel, const Vector3d& p) {
  p_ref_[static_cast<size_t>(wheel)] = p;
  has_p_[static_cast<size_t>(wheel)] = 1;
}

void ContactTask::set_anchor_rotation(Index wheel, const Matrix3d& R) {
  R_ref_[static_cast<size_t>(wheel)] = R;
  has_R_[static_cast<size_t>(wheel)] = 1;
}

void ContactTask::clear_anchor(Index wheel) {
  has_p_[static_cast<size_t>(wheel)] = 0;
  has_R_[static_cast<size_t>(wheel)] = 0;
}

void ContactTask::evaluate(Kinematics& kin) {
  const Vector3d offset = r_ * n_;  // the contact point is c − r·n (eq. 5)
  for (size_t i = 0; i < frames_.size(); ++i) {
    const Index f = frames_[i];
    const Vector3d& c = kin.translation(f);
    const Matrix3d& R = kin.rotation(f);
    if (!has_p_[i]) {
      p_ref_[i] = c - offset;
      has_p_[i] = 1;
    }
    kin.frame_jacobian(f, Jf_);
    if (rolling_) {  // rows ta, tb: T J_c q̇ = 0, J_c = J_v + r [n]× J_ω (eq. 6–8); row n: the height
      const Index k = 3 * static_cast<Index>(i);
      J_.middleRows<2>(k) = T_ * (Jf_.topRows<3>() + r_ * (skew(n_) * Jf_.bottomRows<3>()));
      J_.row(k + 2) = n_.transpose() * Jf_.topRows<3>();
      e_.segment<2>(k).setZero();
      e_[k + 2] = n_.dot(p_ref_[i] - (c - offset));
      continue;
    }
    if (!has_R_[i]) {
      R_ref_[i] = R;
      has_R_[i] = 1;
    }
    const Index k = 5 * static_cast<Index>(i);  // rows x, y, z: the point; ta, tb: no turn about the plane's axes
    e_.segment<3>(k) = p_ref_[i] + offset - c;
    J_.middleRows<3>(k) = Jf_.topRows<3>();
    if (tilt_) {
      Vector3d eo;
      const double we = orientation_error(R_ref_[i], R, eo);
      e_.segment<2>(k + 3) = T_ * eo;
      J_.middleRows<2>(k + 3) = (T_ * error_rate_map(eo, we)) * Jf_.bottomRows<3>();
    }
  }
}

// ------------------------------------------------------------------ CamberTask (§3.2)
CamberTask::CamberTask(Index nv, const IndexVector& frames, const std::vector<Vector3d>& axes)
    : Task(static_cast<Index>(frames.size()), nv), frames_(frames), axes_(axes), Jf_(6, nv) {}

void CamberTask::evaluate(Kinematics& kin) {
  for (size_t i = 0; i < frames_.size(); ++i) {
    const Vector3d u = kin.rotation(frames_[i]) * axes_[i];
    kin.frame_jacobian(frames_[i], Jf_);
    const Index k = static_cast<Index>(i);
    e_[k] = -n_.dot(u);  // sin of the camber angle
    J_.row(k) = u.cross(n_).transpose() * Jf_.bottomRows<3>();
  }
}

// ------------------------------------------------------------------ JointLimits
JointLimits::JointLimits(Index nv, const IndexVector& q, const IndexVector& v, const VectorXd& lo, const VectorXd& hi,
                         bool velocity)
    : q_(q), v_(v), lo_(lo), hi_(hi), value_(VectorXd::Zero(static_cast<Index>(q.size()))), velocity_(velocity) {
  const Index m = static_cast<Index>(v.size());
  C.setZero(m, nv);
  for (Index i = 0; i < m; ++i) C(i, v[static_cast<size_t>(i)]) = 1.0;
  lower.resize(m);
  upper.resize(m);
}

void JointLimits::compute(Kinematics& kin, double, double) {
  if (velocity_) {
    lower = lo_;
    upper = hi_;
  } else {  // K (g_min − g) ≤ q̇ ≤ K (g_max − g): ±inf bounds stay ±inf
    const double* q = kin.q();
    for (size_t i = 0; i < q_.size(); ++i) value_[static_cast<Index>(i)] = q[q_[i]];
    lower = gain_ * (lo_ - value_);
    upper = gain_ * (hi_ - value_);
  }
  computed = true;
}

}  // namespace wbqp
