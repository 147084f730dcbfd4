// Serial RNEA against formulations that share nothing with it: closed-form Lagrangian
// dynamics of one and two links, the energy balance tau . qd = dE/dt on random 3-D chains,
// and static gravity torques from world-frame moments.
#include <gtest/gtest.h>

#include <cmath>

#include "chains.hpp"
#include "rnea.hpp"

namespace exo::rnea {
namespace {

using testing::WorldBody;
using testing::WorldJoint;

constexpr double g0 = 9.81;

JointSpec link_about_z(const std::string& name, const Eigen::Vector3d& p, double m, double c, double Izz) {
  JointSpec j;
  j.name = name;
  j.p = p;
  j.axis = Eigen::Vector3d::UnitZ();
  j.body.mass_kg = m;
  j.body.com_m = Eigen::Vector3d(c, 0, 0);
  j.body.about_com_kg_m2 = Eigen::Vector3d(0.5 * Izz, 0.5 * Izz, Izz).asDiagonal();
  return j;
}

TEST(RneaPhysics, OneLinkPendulumMatchesLagrange) {
  const double m = 0.7, c = 0.3, I = 0.02;
  const Model model({link_about_z("j", Eigen::Vector3d::Zero(), m, c, I)});
  Data data(model);
  for (double q : {-2.0, -0.3, 0.0, 0.9, 2.5})
    for (double qd : {-1.5, 0.0, 2.0})
      for (double qdd : {-3.0, 0.0, 1.1}) {
        const double tau = (I + m * c * c) * qdd + m * g0 * c * std::cos(q);
        const Eigen::VectorXd got = rnea(model, data, Eigen::VectorXd::Constant(1, q),
                                         Eigen::VectorXd::Constant(1, qd), Eigen::VectorXd::Constant(1, qdd));
        EXPECT_NEAR(got[0], tau, 1e-12 * (1 + std::fabs(tau)));
      }
}

TEST(RneaPhysics, TwoLinkArmMatchesLagrange) {
  const double m1 = 1.3, m2 = 0.8, L1 = 0.45, c1 = 0.2, c2 = 0.17, I1 = 0.03, I2 = 0.011;
  const Model model({link_about_z("j1", Eigen::Vector3d::Zero(), m1, c1, I1),
                     link_about_z("j2", Eigen::Vector3d(L1, 0, 0), m2, c2, I2)});
  Data data(model);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector2d q(u(rng), u(rng)), qd(u(rng), u(rng)), qdd(u(rng), u(rng));
    const double c = std::cos(q[1]), s = std::sin(q[1]);
    const double M11 = I1 + m1 * c1 * c1 + I2 + m2 * (L1 * L1 + c2 * c2 + 2 * L1 * c2 * c);
    const double M12 = I2 + m2 * (c2 * c2 + L1 * c2 * c), M22 = I2 + m2 * c2 * c2;
    const double h = m2 * L1 * c2 * s;
    const double G1 = (m1 * c1 + m2 * L1) * g0 * std::cos(q[0]) + m2 * c2 * g0 * std::cos(q[0] + q[1]);
    const double G2 = m2 * c2 * g0 * std::cos(q[0] + q[1]);
    const Eigen::Vector2d expected(M11 * qdd[0] + M12 * qdd[1] - h * (2 * qd[0] * qd[1] + qd[1] * qd[1]) + G1,
                                   M12 * qdd[0] + M22 * qdd[1] + h * qd[0] * qd[0] + G2);
    const Eigen::VectorXd got = rnea(model, data, q, qd, qdd);
    EXPECT_LT((got - expected).norm(), 1e-12 * (1 + expected.norm())) << trial;
  }
}

// Kinetic plus potential energy from the world-frame kinematics.
double energy(const std::vector<JointSpec>& specs, const Eigen::Vector3d& gravity,
              const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  std::vector<WorldBody> bodies;
  std::vector<WorldJoint> joints;
  std::vector<int> before;
  testing::world_kinematics(specs, q, qd, bodies, joints, before);
  double e = 0.0;
  for (const WorldBody& b : bodies) {
    const Eigen::Matrix3d I = b.R * b.body->about_com_kg_m2 * b.R.transpose();
    e += 0.5 * b.body->mass_kg * b.com_velocity.squaredNorm() + 0.5 * b.omega.dot(I * b.omega) -
         b.body->mass_kg * gravity.dot(b.com);
  }
  return e;
}

TEST(RneaPhysics, EnergyBalanceOnRandom3dChains) {
  std::mt19937 rng(11);
  for (int n : {1, 2, 4, 9}) {
    for (int trial = 0; trial < 4; ++trial) {
      Model model(testing::random_specs(n, rng));
      model.gravity = Eigen::Vector3d(1.2, -9.81, 0.7);
      const auto k = testing::random_knots(n, 1, rng);
      const Eigen::VectorXd q = k.Q.col(0), qd = k.V.col(0), qdd = k.A.col(0);
      // E along q(t) = q + qd t + qdd t^2/2, by the five-point derivative at t = 0.
      auto E = [&](double t) { return energy(model.specs(), model.gravity, q + qd * t + 0.5 * qdd * t * t, qd + qdd * t); };
      const double h = 1e-3;
      const double dEdt = (E(-2 * h) - 8 * E(-h) + 8 * E(h) - E(2 * h)) / (12 * h);
      Data data(model);
      const double power = rnea(model, data, q, qd, qdd).dot(qd);
      EXPECT_NEAR(power, dEdt, 1e-7 * (1 + std::fabs(dEdt))) << "n " << n << " trial " << trial;
    }
  }
}

TEST(RneaPhysics, StaticGravityTorquesAreWorldMoments) {
  std::mt19937 rng(13);
  for (int n : {1, 3, 8}) {
    Model model(testing::random_specs(n, rng));
    model.gravity = Eigen::Vector3d(0.4, -9.81, 2.0);
    const Eigen::VectorXd q = testing::random_knots(n, 1, rng).Q.col(0);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
    std::vector<WorldBody> bodies;
    std::vector<WorldJoint> joints;
    std::vector<int> before;
    testing::world_kinematics(model.specs(), q, zero, bodies, joints, before);
    Eigen::VectorXd expected = Eigen::VectorXd::Zero(n);
    for (size_t b = 0; b < bodies.size(); ++b) {
      const Eigen::Vector3d weight = bodies[b].body->mass_kg * model.gravity;
      for (int i = 0; i < before[b]; ++i) {  // every joint between the base and this body
        const WorldJoint& j = joints[i];
        expected[i] -= j.type == JointType::Revolute ? j.axis.dot((bodies[b].com - j.origin).cross(weight))
                                                     : j.axis.dot(weight);
      }
    }
    Data data(model);
    const Eigen::VectorXd got = rnea(model, data, q, zero, zero);
    EXPECT_LT((got - expected).norm(), 1e-12 * (1 + expected.norm())) << n;
  }
}

}  // namespace
}  // namespace exo::rnea
