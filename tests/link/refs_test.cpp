#include <gtest/gtest.h>

#include <random>

#include "harness.hpp"

static std::vector<uint8_t> wire(uint8_t type, uint16_t seq, const uint8_t *payload, uint8_t len) {
  std::vector<uint8_t> out(FRAME_MAX_WIRE);
  out.resize(frame_encode(type, seq, payload, len, out.data(), uint16_t(out.size())));
  return out;
}

static std::vector<uint8_t> ref_frame(uint16_t seq, float t) {
  reference_knot_t k = {t, {t, 2 * t, 3 * t}, {0.1f, 0.2f, 0.3f}, {0, 0, 0}, {0.01f, 0, 0}};
  uint8_t p[MSG_REF_SIZE];
  msg_ref_pack(&k, p);
  return wire(MSG_REF, seq, p, MSG_REF_SIZE);
}

static msg_flow_t last_flow(const std::vector<SentFrame> &frames) {
  msg_flow_t f = {};
  bool found = false;
  for (const auto &fr : frames)
    if (fr.type == MSG_FLOW && fr.payload.size() == MSG_FLOW_SIZE) {
      msg_flow_unpack(fr.payload.data(), &f);
      found = true;
    }
  EXPECT_TRUE(found) << "no FLOW frame";
  return f;
}

TEST(Refs, ResetIsAnsweredWithAFlowFrame) {
  LinkHarness h;
  h.take_frames();
  h.send(wire(MSG_REF_RESET, 0, nullptr, 0));
  h.tick();
  const msg_flow_t f = last_flow(h.take_frames());
  EXPECT_EQ(f.free_slots, FAKE_REF_CAPACITY);
  EXPECT_EQ(f.next_seq, 0);
}

TEST(Refs, CreditStreamDeliversEveryKnotOnceInOrder) {
  LinkHarness h;
  h.send(wire(MSG_REF_RESET, 0, nullptr, 0));
  h.tick();
  msg_flow_t f = last_flow(h.take_frames());
  const int total = 1000;
  int sent = 0, got = 0;
  for (int tick = 0; tick < 5000 && got < total; ++tick) {
    // host: send while the credit allows (the latest FLOW)
    while (sent < total && uint16_t(sent - f.next_seq) < f.free_slots) {
      h.send(ref_frame(uint16_t(sent), float(sent)));
      ++sent;
    }
    h.tick();
    for (const auto &fr : h.take_frames())
      if (fr.type == MSG_FLOW) msg_flow_unpack(fr.payload.data(), &f);
    // the controller consumes one knot per tick
    reference_knot_t k;
    if (fake_ref_pop(&k)) {
      ASSERT_EQ(k.t_s, float(got));
      ++got;
    }
  }
  EXPECT_EQ(got, total);
  h.tick(8);
  f = last_flow(h.take_frames());
  EXPECT_EQ(f.gaps + f.duplicates + f.overflows + f.frame_errors, 0);
  EXPECT_EQ(f.next_seq, total);
}

TEST(Refs, GapsDuplicatesOverflowsAndBadFramesAreCounted) {
  LinkHarness h;
  h.send(wire(MSG_REF_RESET, 0, nullptr, 0));
  h.send(ref_frame(0, 0));
  h.send(ref_frame(1, 1));
  h.send(ref_frame(1, 1));   // duplicate
  h.send(ref_frame(5, 5));   // 2, 3, 4 never arrive
  auto bad = ref_frame(6, 6);
  bad[10] ^= 0x01;           // bad CRC
  h.send(bad);
  auto cut = ref_frame(6, 6);
  cut.resize(20);            // truncated by the next start byte
  h.send(cut);
  h.send(ref_frame(6, 6));
  h.tick(6);
  msg_flow_t f = last_flow(h.take_frames());
  EXPECT_EQ(fake.ref_count, 4);
  EXPECT_EQ(f.gaps, 3);
  EXPECT_EQ(f.duplicates, 1);
  EXPECT_EQ(f.frame_errors, 2);
  EXPECT_EQ(f.next_seq, 7);
  for (int i = 7; i < 7 + 70; ++i) h.send(ref_frame(uint16_t(i), float(i)));
  h.tick(40);
  f = last_flow(h.take_frames());
  EXPECT_EQ(fake.ref_count, FAKE_REF_CAPACITY);
  EXPECT_EQ(f.overflows, 70 - (FAKE_REF_CAPACITY - 4));
  EXPECT_EQ(f.free_slots, 0);
}

