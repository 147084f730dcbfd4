// Every algorithm gives the serial torques to 1e-10 relative.
#include <gtest/gtest.h>

#include "chains.hpp"
#include "params.hpp"
#include "rnea.hpp"
#include "soft_digit.hpp"

namespace exo::rnea {
namespace {

using testing::random_knots;
using testing::random_specs;
using testing::rel_err;

void expect_all_agree(const Model& model, int pt, unsigned seed) {
  std::mt19937 rng(seed);
  const auto k = random_knots(model.nv(), pt, rng);
  Eigen::MatrixXd ref(model.nv(), pt), tau;
  Data data(model);
  for (int c = 0; c < pt; ++c) ref.col(c) = rnea(model, data, k.Q.col(c), k.V.col(c), k.A.col(c));
  ASSERT_GT(ref.norm(), 0.0);
  std::vector<Algo> algos{Algo::Serial, Algo::Scan, Algo::Batch};
  if (model.is_planar()) algos.push_back(Algo::Planar);
  for (Algo algo : algos)
    for (int threads : {1, 2, 3}) {
      rnea_knots(model, algo, k.Q, k.V, k.A, tau, threads);
      EXPECT_LT(rel_err(tau, ref), 1e-10) << algo_name(algo) << " threads " << threads;
      for (int c = 0; c < pt; ++c)  // and knot by knot, so no knot hides in the norm
        ASSERT_LT(rel_err(tau.col(c), ref.col(c)), 1e-10) << algo_name(algo) << " knot " << c;
    }
}

TEST(RneaAlgorithms, AgreeOnRandom3dChains) {
  std::mt19937 rng(1);
  for (int n : {1, 2, 3, 7, 16, 33}) expect_all_agree(Model(random_specs(n, rng)), 21, 100 + n);
}

TEST(RneaAlgorithms, AgreeOnRandomPlanarChains) {
  std::mt19937 rng(2);
  for (int n : {1, 5, 17}) {
    testing::ChainOptions o;
    o.planar = true;
    o.prismatic = false;
    const Model model(random_specs(n, rng, o));
    ASSERT_TRUE(model.is_planar()) << n;
    expect_all_agree(model, 19, 200 + n);
  }
}

TEST(RneaAlgorithms, AgreeOnTheSoftDigit) {
  const Model model = soft_digit_model(SoftDigitParams::from(exo::Params::load_default()), {5, 4, 3});
  ASSERT_EQ(model.nv(), 12);
  ASSERT_TRUE(model.is_planar());
  expect_all_agree(model, 17, 3);
}

TEST(RneaAlgorithms, PlanarIsRefusedForA3dChain) {
  std::mt19937 rng(4);
  testing::ChainOptions o;
  o.prismatic = false;
  const Model model(random_specs(4, rng, o));
  ASSERT_FALSE(model.is_planar());
  Data data(model);
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(4);
  EXPECT_THROW(rnea_planar(model, data, z, z, z), ModelError);
  Eigen::MatrixXd tau;
  EXPECT_THROW(rnea_knots(model, Algo::Planar, Eigen::MatrixXd::Zero(4, 2), Eigen::MatrixXd::Zero(4, 2),
                          Eigen::MatrixXd::Zero(4, 2), tau),
               ModelError);
}

TEST(RneaAlgorithms, BadShapesAreRejected) {
  std::mt19937 rng(5);
  const Model model(random_specs(3, rng));
  Data data(model);
  EXPECT_THROW(rnea(model, data, Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)),
               ModelError);
  Eigen::MatrixXd tau;
  EXPECT_THROW(rnea_knots(model, Algo::Batch, Eigen::MatrixXd::Zero(3, 4), Eigen::MatrixXd::Zero(3, 5),
                          Eigen::MatrixXd::Zero(3, 4), tau),
               ModelError);
  EXPECT_THROW(rnea_knots(model, Algo::Serial, Eigen::MatrixXd::Zero(3, 4), Eigen::MatrixXd::Zero(3, 4),
                          Eigen::MatrixXd::Zero(3, 4), tau, 0),
               ModelError);
  EXPECT_THROW(algo_from_name("fast"), ModelError);
}

TEST(RneaAlgorithms, SinCosMatchesTheLibrary) {
  for (double x = -200.0; x < 200.0; x += 0.0137) {
    double s, c;
    sincos(x, s, c);
    ASSERT_NEAR(s, std::sin(x), 4e-16) << x;
    ASSERT_NEAR(c, std::cos(x), 4e-16) << x;
  }
  Lanes<8> x, s, c;
  for (int k = 0; k < 8; ++k) x[k] = -7.0 + 1.9 * k;
  sincos(x, s, c);
  for (int k = 0; k < 8; ++k) {
    EXPECT_NEAR(s[k], std::sin(x[k]), 4e-16);
    EXPECT_NEAR(c[k], std::cos(x[k]), 4e-16);
  }
}

}  // namespace
}  // namespace exo::rnea
