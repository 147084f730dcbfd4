// Every injected fault ends in FAULT with its own reason code and the valves safe; the fault
// holds until an explicit clear, and a clear with the cause still present faults again.
#include <functional>
#include <set>
#include <string>

#include "app_fixture.hpp"

namespace {

struct FaultCase {
  const char* name;
  uint8_t code;
  bool at_boot;                                   // injected before power-up, else in RUN
  bool run_only;                                  // supervised in RUN only (joint ranges)
  std::function<void(bench_backend_t&, StaticWorld&, bool)> inject;  // (bb, world, on)
};

void imu_fault(bench_backend_t& bb, int i, bool bench_faults_t::*f, bool on) {
  bb.rig.imu[i].faults.*f = on;
}
void prs_fault(bench_backend_t& bb, int c, bool bench_faults_t::*f, bool on) {
  bb.rig.prs[c].faults.*f = on;
}

const FaultCase kCases[] = {
    {"ImuAbsentAtBoot", 0x12, true, false, [](auto& bb, auto&, bool on) { imu_fault(bb, 2, &bench_faults_t::absent, on); }},
    {"ImuAbsentInRun", 0x11, false, false, [](auto& bb, auto&, bool on) { imu_fault(bb, 1, &bench_faults_t::absent, on); }},
    {"ImuDataNack", 0x23, false, false, [](auto& bb, auto&, bool on) { imu_fault(bb, 3, &bench_faults_t::data_nack, on); }},
    {"ImuBusHeldLow", 0x40, false, false, [](auto& bb, auto&, bool on) { imu_fault(bb, 0, &bench_faults_t::held_low, on); }},
    {"ImuWhoAmIMismatch", 0x51, true, false, [](auto& bb, auto&, bool on) { bb.rig.imu[1].who_am_i = on ? 0x98 : 0x68; }},
    {"ImuFrozen", 0x62, false, false, [](auto& bb, auto&, bool on) { imu_fault(bb, 2, &bench_faults_t::frozen, on); }},
    {"PrsAbsent", 0x14, false, false, [](auto& bb, auto&, bool on) { prs_fault(bb, 0, &bench_faults_t::absent, on); }},
    {"PrsDataNack", 0x25, false, false, [](auto& bb, auto&, bool on) { prs_fault(bb, 1, &bench_faults_t::data_nack, on); }},
    {"PrsBusHeldLow", 0x46, false, false, [](auto& bb, auto&, bool on) { prs_fault(bb, 2, &bench_faults_t::held_low, on); }},
    {"PrsFrozen", 0x64, false, false, [](auto& bb, auto&, bool on) { prs_fault(bb, 0, &bench_faults_t::frozen, on); }},
    {"PrsIntegrity", 0x75, false, false, [](auto& bb, auto&, bool on) { bb.rig.prs[1].integrity_fail = on; }},
    {"PrsSaturation", 0x86, false, false, [](auto& bb, auto&, bool on) { bb.rig.prs[2].saturation = on; }},
    {"PrsStuckBusy", 0xA4, false, false, [](auto& bb, auto&, bool on) { bb.rig.prs[0].conversion_us = on ? 1000000u : 5000u; }},
    {"MuxAbsent", 0x17, false, false, [](auto& bb, auto&, bool on) { bb.rig.bus.mux_faults.absent = on; }},
    {"MuxDataNackAtBoot", 0x27, true, false, [](auto& bb, auto&, bool on) { bb.rig.bus.mux_faults.data_nack = on; }},
    {"OverPressurePip", 0xB1, false, false, [](auto&, auto& w, bool on) { w.pressure_pa[1] = on ? 101000.0 : 2000.0; }},
    {"JointRangeDip", 0xC2, false, true, [](auto&, auto& w, bool on) {  // DIP to 80 deg (max 70 + 5)
       if (on) w.move({0.05, 0.05, 0.05, 0.05 + 1.4}, 0.4);
       else w.move({0.05, 0.05, 0.05, 0.05}, 0.4);
     }},
    {"PersistentOverrun", 0xE1, false, false, [](auto& bb, auto&, bool on) { bb.extra_ticks = on ? 1 : 0; }},
};

class Faults : public AppTest, public ::testing::WithParamInterface<FaultCase> {
 protected:
  // Keeps injecting (for faults that act per tick) while running.
  bool run_until_fault(const FaultCase& c, int max_ticks) {
    for (int i = 0; i < max_ticks; ++i) {
      if (status().state == APP_FAULT) return true;
      if (std::string(c.name) == "PersistentOverrun") c.inject(bb, world, true);
      tick();
      if (HasFatalFailure()) return false;
    }
    return status().state == APP_FAULT;
  }
};

}  // namespace

