// The constant part of inverse dynamics: a serial chain of joints and the bodies they carry
// (Pinocchio style: Model is built once, Data holds what one call computes).
//
// A chain is given as JointSpec rows from the root. Each joint's frame is placed in the
// previous joint's frame (or the base) by (R, p); revolute and prismatic joints move along a
// unit axis given in their own frame; fixed joints are merged at build time, their bodies
// welded to the last moving body (or to the base, where they carry no torque). nv() counts
// the moving joints, which are the coordinates q, v, a, tau in that order. Memory is O(n).
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "spatial.hpp"

namespace exo::rnea {

class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class JointType { Revolute, Prismatic, Fixed };

struct Inertia {
  double mass_kg = 0.0;
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();         // in the body (joint) frame
  Eigen::Matrix3d about_com_kg_m2 = Eigen::Matrix3d::Zero();  // rotational inertia at the COM
};

struct JointSpec {
  std::string name;
  JointType type = JointType::Revolute;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // frame orientation in the previous frame
  Eigen::Vector3d p = Eigen::Vector3d::Zero();      // frame origin in the previous frame, m
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit, in this joint's frame
  std::string link;                                 // name of the body it carries
  Inertia body;
};

// One moving joint as the kernels read it (fixed joints folded in).
struct KernelJoint {
  JointType type;
  V3<double> axis;
  // Revolute: R(q) = cos q * A + B + sin q * C equals R_tree * Rot(axis, q).
  M3<double> A, B, C;
  V3<double> p;       // origin in the parent frame (prismatic: at q = 0)
  V3<double> axis_p;  // axis in the parent frame (prismatic travel direction)
  double mass;
  V3<double> h;       // first moment of mass m * com, in the joint frame
  M3<double> Ibar;    // rotational inertia about the joint-frame origin
};

// When every axis is parallel the chain moves in a plane: the planar fast path.
struct PlanarJoint {
  double angle0;  // rotation about the common axis from the parent's planar frame at q = 0
  double sign;    // +1 if the joint axis points along the common axis, -1 if against it
  double px, py;  // origin in the parent's planar frame
  double mass, hx, hy;  // mass and first moment in the joint's planar frame
  double Izz;           // rotational inertia about the joint axis
};

struct SoaChain;  // serial_soa.hpp

struct PlanarChain {
  std::vector<PlanarJoint> joints;
  std::vector<double> angle0, sign;  // the same per joint, as arrays for SIMD
  Eigen::Matrix3d base_basis;  // columns: planar x, y and the common axis, in the base frame
};

class Model {
 public:
  // Throws ModelError for a non-unit or zero axis, a non-rotation R, negative mass, an
  // inertia that is not symmetric positive semi-definite or breaks the triangle inequality.
  explicit Model(std::vector<JointSpec> joints, std::string base_link = "base");

  int nv() const { return static_cast<int>(kernel_.size()); }
  const std::vector<JointSpec>& specs() const { return specs_; }
  const std::string& base_link() const { return base_link_; }
  const std::vector<KernelJoint>& kernel() const { return kernel_; }
  const std::optional<PlanarChain>& planar() const { return planar_; }
  bool is_planar() const { return planar_.has_value(); }
  const std::vector<std::string>& joint_names() const { return names_; }
  const SoaChain& soa() const { return *soa_; }

  Eigen::Vector3d gravity{0.0, -9.81, 0.0};  // m/s^2 in the base frame

 private:
  std::vector<JointSpec> specs_;
  std::string base_link_;
  std::vector<KernelJoint> kernel_;
  std::vector<std::string> names_;
  std::optional<PlanarChain> planar_;
  std::shared_ptr<const SoaChain> soa_;  // the kernel joints as arrays, for one-knot SIMD
};

// The chain's total rotation R(q) and origin p(q) of joint i in its parent, as Eigen types
// (used by the exporters and the tests' independent formulations).
Eigen::Matrix3d axis_rotation(const Eigen::Vector3d& axis, double angle);

}  // namespace exo::rnea
