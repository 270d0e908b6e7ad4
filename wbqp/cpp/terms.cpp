// wbqp native core: the built-in terms' rows. See terms.hpp; each term's derivation is in the
// docstring of its Python class (wbqp/tasks/*.py, wbqp/constraints/*.py).
#include "terms.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace wbqp {

namespace {
constexpr double kInfinity = std::numeric_limits<double>::infinity();

inline Matrix3d skew(const Vector3d& v) {
  Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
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

double orientation_error(const Matrix3d& R_des, const Matrix3d& R, Vector3d& e) {
  const Eigen::Quaterniond q(Matrix3d(R_des * R.transpose()));
  if (q.w() < 0.0) {  // the short path: θ ≤ π
    e = -q.vec();
    return -q.w();
  }
  e = q.vec();
  return q.w();
}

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
  }
  select_rows();
  computed = true;
}

void Task::select_rows() {
  for (size_t r = 0; r < idx_.size(); ++r) A.row(static_cast<Index>(r)) = J_.row(idx_[r]);
  for (Index c : mask_) A.col(c).setZero();
}

// ------------------------------------------------------------------ FrameTask (eq. 17–19, 22–23)
FrameTask::FrameTask(Index nv, Index frame, Index base, bool position, bool orientation)
    : Task(3 * (Index(position) + Index(orientation)), nv), frame_(frame), base_(base), position_(position),
      orientation_(orientation), Jf_(6, nv), Jb_(6, nv), Jt_(3, nv) {}

bool FrameTask::set_pose_target(const Vector3d& p, const Matrix3d& R) {
  const bool rotation = R.allFinite() && (R.transpose() * R - Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-6 &&
                        R.determinant() > 0.0;
  if (!rotation || !within(p, kMaxPosition)) return false;
  set_position_target(p);
  set_rotation_target(R);
  return true;
}

bool FrameTask::set_position_checked(const Vector3d& p) {
  if (!within(p, kMaxPosition)) return false;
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
    Jf_.topRows<3>().noalias() -= skew(r) * Jf_.bottomRows<3>();
    p += r;
  }
  if (base_ >= 0) {  // relative to the base: R_bᵀ(p − p_b), R_bᵀR, R_bᵀ(J_v − J_v,b + [p − p_b]× J_ω,b), R_bᵀ(J_ω − J_ω,b)
    kin.frame_jacobian(base_, Jb_);
    const Matrix3d& Rb = kin.rotation(base_);
    const Vector3d d = p - kin.translation(base_);
    Jf_.topRows<3>().noalias() += skew(d) * Jb_.bottomRows<3>();
    Jf_ -= Jb_;
    Jt_.noalias() = Rb.transpose() * Jf_.topRows<3>();  // products into the scratch: no temporaries
    Jf_.topRows<3>() = Jt_;
    Jt_.noalias() = Rb.transpose() * Jf_.bottomRows<3>();
    Jf_.bottomRows<3>() = Jt_;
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
    J_.middleRows<3>(o).noalias() = error_rate_map(eo, we_) * Jf_.bottomRows<3>();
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
      R_ref_(frames.size(), Matrix3d::Identity()), has_p_(frames.size(), 0), has_R_(frames.size(), 0), Jf_(6, nv),
      Jt_(3, nv) {}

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
      Jt_ = Jf_.topRows<3>();
      Jt_.noalias() += (r_ * skew(n_)) * Jf_.bottomRows<3>();
      J_.middleRows<2>(k).noalias() = T_ * Jt_;
      J_.row(k + 2).noalias() = n_.transpose() * Jf_.topRows<3>();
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
      J_.middleRows<2>(k + 3).noalias() = (T_ * error_rate_map(eo, we)) * Jf_.bottomRows<3>();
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
    J_.row(k).noalias() = u.cross(n_).transpose() * Jf_.bottomRows<3>();
  }
}

