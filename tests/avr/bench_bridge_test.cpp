// The TWI bridge on the bench's register-level models (host_sim/bench): the harness test
// program reads an MPU6050 model through avrh_bench, and the bench's faults reach the
// firmware as the status codes and timeouts a board would give.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "avrh_bench.h"
#include "avrh_machine.h"
#include "mpu6050_model.h"

namespace {

constexpr uint8_t kImuAddr = 0x68;
constexpr uint8_t kAccelXoutH = 0x3B;

class BenchBridge : public ::testing::Test {
 protected:
  bench_bus_t bus{};
  mpu6050_model_t imu{};
  avrh_bench_t bench{};
  avrh_machine_t m{};
  bool opened = false;

  void SetUp() override {
    bench_bus_init(&bus, 0x70);
    mpu6050_model_init(&imu);  // asleep: the output registers hold what the test writes
    for (int r = 0; r < 14; r++)
      imu.regs[kAccelXoutH + r] = static_cast<uint8_t>(3 * (kAccelXoutH + r) + 1);
    bench_device_t dev = mpu6050_model_device(&imu, kImuAddr, -1);
    ASSERT_TRUE(bench_bus_add(&bus, &dev));
  }
  void TearDown() override {
    if (opened)
      avrh_machine_close(&m);
  }
  std::string run_s(double seconds) {
    avrh_config_t cfg{};
    cfg.elf_path = HARNESS_FW_ELF;
    cfg.phase_map_path = HARNESS_FW_MAP;
    // The bridge reads the core's cycle counter, which exists once the machine is open:
    // point it at a placeholder first, then at the core.
    static const uint64_t zero = 0;
    cfg.bus = avrh_bench_bus(&bench, &bus, &zero, AVRH_F_CPU);
    char err[256] = "";
    opened = avrh_machine_open(&m, &cfg, err, sizeof err);
    EXPECT_TRUE(opened) << err;
    if (!opened)
      return "";
    bench.cycle = &m.avr->cycle;
    avrh_machine_run_until(&m, static_cast<uint64_t>(seconds * AVRH_F_CPU));
    std::vector<uint8_t> buf(AVRH_UART_QUEUE);
    uint32_t n = avrh_uart_take(&m.uart, buf.data(), static_cast<uint32_t>(buf.size()));
    return std::string(buf.begin(), buf.begin() + n);
  }
};

TEST_F(BenchBridge, FirmwareReadsTheModelRegisters) {
  std::string out = run_s(0.3);
  // no unexpected status; 0x50 is absent (SLA+W NACK 0x20); six bytes from ACCEL_XOUT_H
  EXPECT_NE(out.find("T0020b2b5b8bbbec1\n"), std::string::npos) << out;
  EXPECT_EQ(imu.pointer, kAccelXoutH + 6);  // the replayed reads left the pointer exact
  EXPECT_GT(bench.txn.transactions, 50u);
}

TEST_F(BenchBridge, DataNackFaultReachesTheFirmware) {
  imu.faults.data_nack = true;
  std::string out = run_s(0.3);
  EXPECT_NE(out.find("T3020"), std::string::npos) << out;  // register byte NACKed: 0x30
}

TEST_F(BenchBridge, AbsentDeviceIsAnAddressNack) {
  imu.faults.absent = true;
  std::string out = run_s(0.3);
  EXPECT_NE(out.find("T2020"), std::string::npos) << out;  // SLA+W NACK: 0x20
}

TEST_F(BenchBridge, HeldSdaTimesOutEveryTransfer) {
  imu.faults.held_low = true;
  std::string out = run_s(0.3);
  EXPECT_NE(out.find("Tffff"), std::string::npos) << out;  // the firmware's own timeout
  EXPECT_GT(m.twi.stats.stuck_reads, 1000u);
}

}  // namespace
