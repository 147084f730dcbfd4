// The plant on the twin's statics: with its dynamics off it is Eq. 10 exactly; with them on
// and gravity off it settles onto the same equilibrium.
#include <gtest/gtest.h>

#include "plant.hpp"
#include "twin_statics.hpp"

using namespace exo::plant;

namespace {

exo::Params params_with(std::initializer_list<const char*> overrides) {
  exo::Params p = exo::Params::load_default();
  for (const char* o : overrides) p.apply_override(o);
  return p;
}

ValveDrive drive(uint16_t mcp, uint16_t pip, uint16_t dip) {
  ValveDrive d;
  d.duty = {mcp, pip, dip, 0, 0, 0};
  return d;
}

}  // namespace

TEST(TwinPlant, DynamicsOffIsEquationTenAtEveryStep) {
  const exo::Params params = params_with({"plant.dynamics=0"});
  auto statics = std::make_shared<TwinStatics>(params);
  Plant plant(params, statics);
  plant.reset(plant.rest_pose());
  for (int i = 0; i < 40; ++i) {  // inflate for 80 ms (through the restrictors), then hold sealed
    plant.advance(0.005, i < 16 ? drive(5000, 5000, 5000) : drive(0, 0, 0));
    const Vec3 r = exo::model::balance_residual(statics->model(), plant.state().q, plant.gauge_pa(), Vec3::Zero());
    EXPECT_LT(r.norm(), 1e-9) << "step " << i;
  }
  EXPECT_GT(plant.gauge_pa().minCoeff(), 2e3);  // it did inflate and bend
  EXPECT_GT(plant.state().q.maxCoeff(), 0.02);
}

TEST(TwinPlant, DynamicsOnSettleOntoTheEquilibrium) {
  const exo::Params params = params_with({"plant.gravity_base_m_per_s2=0"});
  auto statics = std::make_shared<TwinStatics>(params);
  Plant plant(params, statics);
  plant.reset(plant.rest_pose());
  for (int i = 0; i < 10; ++i) plant.advance(0.005, drive(8000, 8000, 8000));
  for (int i = 0; i < 1000; ++i) plant.advance(0.005, drive(0, 0, 0));  // sealed, 5 s
  Vec3 q = plant.state().q;
  ASSERT_TRUE(statics->equilibrium(plant.gauge_pa(), Vec3::Zero(), q, &q));
  EXPECT_LT((plant.state().q - q).norm(), 1e-5);
  EXPECT_LT(plant.state().qd.norm(), 1e-4);
}