// ------------------------------------------------------------------ JointLimits
JointLimits::JointLimits(Index nv, const IndexVector& q, const IndexVector& v, const VectorXd& lo, const VectorXd& hi,
                         bool velocity)
    : q_(q), v_(v), lo_(lo), hi_(hi), value_(VectorXd::Zero(static_cast<Index>(q.size()))),
      v_lo_(VectorXd::Constant(static_cast<Index>(q.size()), -kInfinity)),
      v_hi_(VectorXd::Constant(static_cast<Index>(q.size()), kInfinity)), velocity_(velocity) {
  const Index m = static_cast<Index>(v.size());
  C.setZero(m, nv);
  for (Index i = 0; i < m; ++i) C(i, v[static_cast<size_t>(i)]) = 1.0;
  lower.resize(m);
  upper.resize(m);
}

void JointLimits::compute(Kinematics& kin, double dt, double) {
  if (velocity_) {
    lower = lo_;
    upper = hi_;
    computed = true;
    return;
  }
  const double* q = kin.q();
  for (Index i = 0; i < static_cast<Index>(q_.size()); ++i) {
    const double g = value_[i] = q[q_[static_cast<size_t>(i)]];
    const double below = lo_[i] - g, above = hi_[i] - g;  // ±inf where a side is open
    if (below > 0.0) {  // under its range: back at the speed limit, the last stretch in one step
      lower[i] = std::min(below / dt, v_hi_[i]);
      upper[i] = std::max(gain_ * above, lower[i]);
    } else if (above < 0.0) {  // over it
      upper[i] = std::max(above / dt, v_lo_[i]);
      lower[i] = std::min(gain_ * below, upper[i]);
    } else {  // K (g_min − g) ≤ q̇ ≤ K (g_max − g)
      lower[i] = gain_ * below;
      upper[i] = gain_ * above;
    }
  }
  computed = true;
}

}  // namespace wbqp

