// Random chains and knots for the RNEA tests, and an independent world-frame kinematics of a
// chain's specs (fixed joints included) used by the energy and static-gravity checks.
#pragma once

#include <Eigen/Dense>
#include <random>
#include <vector>

#include "model.hpp"

namespace exo::rnea::testing {

struct ChainOptions {
  bool prismatic = true;   // some joints prismatic
  bool fixed = true;       // some fixed joints between moving ones
  bool planar = false;     // every axis along +-z of a frame rotated only about z
};

inline Inertia random_inertia(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.2, 1.5), c(-0.2, 0.2);
  Inertia b;
  b.mass_kg = u(rng);
  b.com_m = Eigen::Vector3d(c(rng), c(rng), c(rng));
  const Eigen::Vector3d principal(u(rng), u(rng), u(rng));
  const Eigen::Vector3d moments(principal.y() + principal.z(), principal.x() + principal.z(),
                                principal.x() + principal.y());  // triangle inequality holds
  Eigen::Matrix3d R = Eigen::Quaterniond(rng() % 1000 + 1.0, c(rng), c(rng), c(rng)).normalized().toRotationMatrix();
  b.about_com_kg_m2 = 0.01 * R * moments.asDiagonal() * R.transpose();
  return b;
}

inline Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> g;
  return Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
}

inline std::vector<JointSpec> random_specs(int moving, std::mt19937& rng, ChainOptions o = {}) {
  std::uniform_real_distribution<double> off(-0.3, 0.3), ang(-3.1, 3.1);
  std::normal_distribution<double> g;
  std::vector<JointSpec> specs;
  int count = 0;
  while (count < moving) {
    JointSpec j;
    j.name = "j" + std::to_string(specs.size());
    j.link = "l" + std::to_string(specs.size());
    j.p = Eigen::Vector3d(off(rng), off(rng), off(rng));
    if (o.planar) {
      j.R = Eigen::AngleAxisd(ang(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
      if (rng() % 3 == 0) j.R = j.R * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
      j.axis = (rng() % 2 ? 1.0 : -1.0) * Eigen::Vector3d::UnitZ();
      if (j.R(2, 2) < 0) j.axis = -j.axis;  // keep the axis parallel to the parent's z
    } else {
      j.R = random_rotation(rng);
      j.axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    }
    j.body = random_inertia(rng);
    const unsigned pick = rng() % 6;
    if (o.fixed && pick == 0 && count > 0) {
      j.type = JointType::Fixed;
    } else {
      j.type = (o.prismatic && pick == 1) ? JointType::Prismatic : JointType::Revolute;
      ++count;
    }
    specs.push_back(j);
  }
  return specs;
}

struct KnotSet {
  Eigen::MatrixXd Q, V, A;
};
inline KnotSet random_knots(int n, int pt, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  KnotSet k{Eigen::MatrixXd(n, pt), Eigen::MatrixXd(n, pt), Eigen::MatrixXd(n, pt)};
  for (int c = 0; c < pt; ++c)
    for (int i = 0; i < n; ++i) {
      k.Q(i, c) = 3.0 * u(rng);
      k.V(i, c) = 2.0 * u(rng);
      k.A(i, c) = 2.0 * u(rng);
    }
  return k;
}

inline double rel_err(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(1e-300, b.norm());
}

// World-frame kinematics straight from the specs: every frame's pose, and for each body its
// COM, angular velocity and COM velocity from the joint Jacobian columns (O(n^2), tests only).
struct WorldBody {
  Eigen::Vector3d com, omega, com_velocity;
  Eigen::Matrix3d R;
  const Inertia* body;
};
struct WorldJoint {
  Eigen::Vector3d origin, axis;
  JointType type;
};

inline void world_kinematics(const std::vector<JointSpec>& specs, const Eigen::VectorXd& q,
                             const Eigen::VectorXd& qd, std::vector<WorldBody>& bodies,
                             std::vector<WorldJoint>& joints, std::vector<int>& moving_before) {
  bodies.clear();
  joints.clear();
  moving_before.clear();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  int i = 0;
  for (const JointSpec& s : specs) {
    p = p + R * s.p;
    R = R * s.R;
    if (s.type != JointType::Fixed) {
      joints.push_back({p, R * s.axis, s.type});
      if (s.type == JointType::Revolute)
        R = R * Eigen::AngleAxisd(q[i], s.axis).toRotationMatrix();
      else
        p = p + R * s.axis * q[i];
      ++i;
    }
    WorldBody b;
    b.R = R;
    b.com = p + R * s.body.com_m;
    b.body = &s.body;
    b.omega.setZero();
    b.com_velocity.setZero();
    for (int k = 0; k < i; ++k) {
      const WorldJoint& j = joints[k];
      if (j.type == JointType::Revolute) {
        b.omega += j.axis * qd[k];
        b.com_velocity += j.axis.cross(b.com - j.origin) * qd[k];
      } else {
        b.com_velocity += j.axis * qd[k];
      }
    }
    bodies.push_back(b);
    moving_before.push_back(i);
  }
}

}  // namespace exo::rnea::testing
