#include "params.hpp"

#include <gtest/gtest.h>

using exo::ParamError;
using exo::Params;

TEST(Params, LoadsTheCheckedInFile) {
  const Params p = Params::load(std::string(EXO_SOURCE_DIR) + "/params/exo_digit.toml");
  const auto l = p.vec("finger.link_half_length_m");
  ASSERT_EQ(l.size(), 3u);
  EXPECT_DOUBLE_EQ(l[0], 0.028);
}

TEST(Params, ParsesScalarsArraysStringsAndComments) {
  const Params p = Params::parse(
      "# c\n[a]\nx = 1.5 # trailing\ny = [1, 2, 3,]\nname = \"f#g\"\nflag = true\n[b]\nx = -2e-3\n");
  EXPECT_DOUBLE_EQ(p.scalar("a.x"), 1.5);
  EXPECT_EQ(p.vec("a.y"), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(p.str("a.name"), "f#g");
  EXPECT_DOUBLE_EQ(p.scalar("a.flag"), 1.0);
  EXPECT_DOUBLE_EQ(p.scalar("b.x"), -2e-3);
}

TEST(Params, MalformedInputNamesTheLine) {
  try {
    Params::parse("[a]\nx = 1\ny = oops\n", "f.toml");
    FAIL() << "expected ParamError";
  } catch (const ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("f.toml:3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Params::parse("x = 1\n"), ParamError);            // outside a section
  EXPECT_THROW(Params::parse("[a]\nx = 1\nx = 2\n"), ParamError);  // duplicate
  EXPECT_THROW(Params::parse("[a]\nx = [1, 2\n"), ParamError);    // unclosed array
}

TEST(Params, OverridesAssignAndScaleAndRejectUnknownKeys) {
  Params p = Params::parse("[a]\nk = [1, 2]\ns = 3\n");
  p.apply_override("a.k=*1.5");
  EXPECT_EQ(p.vec("a.k"), (std::vector<double>{1.5, 3.0}));
  p.apply_override("a.s = 7");
  EXPECT_DOUBLE_EQ(p.scalar("a.s"), 7.0);
  EXPECT_THROW(p.apply_override("a.nope=1"), ParamError);
  EXPECT_THROW(p.apply_override("a.s=abc"), ParamError);
  EXPECT_THROW(p.apply_override("a.s"), ParamError);
  EXPECT_DOUBLE_EQ(p.scalar("a.s"), 7.0);  // a failed override leaves the value intact
}

TEST(Params, WrongShapeIsAnError) {
  const Params p = Params::parse("[a]\nk = [1, 2]\ns = \"x\"\n");
  EXPECT_THROW(p.scalar("a.k"), ParamError);
  EXPECT_THROW(p.vec("a.s"), ParamError);
  EXPECT_THROW(p.scalar("a.missing"), ParamError);
}