TEST_P(Faults, EndsInFaultWithItsCodeAndTheValvesSafe) {
  const FaultCase& c = GetParam();
  if (c.at_boot) {
    hal_sim_attach(nullptr);
    bench_backend_init(&bb, &StaticWorld::step, &world);
    c.inject(bb, world, true);
    world.apply(&bb.rig, 0);
    hal_sim_attach(&bb.backend);
    app_init();
  } else {
    boot_to_idle();
    ASSERT_TRUE(app_command(APP_CMD_RUN));
    run(20);
    ASSERT_EQ(status().state, APP_RUN);
    c.inject(bb, world, true);
  }
  ASSERT_TRUE(run_until_fault(c, 400)) << "state " << int(status().state);
  EXPECT_EQ(status().fault, c.code) << std::hex << int(status().fault);
  run(50);  // stays in FAULT, valves safe (tick() checks every step)
  EXPECT_EQ(status().state, APP_FAULT);
  EXPECT_FALSE(app_command(APP_CMD_RUN));

  if (c.run_only) {  // after a clear the state is IDLE (vented) and RUN is refused
    ASSERT_TRUE(app_command(APP_CMD_CLEAR));
    boot_to_idle();
    EXPECT_FALSE(app_command(APP_CMD_RUN));
  } else if (std::string(c.name) != "PersistentOverrun") {  // an overrun ends when it stops
    ASSERT_TRUE(app_command(APP_CMD_CLEAR));  // cause still present: faults again
    ASSERT_TRUE(run_until_fault(c, 600));
    EXPECT_EQ(status().fault, c.code);
  }
  c.inject(bb, world, false);
  run(100);
  if (status().state == APP_FAULT) ASSERT_TRUE(app_command(APP_CMD_CLEAR));
  boot_to_idle();
  EXPECT_EQ(status().fault, FAULT_NONE);
  EXPECT_TRUE(app_command(APP_CMD_RUN));  // the cause is gone
}

INSTANTIATE_TEST_SUITE_P(Injected, Faults, ::testing::ValuesIn(kCases),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(FaultCodes, AreDistinct) {
  std::set<uint8_t> codes;
  for (const FaultCase& c : kCases) EXPECT_TRUE(codes.insert(c.code).second) << c.name;
}

TEST_F(AppTest, HeldBusIsRecoveredBeforeFaulting) {
  boot_to_idle();
  uint32_t before = bb.rig.bus.recoveries;
  bb.rig.imu[2].faults.held_low = true;
  ASSERT_TRUE(run_until(APP_FAULT, 10));
  EXPECT_EQ(status().fault, 0x42);
  EXPECT_GT(bb.rig.bus.recoveries, before);
  EXPECT_LT(status().loop_us, 5000u);  // the stalled step still fits its tick
  EXPECT_EQ(status().overruns, 0u);
}

TEST_F(AppTest, WatchdogResetAtBootIsAFault) {
  hal_sim_attach(nullptr);
  boot(HAL_RESET_WATCHDOG);
  ASSERT_TRUE(run_until(APP_FAULT, 5));
  EXPECT_EQ(status().fault, FAULT_WATCHDOG_RESET);
  ASSERT_TRUE(app_command(APP_CMD_CLEAR));  // the reset is history once acknowledged
  boot_to_idle();
}

TEST_F(AppTest, NeverStillAtBootIsAFault) {
  world.gyro_wobble = 0.5;
  ASSERT_TRUE(run_until(APP_FAULT, 3000));
  EXPECT_EQ(status().fault, FAULT_NOT_STILL);
}

TEST_F(AppTest, OverPressureFaultsInIdleToo) {
  boot_to_idle();
  world.pressure_pa[0] = 100500.0;  // p_max 100 kPa
  ASSERT_TRUE(run_until(APP_FAULT, 10));
  EXPECT_EQ(status().fault, FAULT_OVERPRESSURE(0));
}

TEST_F(AppTest, NoSettingRaisesThePressureCeiling) {
  boot_to_idle();
  app_settings()->p_max_pa = 400000.0f;  // written around the validation
  world.pressure_pa[2] = 151000.0;
  ASSERT_TRUE(run_until(APP_FAULT, 10));
  EXPECT_EQ(status().fault, FAULT_OVERPRESSURE(2));
}
