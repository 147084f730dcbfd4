#include "model.hpp"

#include <cmath>

#include "serial_soa.hpp"

namespace exo::rnea {
namespace {

constexpr double kTol = 1e-9;

V3<double> v3(const Eigen::Vector3d& a) { return {a.x(), a.y(), a.z()}; }
M3<double> m3(const Eigen::Matrix3d& a) {
  M3<double> r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[3 * i + j] = a(i, j);
  return r;
}
Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d s;
  s << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return s;
}

void check_spec(const JointSpec& j) {
  const std::string who = "joint '" + j.name + "': ";
  if (!j.R.allFinite() || !j.p.allFinite() || !j.axis.allFinite())
    throw ModelError(who + "placement or axis is not finite");
  if ((j.R.transpose() * j.R - Eigen::Matrix3d::Identity()).norm() > kTol || j.R.determinant() < 0)
    throw ModelError(who + "R is not a rotation");
  if (j.type != JointType::Fixed && std::fabs(j.axis.norm() - 1.0) > kTol)
    throw ModelError(who + "axis must be a unit vector");
  const Inertia& b = j.body;
  if (!(b.mass_kg >= 0.0) || !b.com_m.allFinite() || !b.about_com_kg_m2.allFinite())
    throw ModelError(who + "mass must be >= 0 and the inertia finite");
  const Eigen::Matrix3d& I = b.about_com_kg_m2;
  if ((I - I.transpose()).norm() > kTol * (1.0 + I.norm()))
    throw ModelError(who + "inertia is not symmetric");
  const Eigen::Vector3d e = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
  const double slack = kTol * (1.0 + e.cwiseAbs().maxCoeff());
  if (e.minCoeff() < -slack || e(0) + e(1) < e(2) - slack)
    throw ModelError(who + "inertia is not physical (negative or breaks the triangle inequality)");
}

// Inertia about the frame origin, accumulated as (m, m c, Ibar).
struct Accumulated {
  double m = 0.0;
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  Eigen::Matrix3d Ibar = Eigen::Matrix3d::Zero();
  void add(const Inertia& b, const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
    const Eigen::Vector3d c = R * b.com_m + p;
    m += b.mass_kg;
    h += b.mass_kg * c;
    Ibar += R * b.about_com_kg_m2 * R.transpose() +
            b.mass_kg * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  }
};

KernelJoint compile(const JointSpec& j, const Eigen::Matrix3d& R, const Eigen::Vector3d& p,
                    const Accumulated& body) {
  KernelJoint k;
  k.type = j.type;
  k.axis = v3(j.axis);
  const Eigen::Vector3d axis_p = R * j.axis;
  const Eigen::Matrix3d B = axis_p * j.axis.transpose();
  k.A = m3(R - B);
  k.B = m3(B);
  k.C = m3(R * skew(j.axis));
  if (j.type == JointType::Prismatic) {  // no rotation: R(q) = A + B
    k.A = m3(R);
    k.B = m3(Eigen::Matrix3d::Zero());
    k.C = m3(Eigen::Matrix3d::Zero());
  }
  k.p = v3(p);
  k.axis_p = v3(axis_p);
  k.mass = body.m;
  k.h = v3(body.h);
  k.Ibar = m3(body.Ibar);
  return k;
}

Eigen::Vector3d any_perpendicular(const Eigen::Vector3d& a) {
  const Eigen::Vector3d t = std::fabs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return a.cross(t).normalized();
}

Eigen::Matrix3d basis_with_axis(const Eigen::Vector3d& z) {
  Eigen::Matrix3d b;
  const Eigen::Vector3d x = any_perpendicular(z);
  b.col(0) = x;
  b.col(1) = z.cross(x);
  b.col(2) = z;
  return b;
}

// Planar chain if every moving joint is revolute and every axis, carried into its parent,
// is parallel to the parent's axis.
std::optional<PlanarChain> detect_planar(const std::vector<JointSpec>& moving,
                                         const std::vector<Eigen::Matrix3d>& R_tree,
                                         const std::vector<Eigen::Vector3d>& p_tree,
                                         const std::vector<Accumulated>& bodies) {
  if (moving.empty()) return std::nullopt;
  PlanarChain chain;
  Eigen::Matrix3d parent_basis;
  for (size_t i = 0; i < moving.size(); ++i) {
    if (moving[i].type != JointType::Revolute) return std::nullopt;
    PlanarJoint pj;
    Eigen::Matrix3d basis;
    if (i == 0) {
      pj.sign = 1.0;
      basis = basis_with_axis(moving[i].axis);
      chain.base_basis = R_tree[0] * basis;
      parent_basis = chain.base_basis;
    } else {
      const Eigen::Vector3d u = R_tree[i] * moving[i].axis;
      const Eigen::Vector3d z = parent_basis.col(2);
      if (u.cross(z).norm() > 1e-12) return std::nullopt;
      pj.sign = u.dot(z) > 0 ? 1.0 : -1.0;
      // Same planar x as the parent's, carried in: the angle offset is then zero at build.
      basis.col(2) = pj.sign * moving[i].axis;
      basis.col(0) = R_tree[i].transpose() * parent_basis.col(0);
      basis.col(1) = basis.col(2).cross(basis.col(0));
    }
    const Eigen::Matrix3d M = parent_basis.transpose() * R_tree[i] * basis;
    pj.angle0 = std::atan2(M(1, 0), M(0, 0));
    const Eigen::Vector3d pp = parent_basis.transpose() * p_tree[i];
    pj.px = pp.x();
    pj.py = pp.y();
    const Eigen::Vector3d hh = basis.transpose() * bodies[i].h;
    pj.mass = bodies[i].m;
    pj.hx = hh.x();
    pj.hy = hh.y();
    pj.Izz = basis.col(2).dot(bodies[i].Ibar * basis.col(2));
    chain.joints.push_back(pj);
    chain.angle0.push_back(pj.angle0);
    chain.sign.push_back(pj.sign);
    parent_basis = basis;
  }
  return chain;
}

}  // namespace

Eigen::Matrix3d axis_rotation(const Eigen::Vector3d& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

Model::Model(std::vector<JointSpec> joints, std::string base_link)
    : specs_(std::move(joints)), base_link_(std::move(base_link)) {
  std::vector<JointSpec> moving;
  std::vector<Eigen::Matrix3d> R_tree;
  std::vector<Eigen::Vector3d> p_tree;
  std::vector<Accumulated> bodies;
  // Pose of the current frame in the last moving joint's frame (or the base).
  Eigen::Matrix3d R_acc = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_acc = Eigen::Vector3d::Zero();
  for (const JointSpec& j : specs_) {
    check_spec(j);
    const Eigen::Matrix3d R = R_acc * j.R;
    const Eigen::Vector3d p = R_acc * j.p + p_acc;
    if (j.type == JointType::Fixed) {
      if (!bodies.empty()) bodies.back().add(j.body, R, p);
      R_acc = R;
      p_acc = p;
      continue;
    }
    moving.push_back(j);
    R_tree.push_back(R);
    p_tree.push_back(p);
    bodies.emplace_back();
    bodies.back().add(j.body, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
    R_acc.setIdentity();
    p_acc.setZero();
  }
  for (size_t i = 0; i < moving.size(); ++i) {
    kernel_.push_back(compile(moving[i], R_tree[i], p_tree[i], bodies[i]));
    names_.push_back(moving[i].name);
  }
  planar_ = detect_planar(moving, R_tree, p_tree, bodies);
  soa_ = std::make_shared<const SoaChain>(*this);
}

}  // namespace exo::rnea