namespace wbqp {

// ------------------------------------------------------------------ WheelFootprintTask (eq. 24–25)
WheelFootprintTask::WheelFootprintTask(Index nv, const IndexVector& frames, Index base)
    : Task(2 * static_cast<Index>(frames.size()), nv), frames_(frames), base_(base),
      target_(VectorXd::Zero(2 * static_cast<Index>(frames.size()))), Jf_(6, nv), Jb_(6, nv), Jt_(3, nv) {}

void WheelFootprintTask::evaluate(Kinematics& kin) {
  if (base_ >= 0) kin.frame_jacobian(base_, Jb_);
  for (size_t i = 0; i < frames_.size(); ++i) {
    kin.frame_jacobian(frames_[i], Jf_);
    Vector3d p = kin.translation(frames_[i]);
    const Index k = 2 * static_cast<Index>(i);
    if (base_ >= 0) {  // the centre relative to the base, in its axes: R_bᵀ(p − p_b), R_bᵀ(J_v − J_v,b + [p − p_b]× J_ω,b)
      const Matrix3d& Rb = kin.rotation(base_);
      const Vector3d d = p - kin.translation(base_);
      p = Rb.transpose() * d;
      Jt_ = Jf_.topRows<3>() - Jb_.topRows<3>();
      Jt_.noalias() += skew(d) * Jb_.bottomRows<3>();
      J_.middleRows<2>(k).noalias() = Rb.transpose().topRows<2>() * Jt_;
    } else {
      J_.middleRows<2>(k) = Jf_.topRows<2>();
    }
    e_.segment<2>(k) = p.head<2>();  // X, for now
  }
  if (!has_target_) {  // hold the first tick's footprint
    target_ = e_;
    has_target_ = true;
  }
  e_ = target_ - e_;
}

// ------------------------------------------------------------------ SupportPolygon (§2.5)
SupportPolygon::SupportPolygon(Index nv, const IndexVector& frames, const std::vector<Vector3d>& offsets) : nv_(nv) {
  A.resize(0, 0);
  b.resize(0);
  set_points(frames, offsets);
}

void SupportPolygon::set_points(const IndexVector& frames, const std::vector<Vector3d>& offsets) {
  frames_ = frames;
  offsets_ = offsets;
  offsets_.resize(frames.size(), Vector3d::Zero());
  pts_.resize(static_cast<Index>(frames.size()), 2);
  Jw_.assign(frames.size(), Matrix6Xd(6, nv_));
  order_.clear();
  computed = false;
}

bool SupportPolygon::hull(const Eigen::Matrix<double, Eigen::Dynamic, 2>& pts, std::vector<Index>& order) {
  // Andrew's monotone chain: the points by (x, y), the lower then the upper chain, counter-clockwise,
  // collinear points left out (written here: a hull of a few wheels needs no library)
  const Index m = pts.rows();
  order.clear();
  if (m < 3) return false;  // no polygon (a lifted foot can leave fewer points)
  std::vector<Index> idx(static_cast<size_t>(m));
  for (Index i = 0; i < m; ++i) idx[static_cast<size_t>(i)] = i;
  std::sort(idx.begin(), idx.end(), [&](Index a, Index b) {
    return pts(a, 0) < pts(b, 0) || (pts(a, 0) == pts(b, 0) && pts(a, 1) < pts(b, 1));
  });
  auto cross = [&](Index o, Index a, Index b) {
    return (pts(a, 0) - pts(o, 0)) * (pts(b, 1) - pts(o, 1)) - (pts(a, 1) - pts(o, 1)) * (pts(b, 0) - pts(o, 0));
  };
  for (int pass = 0; pass < 2; ++pass) {
    const size_t start = order.size();
    for (size_t s = 0; s < idx.size(); ++s) {
      const Index p = pass == 0 ? idx[s] : idx[idx.size() - 1 - s];
      while (order.size() >= start + 2 && cross(order[order.size() - 2], order.back(), p) <= 0.0) order.pop_back();
      order.push_back(p);
    }
    order.pop_back();  // the last point of a chain starts the other
  }
  return order.size() >= 3;
}

bool SupportPolygon::order_holds() const {
  // still convex, and every point inside every edge (the vertices lie on theirs)
  const size_t k = order_.size();
  const double tol = 1e-12 * (1.0 + pts_.cwiseAbs().maxCoeff());
  for (size_t e = 0; e < k; ++e) {
    const Eigen::RowVector2d a = pts_.row(order_[e]), b = pts_.row(order_[(e + 1) % k]), c = pts_.row(order_[(e + 2) % k]);
    const Eigen::RowVector2d d = b - a, d2 = c - b;
    if (!(d.x() * d2.y() - d.y() * d2.x() > 0.0)) return false;
    const Eigen::RowVector2d n(d.y(), -d.x());
    const double na = n.dot(a);
    for (Index i = 0; i < pts_.rows(); ++i)
      if (!(pts_.row(i).dot(n) - na <= tol)) return false;
  }
  return true;
}

void SupportPolygon::compute(Kinematics& kin, double, double) {
  failure.clear();
  for (size_t i = 0; i < frames_.size(); ++i) {
    const Vector3d p = kin.translation(frames_[i]) + kin.rotation(frames_[i]) * offsets_[i];
    pts_.row(static_cast<Index>(i)) = p.head<2>().transpose();
  }
  if (order_.empty() || !order_holds()) {
    if (!hull(pts_, order_)) {
      order_.clear();
      failure = "collinear";
      return;
    }
  }
  const Index k = static_cast<Index>(order_.size()), nv = nv_;
  for (size_t i = 0; i < frames_.size(); ++i) {  // the points' J_v = J_v,o − [R·offset]× J_ω (world axes)
    kin.frame_jacobian(frames_[i], Jw_[i]);
    if (!offsets_[i].isZero(0.0))
      Jw_[i].topRows<3>().noalias() -= skew(kin.rotation(frames_[i]) * offsets_[i]) * Jw_[i].bottomRows<3>();
  }
  const Eigen::Vector2d c = kin.com().head<2>();
  const auto Jc = kin.com_jacobian().topRows<2>();
  if (C.rows() != k) {
    C.resize(k, nv);
    lower.resize(k);
    upper.resize(k);
    value_.resize(k);
  }
  for (Index e = 0; e < k; ++e) {
    const Index i = order_[static_cast<size_t>(e)], j = order_[static_cast<size_t>((e + 1) % k)];
    const Eigen::Vector2d a = pts_.row(i).transpose(), d = pts_.row(j).transpose() - a;
    const double length = d.norm();
    const Eigen::Vector2d n = Eigen::Vector2d(d.y(), -d.x()) / length;  // P d / ‖d‖, outward
    const Eigen::Vector2d r = c - a;
    value_[e] = n.dot(r);
    const Eigen::Vector2d proj = r - n * n.dot(r);  // (I − n nᵀ) r
    const Eigen::RowVector2d projP(-proj.y(), proj.x());  // projᵀ P
    const auto Ji = Jw_[static_cast<size_t>(i)].topRows<2>();
    const auto Jj = Jw_[static_cast<size_t>(j)].topRows<2>();
    C.row(e).noalias() = n.transpose() * Jc;
    C.row(e).noalias() -= n.transpose() * Ji;
    C.row(e).noalias() += (projP / length) * Jj;
    C.row(e).noalias() -= (projP / length) * Ji;
    lower[e] = -kInfinity;
    upper[e] = gain_ * (-margin_ - value_[e]);
  }
  computed = true;
}

// ------------------------------------------------------------------ steering (eq. 27–29)
double wrap_angle(double a) {
  constexpr double kTwoPi = 2.0 * M_PI;
  double m = std::fmod(a + M_PI, kTwoPi);
  if (m != 0.0 && m < 0.0) m += kTwoPi;  // Python's float %: the sign of the divisor
  return m - M_PI;
}

namespace {
// Of β + kπ, the candidate inside the limits nearest the current angle (wbqp.control.steering._best_flip)
double best_flip(double beta, const double* current, const double* limits) {
  const double ref = current ? *current : beta;
  const double base = ref + wrap_angle(beta - ref);
  int best = 0;
  double best_score = kInfinity;
  bool any_inside = false;
  if (limits)
    for (int k = -4; k <= 4; ++k) {
      const double c = base + M_PI * k;
      any_inside = any_inside || (c >= limits[0] && c <= limits[1]);
    }
  for (int k = -4; k <= 4; ++k) {
    const double c = base + M_PI * k, tie = 1e-9 * std::abs(k);
    double score;
    if (limits && !any_inside) {
      score = std::max(limits[0] - c, c - limits[1]) + tie;  // unreachable: the nearest to the range
    } else {
      if (limits && !(c >= limits[0] && c <= limits[1])) continue;
      score = std::abs(c - ref) + tie;
    }
    if (score < best_score) {  // the first of equal scores, as numpy's argmin
      best = k;
      best_score = score;
    }
  }
  return base + M_PI * best;
}
}  // namespace

void steering_angles(const Vector3d& twist, const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 2>>& points,
                     const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 2>>& relative,
                     const Eigen::Ref<const VectorXd>& current,
                     const Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 2>>& limits, double dead_zone,
                     Eigen::Ref<VectorXd> out) {
  constexpr double kIcrMax = 1.0e3;  // m: beyond, eq. 28 instead of the ICR form (eq. 27)
  const double vx = twist[0], vy = twist[1], w = twist[2];
  const bool icr = w != 0.0 && std::hypot(-vy / w, vx / w) <= kIcrMax;
  const double cx = icr ? -vy / w : 0.0, cy = icr ? vx / w : 0.0;
  const double travel = (vx != 0.0 || vy != 0.0) ? std::atan2(vy, vx) : 0.0;
  for (Index i = 0; i < points.rows(); ++i) {
    const double px = points(i, 0), py = points(i, 1);
    double ux = icr ? -w * (py - cy) : vx - w * py;  // eq. 27 (perpendicular to the ICR radius), else eq. 28
    double uy = icr ? w * (px - cx) : vy + w * px;
    if (relative.rows()) {
      ux += relative(i, 0);
      uy += relative(i, 1);
    }
    const double speed = std::hypot(ux, uy);
    const double beta = travel + wrap_angle(std::atan2(uy, ux) - travel);  // one branch for all wheels
    const double* cur = current.size() ? current.data() + i : nullptr;
    if (speed > dead_zone) {
      const double lim[2] = {limits.rows() ? limits(i, 0) : 0.0, limits.rows() ? limits(i, 1) : 0.0};
      out[i] = best_flip(beta, cur, limits.rows() ? lim : nullptr);
    } else {
      out[i] = cur ? *cur : 0.0;  // the dead zone: hold
    }
  }
}

SteeringTask::SteeringTask(Index nv, const std::vector<Wheel>& wheels, Index base, double radius)
    : Task(static_cast<Index>(wheels.size()), nv), wheels_(wheels), base_(base), r_(radius), T_(plane_basis(n_)),
      Jf_(6, nv), row_b_(nv) {
  const Index m = static_cast<Index>(wheels.size());
  command_.setZero(m);
  desired_.setZero(m);
  heading_.setZero(m);
  step_.setZero(m);
  points_.setZero(m, 2);
  footprint_.setZero(m, 2);
  rel_.setZero(m, 2);
  limits_.setZero(m, 2);
  set_gain(10.0);
}

void SteeringTask::set_normal(const Vector3d& n) {
  n_ = n;
  T_ = plane_basis(n);
}

void SteeringTask::set_params(double rate_limit, double dead_zone, double regulation_gain, double limit_margin,
                              bool feedback) {
  rate_limit_ = rate_limit;
  dead_zone_ = dead_zone;
  regulation_gain_ = regulation_gain;
  limit_margin_ = limit_margin;
  feedback_ = feedback;
}

void SteeringTask::evaluate(Kinematics& kin) {
  // ψ_i = atan2(t_b·d, t_a·d) − atan2(t_b·x_b, t_a·x_b), d = s (u × n); J_ψ exact (wbqp/tasks/steering.py)
  const Vector3d xb = kin.rotation(base_).col(0);
  const Vector3d xT = xb - n_ * n_.dot(xb);
  const double nx2 = xT.dot(xT);
  if (nx2 < 1e-12) {
    failure = "heading";
    return;
  }
  h_ = xT / std::sqrt(nx2);
  lat_ = n_.cross(h_);
  kin.frame_jacobian(base_, Jf_);
  row_b_.noalias() = (-(n_.cross(xT) / nx2).transpose() * skew(xb)) * Jf_.bottomRows<3>();
  const double psi_b = std::atan2(T_.row(1).dot(xb), T_.row(0).dot(xb));
  const Matrix3d skew_n = skew(n_);
  const Vector3d& ob = kin.translation(base_);
  for (size_t i = 0; i < wheels_.size(); ++i) {
    const Wheel& w = wheels_[i];
    const Vector3d u = kin.rotation(w.frame) * w.axis;
    const Vector3d d = w.sign * u.cross(n_);
    const double d2 = d.dot(d);
    if (d2 < 1e-12) {
      failure = "spin:" + std::to_string(i);
      return;
    }
    kin.frame_jacobian(w.frame, Jf_);
    const Index k = static_cast<Index>(i);
    J_.row(k).noalias() = ((w.sign * (n_.cross(d) / d2)).transpose() * skew_n * skew(u)) * Jf_.bottomRows<3>();
    J_.row(k) -= row_b_;
    heading_[k] = wrap_angle(std::atan2(T_.row(1).dot(d), T_.row(0).dot(d)) - psi_b);
    const Vector3d p = kin.translation(w.frame) - r_ * n_ - ob;
    points_(k, 0) = h_.dot(p);
    points_(k, 1) = lat_.dot(p);
  }
  if (!has_command_) {
    command_ = heading_;
    has_command_ = true;
  }
  for (Index k = 0; k < dim_; ++k) e_[k] = wrap_angle(command_[k] - heading_[k]);
}

void SteeringTask::twist_now(Vector3d& out) const {
  if (!twist_src_) {
    out = twist_;
    return;
  }
  const FrameTask& src = *twist_src_;
  Eigen::Matrix<double, 6, 1> v6 = src.twist();  // world axes
  if (feedback_ && src.computed) {  // + K·e: the twist the task commands (small-angle yaw)
    Eigen::Matrix<double, 6, 1> k = Eigen::Matrix<double, 6, 1>::Zero();  // a frame task has at most 6 rows
    const IndexVector& idx = src.indices();
    for (size_t r = 0; r < idx.size(); ++r) k[idx[r]] = src.gain(static_cast<Index>(r));
    const VectorXd& e = src.error();
    if (src.position()) v6.head<3>() += k.head<3>().cwiseProduct(e.head<3>());
    if (src.orientation()) {
      const Index o = src.position() ? 3 : 0;
      v6.tail<3>() += 2.0 * k.segment<3>(o).cwiseProduct(e.segment<3>(o));
    }
  }
  out << h_.dot(v6.head<3>()), lat_.dot(v6.head<3>()), n_.dot(v6.tail<3>());
}

void SteeringTask::reachable(Kinematics& kin) {
  // the heading range of each wheel on the command's branch, from its steering joint's limits
  const double* q = kin.q();
  for (size_t i = 0; i < wheels_.size(); ++i) {
    const Wheel& w = wheels_[i];
    const Index k = static_cast<Index>(i);
    const double psi = command_[k] - wrap_angle(command_[k] - heading_[k]);
    const double s = J_(k, w.steer_v);
    const double lo = w.lo + limit_margin_ - q[w.steer_q], hi = w.hi - limit_margin_ - q[w.steer_q];
    const double a = psi + s * lo, b = psi + s * hi;
    limits_(k, 0) = std::abs(s) < 0.1 ? -1e3 : std::min(a, b);
    limits_(k, 1) = std::abs(s) < 0.1 ? 1e3 : std::max(a, b);
  }
}

void SteeringTask::compute(Kinematics& kin, double dt, double) {
  failure.clear();
  evaluate(kin);
  if (!failure.empty()) return;
  Vector3d tw;
  twist_now(tw);
  if (has_preview_ && std::max(std::hypot(tw[0], tw[1]), std::abs(tw[2])) < dead_zone_) tw = preview_;  // standstill
  used_twist_ = tw;
  if (fp_src_ && fp_src_->has_target()) {  // the footprint task's target steers the wheels to their new places
    const VectorXd& X = fp_src_->target();
    for (size_t i = 0; i < wheels_.size(); ++i) footprint_.row(static_cast<Index>(i)) = X.segment<2>(2 * fp_index_[i]);
    has_footprint_ = true;
  }
  if (!has_footprint_) {
    footprint_ = points_;
    has_footprint_ = true;
  }
  rel_ = regulation_gain_ * (footprint_ - points_);  // eq. 29's wheel-position regulation
  reachable(kin);
  steering_angles(tw, points_, rel_, command_, limits_, dead_zone_, desired_);
  for (Index k = 0; k < dim_; ++k) {
    step_[k] = std::min(std::max(desired_[k] - command_[k], -rate_limit_ * dt), rate_limit_ * dt);
    command_[k] += step_[k];
    e_[k] = wrap_angle(command_[k] - heading_[k]);
  }
  // rows J_ψ q̇ = sat(β̇ + K e, ±rate_limit |∂ψ/∂q_steer|)
  const IndexVector& idx = indices();
  for (size_t r = 0; r < idx.size(); ++r) {
    const Index i = idx[r], row = static_cast<Index>(r);
    const double bound = rate_limit_ * std::abs(J_(i, wheels_[static_cast<size_t>(i)].steer_v));
    b[row] = std::min(std::max(step_[i] / dt + gain(row) * e_[i], -bound), bound);
  }
  select_rows();
  computed = true;
}

}  // namespace wbqp
