// The simavr harness on a program of our own: TWI bridge (with the simavr 1.6 workarounds),
// valve PWM capture, USART0 both ways, PC-range phases, idle, and the painted stack.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "avrh_machine.h"

namespace {

constexpr uint8_t kSensorAddr = 0x68;

// One register-file target at 0x68, reg[i] = 3 i + 1, auto-incrementing pointer; logs events.
struct FakeBus {
  uint8_t reg_ptr = 0;
  bool selected = false, expect_ptr = false;
  bool others_hold_sda = false;  // any other address: SDA held low
  std::string log;
  int transactions = 0;

  static avrh_i2c_answer_t start(void *ctx, uint8_t addr7, bool read) {
    auto *b = static_cast<FakeBus *>(ctx);
    b->selected = addr7 == kSensorAddr;
    b->expect_ptr = !read;
    if (b->log.size() < 200)
      b->log += std::string(read ? "R" : "W") + (b->selected ? "+" : "-");
    if (!b->selected && b->others_hold_sda)
      return AVRH_I2C_STUCK;
    return b->selected ? AVRH_I2C_ACK : AVRH_I2C_NACK;
  }
  static bool write(void *ctx, uint8_t byte) {
    auto *b = static_cast<FakeBus *>(ctx);
    if (b->expect_ptr)
      b->reg_ptr = byte;
    b->expect_ptr = false;
    return true;
  }
  static uint8_t read(void *ctx, bool) {
    auto *b = static_cast<FakeBus *>(ctx);
    return static_cast<uint8_t>(3 * b->reg_ptr++ + 1);
  }
  static void stop(void *ctx) {
    auto *b = static_cast<FakeBus *>(ctx);
    b->transactions++;
    if (b->log.size() < 200)
      b->log += "P";
  }
  avrh_i2c_bus_t bus() { return {this, start, write, read, stop}; }
};

class Harness : public ::testing::Test {
 protected:
  FakeBus fake;
  avrh_machine_t m{};
  bool opened = false;

