// Telemetry paired on its own time stamp (host_sim/sim/pairing.hpp): the run's clock offset
// found from the frames' start ticks, each frame's sample tick from its t_us, and the PC side's
// record of the ticks a frame's bytes came in.
#include "pairing.hpp"

#include <gtest/gtest.h>

#include <random>

#include "pc_link.hpp"

namespace {

using exo::sim::FrameArrival;

constexpr uint64_t kTickUs = 5000;

std::vector<uint64_t> ticks(size_t n, uint64_t first_us = 0) {
  std::vector<uint64_t> t(n);
  for (size_t k = 0; k < n; ++k) t[k] = first_us + k * kTickUs;
  return t;
}

// A step at tick `sample` that read its clock `work_us` into the tick, on a firmware clock
// `offset_us` ahead of the world's; its bytes started `start_late` and ended `end_late` ticks after.
FrameArrival frame(size_t sample, uint64_t work_us, int64_t offset_us, size_t start_late, size_t end_late) {
  return {uint32_t(int64_t(sample * kTickUs + work_us) + offset_us), sample + start_late, sample + end_late};
}

// The AVR image's pattern: telemetry every 4 ticks, clock read 3.0-4.4 ms into the step, the
// frame complete one or two ticks later, its start byte delayed a tick in one frame of five.
std::vector<FrameArrival> avr_like(size_t n, int64_t offset_us, std::vector<size_t>& truth) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> work(3000, 4400), late(1, 2), start_late(0, 4);
  std::vector<FrameArrival> f;
  for (size_t i = 0; i < n; ++i) {
    const size_t s = 4 + 4 * i;
    const size_t sl = start_late(rng) == 0 ? 1 : 0;
    f.push_back(frame(s, work(rng), offset_us, sl, sl + size_t(late(rng))));
    truth.push_back(s);
  }
  return f;
}

TEST(Pairing, EveryFrameGoesWithTheTickItsStepMeasured) {
  for (const int64_t offset : {int64_t(0), int64_t(12345), int64_t(-40000), int64_t(1) << 31}) {
    std::vector<size_t> truth;
    const auto frames = avr_like(200, offset, truth);
    const auto world = ticks(4 + 4 * 200 + 4);
    const int64_t found = exo::sim::clock_offset_us(frames, world);
    EXPECT_EQ(exo::sim::sample_ticks(frames, world, found), truth) << "offset " << offset;
    // in the range that pairs the majority: the offset plus the work's spread, less a tick
    // (an offset is one modulo the clock's 2^32 us)
    const int64_t wrap = int64_t(1) << 32, from_truth = ((found - offset) % wrap + wrap + wrap / 2) % wrap - wrap / 2;
    EXPECT_GT(from_truth, 4400 - int64_t(kTickUs));
    EXPECT_LE(from_truth, 3000);
  }
}

TEST(Pairing, TheWorldsClockNeedNotStartAtZero) {
  std::vector<size_t> truth;
  const auto frames = avr_like(50, 1000, truth);
  auto world = ticks(4 + 4 * 50 + 4, 700000);
  const int64_t found = exo::sim::clock_offset_us(frames, world);
  EXPECT_EQ(exo::sim::sample_ticks(frames, world, found), truth);
  EXPECT_NEAR(double(found), 1000.0 - 700000.0, double(kTickUs));
}

TEST(Pairing, ArrivalTimeWouldHaveBeenOneOrTwoTicksLate) {
  std::vector<size_t> truth;
  const auto frames = avr_like(100, 0, truth);
  const auto world = ticks(4 + 4 * 100 + 4);
  const auto paired = exo::sim::sample_ticks(frames, world, exo::sim::clock_offset_us(frames, world));
  for (size_t i = 0; i < frames.size(); ++i) {
    EXPECT_GE(frames[i].end_tick - paired[i], 1u);
    EXPECT_LE(frames[i].end_tick - paired[i], 3u);
  }
}