TEST(Refs, AtMostTwoFramesATickTheRestWaitsInOrder) {
  LinkHarness h;
  h.send(wire(MSG_REF_RESET, 0, nullptr, 0));
  h.tick();
  for (int i = 0; i < 5; ++i) h.send(ref_frame(uint16_t(i), float(i)));
  h.send("?");  // behind the frames: acted on once they are taken, in its order
  h.take_text();
  h.tick();
  EXPECT_EQ(fake.ref_count, 2);
  EXPECT_EQ(h.take_text().find("<"), std::string::npos);
  h.tick();
  EXPECT_EQ(fake.ref_count, 4);
  EXPECT_EQ(h.take_text().find("<"), std::string::npos);
  h.tick();
  EXPECT_EQ(fake.ref_count, 5);
  EXPECT_NE(h.take_text().find("<"), std::string::npos);
  h.tick(4);
  const msg_flow_t f = last_flow(h.take_frames());
  EXPECT_EQ(f.next_seq, 5);
  EXPECT_EQ(f.gaps + f.duplicates + f.overflows + f.frame_errors, 0);
}

TEST(Refs, KnotWithNanIsRejected) {
  LinkHarness h;
  reference_knot_t k = {0, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  uint8_t p[MSG_REF_SIZE];
  msg_ref_pack(&k, p);
  const float nan = NAN;
  memcpy(p + 4, &nan, 4);
  h.send(wire(MSG_REF, 0, p, MSG_REF_SIZE));
  h.send(wire(MSG_REF, 0, p, 10));  // wrong size
  h.tick(6);
  EXPECT_EQ(fake.ref_count, 0);
  EXPECT_EQ(last_flow(h.take_frames()).frame_errors, 2);
}

TEST(Telemetry, EveryNTicksWithTheAppStatus) {
  LinkHarness h;
  EXPECT_EQ(h.cmd("$telemetry_div=5"), "ok\r\n");
  h.take_frames();
  fake.status.state = APP_RUN;
  fake.status.q[1] = 0.5f;
  fake.status.duty[4] = 1234;
  fake.status.loop_us = 100000;  // saturates in the frame
  h.tick(50);
  std::vector<msg_telemetry_t> tel;
  std::vector<uint16_t> seqs;
  for (const auto &fr : h.take_frames())
    if (fr.type == MSG_TELEMETRY) {
      msg_telemetry_t t;
      msg_telemetry_unpack(fr.payload.data(), &t);
      tel.push_back(t);
      seqs.push_back(fr.seq);
    }
  ASSERT_EQ(tel.size(), 10u);
  for (size_t i = 1; i < seqs.size(); ++i) EXPECT_EQ(uint16_t(seqs[i] - seqs[i - 1]), 1);
  EXPECT_EQ(tel[0].state, APP_RUN);
  EXPECT_EQ(tel[0].q[1], 0.5f);
  EXPECT_EQ(tel[0].duty[4], 1234);
  EXPECT_EQ(tel[0].loop_us, 65535);
  EXPECT_EQ(tel[0].ref_free, FAKE_REF_CAPACITY);
  EXPECT_EQ(h.cmd("$telemetry_div=0"), "ok\r\n");
  h.take_frames();
  h.tick(20);
  for (const auto &fr : h.take_frames()) EXPECT_NE(fr.type, MSG_TELEMETRY);
}

TEST(Telemetry, AFrameThatDoesNotFitIsSkippedNeverSplit) {
  LinkHarness h;
  h.cmd("$telemetry_div=1");
  fake.tx_len = 0;
  for (int i = 0; i < 50; ++i) {
    link_poll();
    fake.tx_free = uint16_t(FRAME_WIRE_SIZE(MSG_TELEMETRY_SIZE) - 1 + (i % 2) * 10);
  }
  frame_decoder_t d;
  frame_decoder_init(&d);
  int ok = 0;
  for (uint32_t i = 0; i < fake.tx_len; ++i)
    if (frame_decoder_push(&d, fake.tx[i]) == FRAME_OK) ++ok;
  EXPECT_EQ(d.count.truncated + d.count.crc + d.count.stray, 0u);
  EXPECT_GT(ok, 10);
}

TEST(Garbage, RandomBytesLeaveSettingsIntactAndTheConsoleResponsive) {
  LinkHarness h;
  const settings_t before = fake.settings;
  std::mt19937 rng(1234);
  for (int round = 0; round < 50; ++round) {
    std::vector<uint8_t> junk(2000);
    for (auto &b : junk) {
      b = uint8_t(rng());
      if (b == '$' || b == '!' || b == '~') b = 'x';  // commands are not garbage: no '$' lines
    }
    h.send(junk);
    h.tick(3);
  }
  h.send("\n");
  for (int i = 0, quiet = 0; i < 5000 && quiet < 5; ++i) {  // until the junk is all answered
    h.tick();
    quiet = (h.take_text().empty() && fake.rx_head == fake.rx_len) ? quiet + 1 : 0;
  }
  EXPECT_EQ(h.cmd("$kv_x"), "$kv_x=1 [0..1] (default 1) IOFL output error gain, x\r\nok\r\n");
  EXPECT_EQ(memcmp(&before.kv, &fake.settings.kv, sizeof before.kv), 0);
  EXPECT_EQ(fake.settings.p_max_pa, before.p_max_pa);
  EXPECT_EQ(fake.commands[APP_CMD_RUN], 0);
}

// frame_decoder_feed (whole runs of bytes, four at a time in the middle of a frame) gives the
// outcomes, payloads and counters of pushing the same bytes one by one, on frames of every
// length cut at random places, mixed with console text, flipped bits and stray bytes.
TEST(FrameFeed, SameOutcomesAsBytesOneByOne) {
  std::mt19937 rng(77);
  std::vector<uint8_t> stream;
  for (int f = 0; f < 400; ++f) {
    uint8_t p[FRAME_MAX_PAYLOAD];
    const uint8_t len = uint8_t(rng() % (FRAME_MAX_PAYLOAD + 1));
    for (uint8_t i = 0; i < len; ++i) p[i] = uint8_t(rng());
    std::vector<uint8_t> w = wire(uint8_t(rng()), uint16_t(f), p, len);
    if (rng() % 5 == 0) w[1 + rng() % (w.size() - 1)] ^= uint8_t(1u << (rng() % 6));  // corrupt
    if (rng() % 7 == 0) w.resize(1 + rng() % (w.size() - 1));                        // truncate
    stream.insert(stream.end(), w.begin(), w.end());
    if (rng() % 4 == 0) stream.push_back(uint8_t('a' + rng() % 26));  // console text
    if (rng() % 9 == 0) stream.push_back(uint8_t(0x80 | (rng() % 0x80)));  // stray / bad
  }
  frame_decoder_t one, run;
  frame_decoder_init(&one);
  frame_decoder_init(&run);
  std::vector<std::vector<uint8_t>> want, got;
  for (uint8_t b : stream)
    if (frame_decoder_push(&one, b) == FRAME_OK)
      want.emplace_back(one.payload, one.payload + one.len);
  for (size_t i = 0; i < stream.size();) {
    if (!frame_byte(stream[i])) {
      ++i;
      continue;
    }
    const uint16_t n = uint16_t(std::min<size_t>(stream.size() - i, 1 + rng() % 120));
    frame_result_t r;
    const uint16_t used = frame_decoder_feed(&run, stream.data() + i, n, &r);
    ASSERT_GT(used, 0u);
    if (r == FRAME_OK) got.emplace_back(run.payload, run.payload + run.len);
    i += used;
  }
  EXPECT_GT(want.size(), 200u);
  EXPECT_EQ(got, want);
  EXPECT_EQ(memcmp(&run.count, &one.count, sizeof one.count), 0);
}
