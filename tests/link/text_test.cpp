#include <gtest/gtest.h>

#include <cmath>
#include <string>

extern "C" {
#include "link/text.h"
}

static std::string fmt(float v, uint8_t dec = 6) {
  char out[TEXT_NUM_MAX];
  const uint8_t n = text_float(out, v, dec);
  EXPECT_EQ(n, std::string(out).size());
  return out;
}

static bool parse(const std::string &s, float *v) { return text_parse_float(s.data(), uint8_t(s.size()), v); }

TEST(Text, FloatsAsAConsoleShowsThem) {
  EXPECT_EQ(fmt(0.0f), "0");
  EXPECT_EQ(fmt(100.0f), "100");
  EXPECT_EQ(fmt(0.5f), "0.5");
  EXPECT_EQ(fmt(-2.25f), "-2.25");
  EXPECT_EQ(fmt(0.05f), "0.05");
  EXPECT_EQ(fmt(115200.0f), "115200");
  EXPECT_EQ(fmt(1.0e6f), "1000000");
  EXPECT_EQ(fmt(123456.789f), "123456.8");  // float32 holds ~7 digits: no more are printed
  EXPECT_EQ(fmt(2.0e-7f), "2e-7");
  EXPECT_EQ(fmt(1.5e10f), "1.5e10");
  EXPECT_EQ(fmt(0.99999999f, 3), "1");  // rounding carries into the integer part
  EXPECT_EQ(fmt(NAN), "nan");
  EXPECT_EQ(fmt(-INFINITY), "-inf");
}

TEST(Text, FormattedFloatsParseBackClose) {
  for (float v : {0.0f, 0.5f, 57.29578f, 150.0f, 1.0e-5f, 4.99997f, 9600.0f, 1.0e6f, 3.0e9f, -12.5f}) {
    float back = -1.0f;
    ASSERT_TRUE(parse(fmt(v), &back)) << fmt(v);
    EXPECT_NEAR(back, v, std::fabs(v) * 1e-6f + 1e-12f) << fmt(v);
  }
}

TEST(Text, ParsesDecimalNumbersOnly) {
  float v = 0;
  EXPECT_TRUE(parse("1e-3", &v));
  EXPECT_FLOAT_EQ(v, 1e-3f);
  EXPECT_TRUE(parse(".5", &v));
  EXPECT_FLOAT_EQ(v, 0.5f);
  EXPECT_TRUE(parse("5.", &v));
  EXPECT_FLOAT_EQ(v, 5.0f);
  EXPECT_TRUE(parse("+2E+2", &v));
  EXPECT_FLOAT_EQ(v, 200.0f);
  EXPECT_TRUE(parse("-0", &v));
  EXPECT_EQ(v, 0.0f);
  EXPECT_TRUE(parse("1e-400", &v));  // underflows to zero, which is finite
  EXPECT_EQ(v, 0.0f);
  v = 7.0f;
  for (const char *bad : {"", ".", "e5", "1e", "1e+", "+", "--1", "1.2.3", "0x10", "1 ", " 1", "nan", "inf",
                          "1e39", "1234567890123456789012345"}) {
    EXPECT_FALSE(parse(bad, &v)) << bad;
    EXPECT_EQ(v, 7.0f) << bad;  // untouched on failure
  }
}

TEST(Text, UnsignedIntegers) {
  char out[TEXT_NUM_MAX];
  EXPECT_EQ(text_uint(out, 0), 1);
  EXPECT_STREQ(out, "0");
  EXPECT_EQ(text_uint(out, 4294967295u), 10);
  EXPECT_STREQ(out, "4294967295");
}