TEST(Pairing, TheClocksWrapIsCarriedOver) {
  // t_us passes 2^32 between the frames: the sample ticks go on counting up
  const int64_t offset = int64_t(0xFFFFFFFFu) - 10 * int64_t(kTickUs);
  std::vector<size_t> truth;
  const auto frames = avr_like(20, offset, truth);
  const auto world = ticks(4 + 4 * 20 + 4);
  EXPECT_LT(frames.back().t_us, frames.front().t_us);
  const int64_t found = exo::sim::clock_offset_us(frames, world);
  EXPECT_EQ(exo::sim::sample_ticks(frames, world, found), truth);
  const auto t = exo::sim::unwrapped_t_us(frames);
  EXPECT_GT(t.back(), int64_t(0xFFFFFFFFu));
}

TEST(Pairing, NeverAfterTheTickTheFrameWasComplete) {
  const auto world = ticks(10);
  // a time stamp far ahead of the world (a clock glitch): held to the arrival tick
  const std::vector<FrameArrival> frames = {frame(2, 1000, 0, 0, 0), frame(5, 1000, 0, 0, 1), {90000000u, 6, 7}};
  const auto paired = exo::sim::sample_ticks(frames, world, 0);
  EXPECT_EQ(paired, (std::vector<size_t>{2, 5, 7}));
  // and never before the first tick
  EXPECT_EQ(exo::sim::sample_ticks({{0u, 0, 1}}, world, 100000), (std::vector<size_t>{0}));
}

TEST(Pairing, BadInputIsAClearError) {
  const auto world = ticks(10);
  EXPECT_THROW(exo::sim::clock_offset_us({}, world), exo::sim::PairingError);
  EXPECT_THROW(exo::sim::clock_offset_us({frame(2, 0, 0, 0, 12)}, world), exo::sim::PairingError);
  EXPECT_THROW(exo::sim::sample_ticks({{0u, 3, 2}}, world, 0), exo::sim::PairingError);
  EXPECT_THROW(exo::sim::sample_ticks({{0u, 0, 0}}, ticks(1), 0), exo::sim::PairingError);
}

msg_telemetry_t telemetry(uint32_t t_us) {
  msg_telemetry_t t{};
  t.t_us = t_us;
  t.state = 2;
  return t;
}

std::vector<uint8_t> wire(const msg_telemetry_t& t) {
  uint8_t payload[MSG_TELEMETRY_SIZE], out[FRAME_MAX_WIRE];
  msg_telemetry_pack(&t, payload);
  const uint16_t n = frame_encode(MSG_TELEMETRY, 0, payload, MSG_TELEMETRY_SIZE, out, sizeof out);
  return std::vector<uint8_t>(out, out + n);
}

TEST(PcLinkArrival, AFrameRemembersTheTicksItsBytesCameIn) {
  exo::sim::PcLink link;
  const std::vector<uint8_t> a = wire(telemetry(1234)), b = wire(telemetry(5678));
  link.receive({});                                                   // tick 0: nothing
  link.receive(a);                                                    // tick 1: a whole frame
  link.receive(std::vector<uint8_t>(b.begin(), b.begin() + 30));      // tick 2: b starts
  link.receive({});                                                   // tick 3: the line idle
  link.receive(std::vector<uint8_t>(b.begin() + 30, b.end()));        // tick 4: b ends
  const auto got = link.take_telemetry();
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].msg.t_us, 1234u);
  EXPECT_EQ(got[0].arrival.t_us, 1234u);
  EXPECT_EQ(got[0].arrival.start_tick, 1u);
  EXPECT_EQ(got[0].arrival.end_tick, 1u);
  EXPECT_EQ(got[1].arrival.t_us, 5678u);
  EXPECT_EQ(got[1].arrival.start_tick, 2u);
  EXPECT_EQ(got[1].arrival.end_tick, 4u);
}

}  // namespace
