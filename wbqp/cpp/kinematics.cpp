// wbqp native core: the kinematics of the compiled tick, over pinocchio's C++ API. See
// kinematics.hpp. The only translation unit that includes pinocchio (its algorithms are
// header templates, instantiated here; compiling them takes most of the build).
#include "kinematics.hpp"

#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>

#include <cmath>

namespace wbqp {

struct Kinematics::Impl {
  pinocchio::Model model;
  std::unique_ptr<pinocchio::Data> data;
  Eigen::VectorXd q;     // normalised
  Eigen::VectorXd q_in;  // as given
  struct Unit {
    Index at, size;  // q's entries [at, at + size) have norm 1
  };
  std::vector<Unit> units;
  bool valid = false;  // the kinematics are those of q
  bool com_valid = false;
  double total_mass = 0.0;  // the moving links and those welded to the universe [kg]
  Vector3d com = Vector3d::Zero();
  Matrix3Xd Jcom;
};

Kinematics::Kinematics() : impl_(new Impl) {}
Kinematics::~Kinematics() = default;

namespace {
pinocchio::SE3 placement(const Matrix3d& R, const Vector3d& p) { return pinocchio::SE3(R, p); }

// The joint types wbqp's models use (wbqp.RobotModel refuses joints of nv ≠ 1 but the root's).
bool make_joint(const std::string& kind, const Vector3d& axis, pinocchio::JointModel& out) {
  using namespace pinocchio;
  if (kind == "JointModelFreeFlyer") out = JointModelFreeFlyer();
  else if (kind == "JointModelRX") out = JointModelRX();
  else if (kind == "JointModelRY") out = JointModelRY();
  else if (kind == "JointModelRZ") out = JointModelRZ();
  else if (kind == "JointModelRevoluteUnaligned") out = JointModelRevoluteUnaligned(axis);
  else if (kind == "JointModelRUBX") out = JointModelRUBX();
  else if (kind == "JointModelRUBY") out = JointModelRUBY();
  else if (kind == "JointModelRUBZ") out = JointModelRUBZ();
  else if (kind == "JointModelRevoluteUnboundedUnaligned") out = JointModelRevoluteUnboundedUnaligned(axis);
  else if (kind == "JointModelPX") out = JointModelPX();
  else if (kind == "JointModelPY") out = JointModelPY();
  else if (kind == "JointModelPZ") out = JointModelPZ();
  else if (kind == "JointModelPrismaticUnaligned") out = JointModelPrismaticUnaligned(axis);
  else return false;
  return true;
}
}  // namespace

std::string Kinematics::add_joint(const std::string& kind, const Vector3d& axis, int parent, const Matrix3d& R,
                                  const Vector3d& p, const std::string& name, const Eigen::VectorXd& effort,
                                  const Eigen::VectorXd& velocity, const Eigen::VectorXd& lower,
                                  const Eigen::VectorXd& upper) {
  pinocchio::Model& m = impl_->model;
  pinocchio::JointModel joint;
  if (!make_joint(kind, axis, joint))
    return "joint " + name + " is a " + kind + ", which the compiled core does not support (it supports the "
           "free-flyer, revolute, continuous and prismatic joints)";
  if (parent < 0 || parent >= m.njoints) return "joint " + name + ": its parent index is out of range";
  if (effort.size() != joint.nv() || velocity.size() != joint.nv() || lower.size() != joint.nq() ||
      upper.size() != joint.nq())
    return "joint " + name + ": its limits do not match its nq/nv";
  m.addJoint(static_cast<pinocchio::JointIndex>(parent), joint, placement(R, p), name, effort, velocity, lower, upper);
  return "";
}

void Kinematics::set_inertia(int joint, double mass, const Vector3d& lever, const Matrix3d& I) {
  impl_->model.inertias[static_cast<size_t>(joint)] = pinocchio::Inertia(mass, lever, pinocchio::Symmetric3(I));
}

void Kinematics::add_frame(const std::string& name, int parent_joint, int parent_frame, const Matrix3d& R,
                           const Vector3d& p, int type) {
  pinocchio::Model& m = impl_->model;
  // appended as they are (addFrame would merge a repeated name and add the frame's inertia to
  // its joint's, which set_inertia has already given in full)
  m.frames.push_back(pinocchio::Frame(name, static_cast<pinocchio::JointIndex>(parent_joint),
                                      static_cast<pinocchio::FrameIndex>(parent_frame), placement(R, p),
                                      static_cast<pinocchio::FrameType>(type)));
  m.nframes = static_cast<int>(m.frames.size());
}

std::string Kinematics::finalize() {
  Impl& k = *impl_;
  for (const auto& f : k.model.frames)
    if (f.parentJoint >= static_cast<size_t>(k.model.njoints)) return "frame " + f.name + ": its joint index is out of range";
  k.data.reset(new pinocchio::Data(k.model));
  k.q = k.q_in = pinocchio::neutral(k.model);
  k.units.clear();
  for (int j = 1; j < k.model.njoints; ++j) {
    const auto& joint = k.model.joints[static_cast<size_t>(j)];
    if (joint.nq() == 7 && joint.nv() == 6) k.units.push_back({joint.idx_q() + 3, 4});  // (x, y, z, w)
    else if (joint.nq() == 2 && joint.nv() == 1) k.units.push_back({joint.idx_q(), 2});  // (cos, sin)
  }
  k.total_mass = pinocchio::computeTotalMass(k.model) + k.model.inertias[0].mass();
  k.Jcom.setZero(3, k.model.nv);
  k.valid = k.com_valid = false;
  return "";
}

Index Kinematics::nq() const { return impl_->model.nq; }
Index Kinematics::nv() const { return impl_->model.nv; }
int Kinematics::njoints() const { return impl_->model.njoints; }
int Kinematics::nframes() const { return impl_->model.nframes; }
Index Kinematics::idx_q(int joint) const { return impl_->model.idx_qs[static_cast<size_t>(joint)]; }
Index Kinematics::idx_v(int joint) const { return impl_->model.idx_vs[static_cast<size_t>(joint)]; }

bool Kinematics::update(const double* q) {
  Impl& k = *impl_;
  const Eigen::Map<const Eigen::VectorXd> qm(q, k.model.nq);
  if (k.valid && qm == k.q_in) return true;  // the same configuration: the same kinematics
  if (!within(qm, kMaxPosition)) return false;
  for (const Impl::Unit& u : k.units)
    if (!(std::abs(qm.segment(u.at, u.size).norm() - 1.0) <= kUnitTolerance)) return false;
  k.q_in = qm;
  k.q = qm;
  for (const Impl::Unit& u : k.units) k.q.segment(u.at, u.size).normalize();
  k.valid = true;
  pinocchio::computeJointJacobians(k.model, *k.data, k.q);
  pinocchio::updateFramePlacements(k.model, *k.data);
  k.com_valid = false;
  return true;
}

const double* Kinematics::q() const { return impl_->q.data(); }

const Matrix3d& Kinematics::rotation(Index frame) const { return impl_->data->oMf[static_cast<size_t>(frame)].rotation(); }
const Vector3d& Kinematics::translation(Index frame) const {
  return impl_->data->oMf[static_cast<size_t>(frame)].translation();
}

void Kinematics::frame_jacobian(Index frame, Matrix6Xd& J) const {
  J.setZero();  // pinocchio writes the columns of the frame's supporting joints only
  pinocchio::getFrameJacobian(impl_->model, *impl_->data, static_cast<pinocchio::FrameIndex>(frame),
                              pinocchio::LOCAL_WORLD_ALIGNED, J);
}

const Vector3d& Kinematics::com() {
  Impl& k = *impl_;
  if (!k.com_valid) {
    pinocchio::jacobianCenterOfMass(k.model, *k.data, false);  // on update()'s kinematics
    const pinocchio::Inertia& fixed = k.model.inertias[0];
    if (fixed.mass() > 0.0) {  // links welded to the universe: fixed in the world (wbqp/robot.py)
      const double moving = k.total_mass - fixed.mass();
      k.com = (moving * k.data->com[0] + fixed.mass() * fixed.lever()) / k.total_mass;
      k.Jcom = (moving / k.total_mass) * k.data->Jcom;
    } else {
      k.com = k.data->com[0];
      k.Jcom = k.data->Jcom;
    }
    k.com_valid = true;
  }
  return k.com;
}

const Matrix3Xd& Kinematics::com_jacobian() {
  com();
  return impl_->Jcom;
}

void Kinematics::difference(const double* q0, const double* q1, double* out) const {
  const Index nq = impl_->model.nq, nv = impl_->model.nv;
  Eigen::Map<Eigen::VectorXd> d(out, nv);
  pinocchio::difference(impl_->model, Eigen::Map<const Eigen::VectorXd>(q0, nq),
                        Eigen::Map<const Eigen::VectorXd>(q1, nq), d);
}

void Kinematics::integrate(const double* q, const double* v, double* out) const {
  const Index nq = impl_->model.nq, nv = impl_->model.nv;
  Eigen::Map<Eigen::VectorXd> r(out, nq);
  pinocchio::integrate(impl_->model, Eigen::Map<const Eigen::VectorXd>(q, nq), Eigen::Map<const Eigen::VectorXd>(v, nv),
                       r);
}

}  // namespace wbqp
