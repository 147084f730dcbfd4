// The lock-step socket end to end: a probe program on hal/sim + the socket backend, served by
// the world (plant + bench device models) through LockstepServer.
#include <gtest/gtest.h>

#include <unistd.h>

#include <memory>
#include <sstream>

#include "twin_statics.hpp"
#include "world.hpp"

using namespace exo::sim;

namespace {

struct ProbeLine {
  int k = -1, sel = -1, who_st = -1, who = -1, gz_st = -1, gz = 0, prs_st = -1, prs_status = -1,
      nomux = -1;
  long count = -1;
};

ProbeLine parse(const std::string& s) {
  ProbeLine p;
  char slash;
  std::istringstream in(s);
  std::string tag;
  in >> tag >> p.k >> tag >> p.sel >> tag >> p.who_st >> slash >> p.who >> tag >> p.gz_st >> slash >> p.gz >>
      tag >> p.prs_st >> slash >> p.prs_status >> slash >> p.count >> tag >> p.nomux;
  return p;
}

struct ProbeRun {
  std::vector<ProbeLine> lines;
  std::vector<std::string> text;
};

std::unique_ptr<World> make_world(uint64_t seed) {
  const exo::Params params = exo::Params::load_default();
  return std::make_unique<World>(params, std::make_shared<exo::plant::TwinStatics>(params), seed);
}

ProbeRun run_probe(World& world, int ticks, const std::string& send_at_tick_5 = "") {
  static int runs = 0;  // ctest runs tests in parallel processes: one socket each
  const std::string base = ::testing::TempDir() + "/probe-" + std::to_string(::getpid()) + "-" +
                           std::to_string(runs++);
  LockstepServer server(base + ".sock", PROBE_FIRMWARE, base + ".log");
  server.send_world(world.message({}));
  std::string uart;
  for (int k = 0; k < ticks; ++k) {
    const TickMsg t = server.recv_tick();
    EXPECT_EQ(t.tick_rate_hz, 200);
    uart.append(t.uart_tx.begin(), t.uart_tx.end());
    world.apply(t);
    world.advance(1.0 / t.tick_rate_hz);
    std::vector<uint8_t> rx;
    if (k == 5) rx.assign(send_at_tick_5.begin(), send_at_tick_5.end());
    server.send_world(world.message(rx));
  }
  EXPECT_EQ(server.finish(world.message({})), 0);  // quit -> exit(0)
  ProbeRun r;
  std::istringstream in(uart);
  for (std::string line; std::getline(in, line);) {
    r.text.push_back(line);
    if (line.rfind("k ", 0) == 0) r.lines.push_back(parse(line));
  }
  return r;
}

}  // namespace

TEST(Lockstep, RegistersComeFromTheBenchModelsThroughTheMux) {
  auto world = make_world(1);
  const ProbeRun r = run_probe(*world, 20);
  ASSERT_GE(r.lines.size(), 18u);
  for (const ProbeLine& p : r.lines) {
    EXPECT_EQ(p.sel, 0);
    EXPECT_EQ(p.who_st, 0);
    EXPECT_EQ(p.who, 0x68);
    EXPECT_EQ(p.nomux, 1) << "imu behind a deselected channel must NACK its address";
  }
  // awake since before tick 0: the gyro z reads the drawn offset (131 LSB per deg/s)
  const double expect = world->gyro_offsets()(1, 2) * 180.0 / M_PI * 131.0;
  EXPECT_NEAR(r.lines.back().gz, expect, 20.0);
  EXPECT_NE(r.lines.back().gz, 0);
}

TEST(Lockstep, MprlsConversionTakesItsTimeAcrossTicks) {
  auto world = make_world(2);
  const ProbeRun r = run_probe(*world, 20);
  // triggered late in even ticks: 5 ms later is just past the next tick (busy), done the one after
  for (const ProbeLine& p : r.lines) {
    if (p.k < 2) continue;
    EXPECT_EQ(p.prs_st, 0);
    EXPECT_EQ(p.prs_status, p.k % 2 ? 0x60 : 0x40) << "tick " << p.k;
    EXPECT_NEAR(p.count, 1677722, 12000) << "ambient: gauge 0 Pa (78 counts/Pa, noise 30 Pa rms)";
  }
}

