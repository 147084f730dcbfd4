// The sensor bank's loop tick (core/sensors.h) on the bench rig: the MPRLS read cycle.
#include <algorithm>
#include <string>

#include "bench_fixture.hpp"

extern "C" {
#include "core/sensors.h"
#include "core/supervisor.h"
}

namespace {

constexpr uint64_t kTickUs = 5000;  // 200 Hz

class SensorBank : public BenchTest {
 protected:
  void SetUp() override {
    BenchTest::SetUp();
    ASSERT_EQ(sensors_begin(&s, 200), FAULT_NONE);
    wait_us(100000);  // the MPU6050 reset
    ASSERT_EQ(sensors_configure(&s), FAULT_NONE);
  }
  // One loop tick `us` after the last: the MPRLS it read (bit c).
  uint8_t tick(uint64_t us = kTickUs) {
    ++reading;  // readings that change (a constant one reads as frozen)
    for (auto& imu : rig().imu) imu.gyro_rad_s[2] = 1e-3 * (reading % 7);
    for (auto& p : rig().prs) p.pressure_pa = 2000.0 + 10.0 * (reading % 5);
    wait_us(us);
    EXPECT_EQ(sensors_poll(&s, 0), FAULT_NONE);
    return s.queue.prs_mask;
  }
  // The reads of n ticks, one digit (the mask) a tick.
  std::string ticks(int n) {
    std::string r;
    for (int k = 0; k < n; ++k) r += char('0' + tick());
    return r;
  }
  sensors_t s{};
  int reading = 0;
};

}  // namespace

TEST_F(SensorBank, PressureReadsKeepTheirSlotsAfterLateTicks) {
  // Staggered at boot: sensor 0 on one tick, 1 and 2 on the next (at most two reads a tick).
  const std::string cycle = ticks(12).substr(4);
  EXPECT_TRUE(cycle == "16161616" || cycle == "61616161") << cycle;
  // A late tick and the loop catching up: the next two ticks come 1 ms after the last (plus
  // the bus time), before the conversions triggered there are done, and their reads move on a
  // tick. They go back to their slots at the next trigger: one tick with all three at most,
  // then the same pattern again (they used to stay together: "70707070...").
  tick(2 * kTickUs);
  tick(kTickUs / 5);
  tick(kTickUs / 5);
  const std::string after = ticks(16);
  EXPECT_LE(std::count(after.begin(), after.end(), '7'), 1) << after;
  EXPECT_TRUE(after.substr(4) == "161616161616" || after.substr(4) == "616161616161") << after;
}
