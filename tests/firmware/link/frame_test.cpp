#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "link/frame.h"
#include "vectors.hpp"

using link_vectors::tohex;
using link_vectors::unhex;

TEST(Frame, EncodesTheSharedVectors) {
  const auto rows = link_vectors::read("frames.txt");
  ASSERT_GE(rows.size(), 5u);
  for (const auto &row : rows) {
    const auto payload = unhex(row[2]);
    uint8_t out[FRAME_MAX_WIRE];
    const uint16_t n = frame_encode(uint8_t(std::stoul(row[0], nullptr, 16)), uint16_t(std::stoul(row[1])),
                                    payload.data(), uint8_t(payload.size()), out, sizeof out);
    EXPECT_EQ(n, FRAME_WIRE_SIZE(payload.size()));
    EXPECT_EQ(tohex(out, n), row[3]);
  }
}

static std::string decode_events(const std::vector<uint8_t> &stream) {
  static const char *names[] = {"", "ok", "crc", "length", "truncated", "stray", "bad_byte"};
  frame_decoder_t d;
  frame_decoder_init(&d);
  std::string events;
  for (uint8_t b : stream) {
    const frame_result_t r = frame_decoder_push(&d, b);
    if (r == FRAME_PENDING) continue;
    if (!events.empty()) events += ",";
    if (r == FRAME_OK) {
      char head[16];
      snprintf(head, sizeof head, "ok:%02x:%u:", d.type, unsigned(d.seq));
      events += head + tohex(d.payload, d.len);
    } else {
      events += names[r];
    }
  }
  return events.empty() ? "-" : events;
}

TEST(Frame, DecodesTheSharedStreams) {
  const auto rows = link_vectors::read("decode.txt");
  ASSERT_GE(rows.size(), 8u);
  for (const auto &row : rows) EXPECT_EQ(decode_events(unhex(row[0])), row[1]) << row[0];
}

TEST(Frame, RefusesOversizeAndSmallBuffers) {
  uint8_t payload[FRAME_MAX_PAYLOAD + 1] = {};
  uint8_t out[FRAME_MAX_WIRE + 8];
  EXPECT_EQ(frame_encode(1, 0, payload, FRAME_MAX_PAYLOAD + 1, out, sizeof out), 0);
  EXPECT_EQ(frame_encode(1, 0, payload, 10, out, FRAME_WIRE_SIZE(10) - 1), 0);
  EXPECT_EQ(frame_encode(1, 0, payload, 10, out, FRAME_WIRE_SIZE(10)), FRAME_WIRE_SIZE(10));
}

TEST(Frame, EveryWireByteHasBit7SetAndOnlyTheFirstIsAStart) {
  uint8_t payload[FRAME_MAX_PAYLOAD];
  for (unsigned i = 0; i < sizeof payload; ++i) payload[i] = uint8_t(i * 37u + 0xC0u);
  uint8_t out[FRAME_MAX_WIRE];
  const uint16_t n = frame_encode(0xC0, 0xC0C0, payload, sizeof payload, out, sizeof out);
  ASSERT_GT(n, 1);
  EXPECT_EQ(out[0], FRAME_SOF);
  for (uint16_t i = 1; i < n; ++i) {
    EXPECT_GE(out[i], 0x80);
    EXPECT_LE(out[i], 0xBF);
  }
}

TEST(Frame, RoundTripsEveryLengthAndSurvivesConsoleBytesInterleaved) {
  frame_decoder_t d;
  frame_decoder_init(&d);
  for (unsigned len = 0; len <= FRAME_MAX_PAYLOAD; ++len) {
    uint8_t payload[FRAME_MAX_PAYLOAD];
    for (unsigned i = 0; i < len; ++i) payload[i] = uint8_t(len * 7u + i);
    uint8_t out[FRAME_MAX_WIRE];
    const uint16_t n = frame_encode(uint8_t(len), uint16_t(len * 1000u), payload, uint8_t(len), out, sizeof out);
    int ok = 0;
    for (uint16_t i = 0; i < n; ++i) {
      if (frame_decoder_push(&d, '!') != FRAME_PENDING) ADD_FAILURE() << "console byte disturbed the decoder";
      if (frame_decoder_push(&d, out[i]) == FRAME_OK) ++ok;
    }
    ASSERT_EQ(ok, 1) << len;
    EXPECT_EQ(d.type, len);
    EXPECT_EQ(d.seq, uint16_t(len * 1000u));
    ASSERT_EQ(d.len, len);
    EXPECT_EQ(tohex(d.payload, d.len), tohex(payload, len));
  }
  EXPECT_EQ(d.count.ok, FRAME_MAX_PAYLOAD + 1u);
  EXPECT_EQ(d.count.crc + d.count.truncated + d.count.stray, 0u);
}

TEST(Frame, EverySingleBitFlipIsDetected) {
  const uint8_t payload[] = {0x10, 0x20, 0x30, 0x40, 0x50};
  uint8_t out[FRAME_MAX_WIRE];
  const uint16_t n = frame_encode(0x01, 42, payload, sizeof payload, out, sizeof out);
  for (uint16_t i = 1; i < n; ++i) {
    for (unsigned bit = 0; bit < 6; ++bit) {
      uint8_t bad[FRAME_MAX_WIRE];
      memcpy(bad, out, n);
      bad[i] ^= uint8_t(1u << bit);
      frame_decoder_t d;
      frame_decoder_init(&d);
      for (uint16_t k = 0; k < n; ++k) EXPECT_NE(frame_decoder_push(&d, bad[k]), FRAME_OK) << i << " " << bit;
    }
  }
}
