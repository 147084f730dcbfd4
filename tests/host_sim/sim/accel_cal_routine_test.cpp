// The operator's accelerometer calibration (host_sim/sim/accel_cal_routine.hpp) against a
// scripted firmware: the order of its console lines and the tick its $cal goes out on, which
// must not depend on how many ticks the firmware takes to answer (the AVR image answers later
// than the native build, and the fusion restarts with the gyro calibration: docs/hil.md).
#include "accel_cal_routine.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "pc_link.hpp"

namespace {

using exo::sim::AccelCalRoutine;
using exo::sim::PcLink;

constexpr double kTickS = 0.005;
constexpr int kBoot = 0, kIdle = 1, kRun = 2;
constexpr int kCalibrationTicks = 20;  // the scripted firmware's gyro window

struct Outcome {
  std::vector<std::string> lines;  // in the order they went out
  std::map<std::string, size_t> tick_of;  // the tick each line went out on (the last one)
  bool done = false;
};

// Runs the routine against a firmware that answers every console line `reply_ticks` ticks after
// it went out, reports FLOW every tick (so REF_RESET is seen at once) and, after $cal, is in BOOT
// for kCalibrationTicks ticks. The routine starts at `start_tick`.
Outcome run_routine(size_t reply_ticks, size_t start_tick, int cal_shift_ticks = 0) {
  std::vector<reference_knot_t> sweep(200, reference_knot_t{});
  AccelCalRoutine routine(sweep, kTickS, cal_shift_ticks);
  PcLink link;
  Outcome out;
  std::map<size_t, int> replies_due;  // tick -> number of "ok" lines
  std::string partial;
  int state = kIdle;
  size_t boot_until = 0;
  for (size_t tick = start_tick; tick < start_tick + 6000 && !out.done; ++tick) {
    if (state == kBoot && tick >= boot_until) state = kIdle;
    out.done = routine.step(link, double(tick) * kTickS, state) == AccelCalRoutine::Status::Done;
    for (uint8_t b : link.transmit(4096)) {
      if (frame_byte(b)) continue;  // REF_RESET and knots
      if (b != '\n') {
        partial.push_back(char(b));
        continue;
      }
      out.lines.push_back(partial);
      out.tick_of[partial] = tick;
      if (partial == "$run") state = kRun;
      if (partial == "$idle") state = kIdle;
      if (partial == "$cal") {
        state = kBoot;
        boot_until = tick + 1 + kCalibrationTicks;
      }
      replies_due[tick + reply_ticks]++;
      partial.clear();
    }
    std::vector<uint8_t> in(FRAME_MAX_WIRE);
    uint8_t payload[MSG_FLOW_SIZE];
    msg_flow_t flow{};
    flow.next_seq = 0;
    msg_flow_pack(&flow, payload);
    in.resize(frame_encode(MSG_FLOW, 0, payload, MSG_FLOW_SIZE, in.data(), uint16_t(in.size())));
    for (int k = 0; k < replies_due[tick]; ++k)
      for (char c : std::string("ok\r\n")) in.push_back(uint8_t(c));
    link.receive(in);
  }
  return out;
}

TEST(AccelCalRoutine, SendsTheSweepsLinesInOrder) {
  const Outcome o = run_routine(1, 0);
  ASSERT_TRUE(o.done);
  const std::vector<std::string> want = {"$run", "$acal", "$acal_end", "$idle", "$cal", "$zero", "$$"};
  EXPECT_EQ(o.lines, want);
}

TEST(AccelCalRoutine, GyroCalibrationGoesOutOnTheSameTickWhateverTheReplyLatency) {
  const Outcome fast = run_routine(1, 0), slow = run_routine(3, 0);
  ASSERT_TRUE(fast.done);
  ASSERT_TRUE(slow.done);
  // the replies a few ticks apart put $idle (and the sweep before it) ticks apart ...
  EXPECT_GE(slow.tick_of.at("$idle"), fast.tick_of.at("$idle") + 6);
  // ... but $cal, which restarts the fusion, goes out on one tick of the world
  EXPECT_EQ(fast.tick_of.at("$cal"), slow.tick_of.at("$cal"));
  // a whole half second of virtual time, at least the settle after $idle's reply
  const size_t cal = fast.tick_of.at("$cal");
  EXPECT_EQ(cal % 100u, 0u);
  EXPECT_GE(double(cal) * kTickS, double(slow.tick_of.at("$idle") + 3) * kTickS + 1.0 - 1e-9);
}

TEST(AccelCalRoutine, GyroCalibrationShiftedFromTheGridByTheDiagnosticsTicks) {
  // tools/avr/phase_table.py restarts the fusion k ticks off the grid (a pattern phase of k)
  const size_t grid = run_routine(1, 0).tick_of.at("$cal");
  for (int k = 1; k < 4; ++k) {
    const Outcome o = run_routine(2, 0, k);
    ASSERT_TRUE(o.done) << k;
    EXPECT_EQ(o.tick_of.at("$cal"), grid + size_t(k)) << k;
  }
}

TEST(AccelCalRoutine, GyroCalibrationWaitsAtMostAHalfSecondMoreThanTheSettle) {
  for (size_t start = 0; start < 100; start += 7) {
    const Outcome o = run_routine(1, start);
    ASSERT_TRUE(o.done);
    const double idle_reply_s = double(o.tick_of.at("$idle") + 1) * kTickS;
    const double cal_s = double(o.tick_of.at("$cal")) * kTickS;
    EXPECT_GE(cal_s, idle_reply_s + 1.0 - 1e-9) << "start tick " << start;
    EXPECT_LT(cal_s, idle_reply_s + 1.5 + kTickS) << "start tick " << start;
  }
}

}  // namespace