TEST(Lockstep, PwmAndUartCrossTheExchange) {
  auto world = make_world(3);
  const ProbeRun r = run_probe(*world, 12, "hello");
  // the probe sets k * 10 after its k-th wait; TICK 11 carries what it set in iteration 10
  EXPECT_EQ(world->drive().duty[0], 100);
  EXPECT_EQ(world->drive().freq_hz, 25);
  bool echoed = false;
  for (const auto& t : r.text) echoed |= t == "rx hello";
  EXPECT_TRUE(echoed);
}

TEST(Lockstep, InjectedBusFaultsReachTheFirmwareAsHalStatuses) {
  struct Case {
    const char* fault;
    int who_st;
  } cases[] = {{"unplug:imu1@0.03", 1}, {"nack:imu1@0.03", 2}, {"bus_low:imu1@0.03", 4}};
  for (const Case& c : cases) {
    auto world = make_world(4);
    world->schedule(parse_fault(c.fault));
    const ProbeRun r = run_probe(*world, 16);
    ASSERT_GE(r.lines.size(), 14u);
    EXPECT_EQ(r.lines[2].who_st, 0) << c.fault;
    EXPECT_EQ(r.lines.back().who_st, c.who_st) << c.fault;
  }
}

TEST(Lockstep, FrozenImuAndMprlsIntegrityShowInTheRegisters) {
  auto world = make_world(5);
  world->schedule(parse_fault("freeze:imu1@0.03"));
  world->schedule(parse_fault("mprls_integrity:mprls1@0.03"));
  const ProbeRun r = run_probe(*world, 24);
  const ProbeLine& a = r.lines[r.lines.size() - 6];
  const ProbeLine& b = r.lines.back();
  EXPECT_EQ(a.gz, b.gz) << "frozen output registers";
  EXPECT_TRUE(b.prs_status & 0x04);
  EXPECT_FALSE(r.lines[2].prs_status & 0x04);
}

TEST(Lockstep, SameSeedSameBytesOtherSeedOtherNoise) {
  auto w1 = make_world(7), w2 = make_world(7), w3 = make_world(8);
  const ProbeRun a = run_probe(*w1, 30), b = run_probe(*w2, 30), c = run_probe(*w3, 30);
  EXPECT_EQ(a.text, b.text);
  EXPECT_NE(a.text, c.text);
}

TEST(Lockstep, FirmwareThatIsMissingIsAClearError) {
  try {
    LockstepServer s(::testing::TempDir() + "/x.sock", "/nonexistent/exo", ::testing::TempDir() + "/x.log");
    FAIL();
  } catch (const LockstepError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/exo"), std::string::npos);
  }
}

TEST(Faults, ParsesKindsTargetsAndRejectsNonsense) {
  const FaultSpec f = parse_fault("unplug@3.5");
  EXPECT_EQ(f.kind, "unplug");
  EXPECT_EQ(f.target, "imu1");
  EXPECT_DOUBLE_EQ(f.t_s, 3.5);
  EXPECT_EQ(parse_fault("nack:mprls2@1").target, "mprls2");
  EXPECT_EQ(parse_fault("leak@0").target, "");
  EXPECT_THROW(parse_fault("melt@1"), FaultError);
  EXPECT_THROW(parse_fault("unplug:imu9@1"), FaultError);
  EXPECT_THROW(parse_fault("unplug@soon"), FaultError);
  EXPECT_THROW(parse_fault("leak:imu1@1"), FaultError);
  EXPECT_THROW(parse_fault("mprls_integrity:imu1@1"), FaultError);
  EXPECT_THROW(parse_fault("unplug"), FaultError);
}
