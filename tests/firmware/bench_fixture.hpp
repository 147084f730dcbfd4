// A bench rig behind hal/sim for the firmware tests: attach, hal_init, then drive the firmware
// and the world in lock-step.
#pragma once

#include <gtest/gtest.h>

extern "C" {
#include "bench_backend.h"
#include "hal/hal.h"
#include "hal/sim/sim_backend.h"
}

class BenchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    bench_backend_init(&bb, nullptr, nullptr);
    hal_sim_set_reset_cause(HAL_RESET_POWER_ON);
    hal_sim_attach(&bb.backend);
    hal_init();
  }
  void TearDown() override { hal_sim_attach(nullptr); }
  bench_rig_t& rig() { return bb.rig; }
  // Moves virtual time to `us` from now (the world's devices advance with it).
  void wait_us(uint64_t us) {
    bb.now_us += us;
    bench_rig_advance(&bb.rig, bb.now_us);
  }
  bench_backend_t bb;
};
