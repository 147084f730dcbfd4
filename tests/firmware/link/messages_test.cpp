#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <string>

#include "link/messages.h"
#include "vectors.hpp"

using link_vectors::tohex;
using link_vectors::unhex;

static std::vector<std::string> find(const char *kind) {
  for (const auto &row : link_vectors::read("messages.txt"))
    if (row[0] == kind) return row;
  ADD_FAILURE() << "no " << kind << " vector";
  return {};
}

TEST(Messages, RefMatchesTheSharedVector) {
  const auto row = find("ref");
  ASSERT_EQ(row.size(), 15u);
  float f[13];
  for (int i = 0; i < 13; ++i) f[i] = std::stof(row[1 + i]);
  reference_knot_t k = {f[0], {f[1], f[2], f[3]}, {f[4], f[5], f[6]}, {f[7], f[8], f[9]}, {f[10], f[11], f[12]}};
  uint8_t out[MSG_REF_SIZE];
  msg_ref_pack(&k, out);
  EXPECT_EQ(tohex(out, sizeof out), row[14]);
  reference_knot_t back = {};
  ASSERT_TRUE(msg_ref_unpack(unhex(row[14]).data(), &back));
  EXPECT_EQ(memcmp(&back, &k, sizeof k), 0);
}

TEST(Messages, RefWithANonFiniteFieldIsRejectedAndLeavesTheKnot) {
  reference_knot_t k = {1.0f, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  uint8_t buf[MSG_REF_SIZE];
  for (int field = 0; field < 13; ++field) {
    msg_ref_pack(&k, buf);
    const float bad = field % 2 ? NAN : INFINITY;
    memcpy(buf + 4 * field, &bad, 4);
    reference_knot_t out = {7.0f, {7, 7, 7}, {7, 7, 7}, {7, 7, 7}, {7, 7, 7}};
    EXPECT_FALSE(msg_ref_unpack(buf, &out)) << field;
    EXPECT_EQ(out.t_s, 7.0f);
  }
}

// The finiteness check reads the exponent bits: the extremes of the finite range pass, every
// non-finite pattern (both infinities, quiet and signalling NaNs of either sign) fails.
TEST(Messages, RefFinitenessAtTheEdgesOfTheRange) {
  const float ok[] = {FLT_MAX, -FLT_MAX, FLT_MIN, 1e-45f, -0.0f, 0.0f};
  const uint32_t bad[] = {0x7F800000u, 0xFF800000u, 0x7FC00000u, 0xFFC00000u, 0x7F800001u,
                          0xFFFFFFFFu};
  reference_knot_t k = {1.0f, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, out;
  uint8_t buf[MSG_REF_SIZE];
  for (float v : ok) {
    k.qd_d[1] = v;
    msg_ref_pack(&k, buf);
    ASSERT_TRUE(msg_ref_unpack(buf, &out)) << v;
    EXPECT_EQ(memcmp(&out.qd_d[1], &v, 4), 0);
  }
  for (uint32_t bits : bad) {
    msg_ref_pack(&k, buf);
    for (int i = 0; i < 4; ++i) buf[4 * 12 + i] = uint8_t(bits >> (8 * i));  // tau_ff[2], LE
    EXPECT_FALSE(msg_ref_unpack(buf, &out)) << std::hex << bits;
  }
}

TEST(Messages, TelemetryMatchesTheSharedVector) {
  const auto row = find("telemetry");
  ASSERT_EQ(row.size(), 23u);
  msg_telemetry_t t = {};
  t.t_us = uint32_t(std::stoul(row[1]));
  t.state = uint8_t(std::stoul(row[2]));
  t.fault = uint8_t(std::stoul(row[3]));
  for (int i = 0; i < 3; ++i) {
    t.q[i] = std::stof(row[4 + i]);
    t.q_d[i] = std::stof(row[7 + i]);
    t.p_pa[i] = std::stof(row[10 + i]);
  }
  for (int i = 0; i < 6; ++i) t.duty[i] = uint16_t(std::stoul(row[13 + i]));
  t.loop_us = uint16_t(std::stoul(row[19]));
  t.ref_free = uint16_t(std::stoul(row[20]));
  t.ref_gaps = uint16_t(std::stoul(row[21]));
  uint8_t out[MSG_TELEMETRY_SIZE];
  msg_telemetry_pack(&t, out);
  EXPECT_EQ(tohex(out, sizeof out), row[22]);
  msg_telemetry_t back = {};
  msg_telemetry_unpack(out, &back);
  EXPECT_EQ(back.t_us, t.t_us);
  EXPECT_EQ(back.p_pa[2], t.p_pa[2]);
  EXPECT_EQ(back.duty[5], t.duty[5]);
  EXPECT_EQ(back.ref_gaps, t.ref_gaps);
}

TEST(Messages, FlowMatchesTheSharedVector) {
  const auto row = find("flow");
  ASSERT_EQ(row.size(), 9u);
  msg_flow_t f = {uint16_t(std::stoul(row[1])), uint16_t(std::stoul(row[2])), uint16_t(std::stoul(row[3])),
                  uint16_t(std::stoul(row[4])), uint16_t(std::stoul(row[5])), uint16_t(std::stoul(row[6])),
                  uint16_t(std::stoul(row[7]))};
  uint8_t out[MSG_FLOW_SIZE];
  msg_flow_pack(&f, out);
  EXPECT_EQ(tohex(out, sizeof out), row[8]);
  msg_flow_t back = {};
  msg_flow_unpack(out, &back);
  EXPECT_EQ(memcmp(&back, &f, sizeof f), 0);
}