  void SetUp() override { open(false); }
  void open(bool stock_twi, bool others_hold_sda = false) {
    if (opened)
      avrh_machine_close(&m);
    opened = false;
    fake = FakeBus{};
    fake.others_hold_sda = others_hold_sda;
    avrh_config_t cfg{};
    cfg.stock_twi = stock_twi;
    cfg.elf_path = HARNESS_FW_ELF;
    cfg.phase_map_path = HARNESS_FW_MAP;
    cfg.bus = fake.bus();
    char err[256] = "";
    opened = avrh_machine_open(&m, &cfg, err, sizeof err);
    ASSERT_TRUE(opened) << err;
  }
  void TearDown() override {
    if (opened)
      avrh_machine_close(&m);
  }
  void run_s(double seconds) {
    uint64_t until = avrh_machine_cycle(&m) + static_cast<uint64_t>(seconds * AVRH_F_CPU);
    ASSERT_TRUE(avrh_machine_run_until(&m, until)) << "core stopped, state "
                                                    << avrh_machine_state(&m);
  }
  std::string take_uart() {
    std::vector<uint8_t> buf(AVRH_UART_QUEUE);
    uint32_t n = avrh_uart_take(&m.uart, buf.data(), static_cast<uint32_t>(buf.size()));
    return std::string(buf.begin(), buf.begin() + n);
  }
};

TEST_F(Harness, TwiTransactionsSeeCorrectStatusAndData) {
  run_s(0.3);
  // Probe of the absent 0x50, then register reads of 0x68 (write pointer, read 6 bytes).
  EXPECT_EQ(fake.log.substr(0, 7), "W-PW+R+");
  EXPECT_GT(fake.transactions, 50);
  std::string out = take_uart();
  // 'T' error absent_status bytes...: no unexpected status, SLA+W NACK reads 0x20, and the
  // bytes of registers 0x3B.. (3 * 0x3B + 1 = 0xb2, +3 each).
  EXPECT_NE(out.find("T0020b2b5b8bbbec1\n"), std::string::npos) << out;
  EXPECT_GT(m.twi.stats.twsr_fixups, 50u);
  EXPECT_GT(m.twi.stats.twint_clears, 300u);
}

TEST_F(Harness, InterruptDrivenMasterWorksToo) {
  run_s(1.2);  // the program switches to its TWI_vect state machine at tick 200
  std::string out = take_uart();
  EXPECT_NE(out.find("I00b2b5b8bbbec1\n"), std::string::npos) << out;
}

// The interrupt-driven read (START, SLA+W, register, repeated START, SLA+R, six bytes: 83 bit
// times) is woken at the 400 kHz TWBR rate, 207 us as on the board: 52 Timer1 counts of 4 us,
// plus the vector's own time to the next action in each of its 12 states (about 8 counts).
// simavr 1.6 alone clocks every bit at 1 us and completes START and SLA+W at once (28 counts).
TEST_F(Harness, InterruptDrivenMasterIsWokenAtTheTwbrBitRate) {
  run_s(1.2);
  std::string out = take_uart();
  size_t d = out.rfind("\nD");
  ASSERT_NE(d, std::string::npos) << out;
  unsigned counts = std::stoul(out.substr(d + 2, 4), nullptr, 16);
  EXPECT_GE(counts, 48u) << out;
  EXPECT_LE(counts, 72u) << out;
  EXPECT_GT(m.twi.stats.retimed, 0u);
}

TEST_F(Harness, StockSimavrTwiBreaksAPolledMaster) {
  open(true);  // the two simavr 1.6 bugs, unpatched
  run_s(0.3);
  std::string out = take_uart();
  // The program reports the first wrong status: after START it polls TWINT, which was never
  // cleared, so it reads the stale 0xF8 or the next code early instead of 0x08 / 0x18.
  ASSERT_NE(out.find('T'), std::string::npos) << out;
  EXPECT_NE(out.substr(out.find('T'), 3), "T00") << out;
  EXPECT_EQ(m.twi.stats.twsr_fixups, 0u);
}

TEST_F(Harness, StuckBusEndsInTheFirmwareTimeout) {
  open(false, true);  // the probe of 0x50 meets SDA held low
  run_s(0.3);
  std::string out = take_uart();
  // twi_wait() gave up (0xff) on the probe; the later reads of 0x68 still work.
  EXPECT_NE(out.find("T00ffb2b5b8bbbec1\n"), std::string::npos) << out;
  EXPECT_GT(m.twi.stats.stuck_reads, 1000u);
}

TEST_F(Harness, PwmPinsGiveValveDuties) {
  run_s(0.2);
  uint64_t now = avrh_machine_cycle(&m);
  EXPECT_NEAR(avrh_pwm_duty(&m.pwm, 0, now), 2500, 2);
  EXPECT_NEAR(avrh_pwm_duty(&m.pwm, 1, now), 7500, 2);
  EXPECT_EQ(avrh_pwm_duty(&m.pwm, 2, now), AVRH_PWM_FULL);  // held high by PORTE
  EXPECT_NEAR(avrh_pwm_duty(&m.pwm, 3, now), 5000, 2);
  EXPECT_EQ(avrh_pwm_duty(&m.pwm, 4, now), 0u);             // never driven
  EXPECT_NEAR(avrh_pwm_freq_hz(&m.pwm, 0, now, AVRH_F_CPU), 50.0, 0.01);
  run_s(0.45);  // the program moves OC3A to 50 % after 100 ticks
  EXPECT_NEAR(avrh_pwm_duty(&m.pwm, 0, avrh_machine_cycle(&m)), 5000, 2);
}

TEST_F(Harness, UartCarriesBytesBothWays) {
  run_s(0.01);
  take_uart();
  const uint8_t msg[] = {'a', 'b', 'c'};
  ASSERT_EQ(avrh_uart_send(&m.uart, msg, 1), 1u);
  run_s(0.01);
  ASSERT_EQ(avrh_uart_send(&m.uart, msg + 1, 1), 1u);
  run_s(0.01);
  EXPECT_EQ(take_uart().substr(0, 2), "bc");
}

TEST_F(Harness, CyclesSplitByPhaseAndIdle) {
  run_s(0.1);
  avrh_profile_clear_totals(&m.prof);
  run_s(0.5);
  const avrh_profile_totals_t &t = m.prof.totals;
  EXPECT_NEAR(static_cast<double>(t.steps), 100.0, 1.0);  // 200 Hz tick
  const auto &c = t.sum.cycles;
  // sinf + cosf + atan2f: thousands of cycles per step, all for the control phase even
  // though they run in libm.
  EXPECT_GT(c[AVRH_PHASE_CONTROL] / t.steps, 4500u);
  EXPECT_LT(c[AVRH_PHASE_CONTROL] / t.steps, 12000u);
  // One probe (START + SLA) and one register read (2 STARTs, 9 bytes) per step at the 400 kHz
  // that TWBR = 12 selects: 3 START bits + 10 x 9 bits of 40 cycles = 3720 cycles on the wire.
  EXPECT_GT(c[AVRH_PHASE_SENSOR] / t.steps, 3720u);
  EXPECT_LT(c[AVRH_PHASE_SENSOR] / t.steps, 5000u);
  EXPECT_GT(c[AVRH_PHASE_VALVES], 0u);
  EXPECT_GT(c[AVRH_PHASE_SERIAL], 0u);
  uint64_t total = t.sum.idle + avrh_phase_busy(&t.sum);
  EXPECT_NEAR(static_cast<double>(total) / t.steps, AVRH_F_CPU / 200.0, 50.0);
  EXPECT_GT(static_cast<double>(t.sum.idle) / total, 0.5);
  EXPECT_GE(t.worst_busy, avrh_phase_busy(&t.sum) / t.steps);
  EXPECT_EQ(m.prof.frame_overflows, 0u);
}

// An interrupt enters through its vector's JMP: those cycles are the handler's, not those of
// the function it interrupted (they counted for the control law while bytes arrived).
TEST_F(Harness, VectorJumpsCountForTheirHandlersPhase) {
  const uint32_t usart0_rx = 25 * AVRH_VECTOR_BYTES, timer1_compa = 17 * AVRH_VECTOR_BYTES,
                 int0 = 1 * AVRH_VECTOR_BYTES;  // no handler: __bad_interrupt, unmapped
  EXPECT_EQ(avrh_profile_phase_at(&m.prof, usart0_rx), AVRH_PHASE_SERIAL);  // __vector_25
  EXPECT_EQ(avrh_profile_phase_at(&m.prof, usart0_rx + 2), AVRH_PHASE_SERIAL);
  EXPECT_EQ(avrh_profile_phase_at(&m.prof, timer1_compa), AVRH_PHASE_OTHER);  // __vector_17
  EXPECT_EQ(avrh_profile_phase_at(&m.prof, int0), -1);
}

// `caller` in the phase map: a helper two phases share (the fusion calls control's sin/cos
// kernel) counts for whoever calls it instead of all for its own prefix's phase.
TEST_F(Harness, CallerLineLeavesAHelperToItsCallersPhase) {
  const avrh_func_t *deep = avrh_elf_find(&m.elf, "control_deep_frame"),
                    *compute = avrh_elf_find(&m.elf, "control_compute");
  ASSERT_TRUE(deep && compute);
  EXPECT_EQ(avrh_profile_phase_at(&m.prof, deep->addr), AVRH_PHASE_CONTROL);
  const std::string map = ::testing::TempDir() + "caller_phases.map";
  FILE *f = fopen(map.c_str(), "w");
  ASSERT_TRUE(f);
  fputs("caller control_deep_frame\ncontrol control_\nother __vector_\n", f);
  fclose(f);
  avrh_machine_close(&m);
  opened = false;
  avrh_config_t cfg{};
  cfg.elf_path = HARNESS_FW_ELF;
  cfg.phase_map_path = map.c_str();
  cfg.bus = fake.bus();
  char err[256] = "";
  opened = avrh_machine_open(&m, &cfg, err, sizeof err);
  ASSERT_TRUE(opened) << err;
  deep = avrh_elf_find(&m.elf, "control_deep_frame");
  compute = avrh_elf_find(&m.elf, "control_compute");
  EXPECT_EQ(avrh_profile_phase_at(&m.prof, deep->addr), -1);
  EXPECT_EQ(avrh_profile_phase_at(&m.prof, compute->addr), AVRH_PHASE_CONTROL);
}

TEST_F(Harness, PaintedStackSeesTheDeepFrame) {
  run_s(0.02);  // before tick 10
  uint32_t shallow = avrh_machine_peak_stack(&m);
  run_s(0.1);
  uint32_t deep = avrh_machine_peak_stack(&m);
  EXPECT_LT(shallow, 200u);
  EXPECT_GE(deep, 300u);
  EXPECT_LT(deep, 400u);
  EXPECT_EQ(deep, static_cast<uint32_t>(m.avr->ramend - m.prof.min_sp));
}

TEST(HarnessErrors, MissingElfIsAClearError) {
  avrh_config_t cfg{};
  cfg.elf_path = "/nonexistent/exo.elf";
  cfg.phase_map_path = HARNESS_FW_MAP;
  avrh_machine_t m{};
  char err[256] = "";
  EXPECT_FALSE(avrh_machine_open(&m, &cfg, err, sizeof err));
  EXPECT_NE(std::string(err).find("/nonexistent/exo.elf"), std::string::npos);
}

}  // namespace
