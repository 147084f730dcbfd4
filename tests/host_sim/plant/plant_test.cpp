#include "plant.hpp"

#include <gtest/gtest.h>

#include "linear_statics.hpp"

using namespace exo::plant;
using exo::plant::testing::LinearStatics;

namespace {

FingerBody body() { return FingerBody::from_params(exo::Params::load_default()); }

double kinetic_energy(const FingerBody& b, const Vec3& q, const Vec3& qd) {
  const double h = 1e-7;
  double t = 0.0;
  const Vec3 w(qd[0], qd[0] + qd[1], qd.sum());
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector2d v = (com_position(b, q + h * qd, i) - com_position(b, q - h * qd, i)) / (2 * h);
    t += 0.5 * b.mass_kg[i] * v.squaredNorm() + 0.5 * b.inertia_kg_m2[i] * w[i] * w[i];
  }
  return t;
}

exo::Params params_with(std::initializer_list<const char*> overrides) {
  exo::Params p = exo::Params::load_default();
  for (const char* o : overrides) p.apply_override(o);
  return p;
}

ValveDrive inflating(uint16_t duty) {
  ValveDrive d;
  d.duty = {duty, duty, duty, 0, 0, 0};
  return d;
}

}  // namespace

TEST(FingerDynamics, MassMatrixIsTheKineticEnergy) {
  const FingerBody b = body();
  const Vec3 q(0.3, 0.8, 0.2), qd(1.0, -0.5, 2.0);
  const Mat3 m = mass_matrix(b, q);
  EXPECT_NEAR(0.5 * qd.dot(m * qd), kinetic_energy(b, q, qd), 1e-9 * kinetic_energy(b, q, qd) + 1e-12);
  EXPECT_LT((m - m.transpose()).norm(), 1e-15);
  EXPECT_GT(m.llt().info() == Eigen::Success, 0);
}

TEST(FingerDynamics, VelocityTorqueMatchesChristoffelSymbols) {
  const FingerBody b = body();
  const Vec3 q(0.4, 0.6, 0.3), qd(1.5, -0.7, 0.9);
  const double h = 1e-6;
  Mat3 dm[3];
  for (int k = 0; k < 3; ++k) {
    Vec3 e = Vec3::Zero();
    e[k] = h;
    dm[k] = (mass_matrix(b, q + e) - mass_matrix(b, q - e)) / (2 * h);
  }
  Vec3 c = Vec3::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[i] += (dm[k](i, j) - 0.5 * dm[i](j, k)) * qd[j] * qd[k];
  EXPECT_LT((velocity_torque(b, q, qd) - c).norm(), 1e-8);
}

TEST(FingerDynamics, GravityTorqueIsMinusThePotentialGradient) {
  const FingerBody b = body();
  const Vec3 q(0.2, 0.9, 0.4);
  auto potential = [&](const Vec3& qq) {
    double v = 0.0;
    for (int i = 0; i < 3; ++i) v -= b.mass_kg[i] * b.gravity_m_per_s2.dot(com_position(b, qq, i));
    return v;
  };
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Vec3 e = Vec3::Zero();
    e[k] = h;
    EXPECT_NEAR(gravity_torque(b, q)[k], -(potential(q + e) - potential(q - e)) / (2 * h), 1e-9);
  }
}

TEST(Plant, SettlesAtTheQuasiStaticEquilibriumWithoutGravity) {
  auto statics = std::make_shared<LinearStatics>();
  Plant plant(params_with({"plant.gravity_base_m_per_s2=0"}), statics);
  ValveDrive hold = inflating(10000);
  for (int i = 0; i < 15; ++i) plant.advance(0.01, hold);  // inflate ~150 ms
  hold = inflating(0);                                     // then seal the chambers
  for (int i = 0; i < 800; ++i) plant.advance(0.01, hold);  // 8 s to ring down
  Vec3 q_eq;
  statics->equilibrium(plant.gauge_pa(), Vec3::Zero(), plant.state().q, &q_eq);
  EXPECT_GT(plant.gauge_pa().minCoeff(), 10e3);
  EXPECT_LT((plant.state().q - q_eq).norm(), 1e-6);
  EXPECT_LT(plant.state().qd.norm(), 1e-4);
}

TEST(Plant, DynamicsOffSitsExactlyOnTheEquilibriumEveryStep) {
  auto statics = std::make_shared<LinearStatics>();
  Plant plant(params_with({"plant.dynamics=0"}), statics);
  for (int i = 0; i < 20; ++i) {
    plant.advance(0.01, inflating(3000));
    Vec3 q_eq;
    statics->equilibrium(plant.gauge_pa(), Vec3::Zero(), plant.state().q, &q_eq);
    EXPECT_LT((plant.state().q - q_eq).norm(), 1e-12);
  }
}

TEST(Plant, StableAtTheTickStepWithoutDamping) {
  // implicit springs: no blow-up even with a coarse step and zero damping
  auto statics = std::make_shared<LinearStatics>();
  Plant plant(params_with({"plant.joint_damping_nm_s_per_rad=0", "plant.step_s=0.005"}), statics);
  plant.reset(Vec3(0.5, 0.5, 0.5));
  for (int i = 0; i < 1000; ++i) plant.advance(0.01, inflating(0));
  EXPECT_LT(plant.state().q.norm(), 2.0);
  EXPECT_TRUE(plant.state().q.allFinite());
}

TEST(Plant, GravityBendsTheRestPose) {
  auto statics = std::make_shared<LinearStatics>();
  // gravity with a component towards flexion (palm down) flexes the finger at rest
  Plant plant(params_with({"plant.gravity_base_m_per_s2=9.81"}), statics);
  const Vec3 q0 = plant.rest_pose();
  EXPECT_GT(q0[0], 0.05);
  plant.reset(q0);
  for (int i = 0; i < 100; ++i) plant.advance(0.01, inflating(0));
  EXPECT_LT((plant.state().q - q0).norm(), 1e-6);
}

TEST(Plant, RejectsABadStep) {
  EXPECT_THROW(Plant(params_with({"plant.step_s=0"}), std::make_shared<LinearStatics>()), PlantError);
}
