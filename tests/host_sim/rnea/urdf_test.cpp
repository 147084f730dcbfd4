// URDF round trip and clear errors for malformed or unsupported files.
#include <gtest/gtest.h>

#include <sstream>

#include "chains.hpp"
#include "params.hpp"
#include "rnea.hpp"
#include "soft_digit.hpp"
#include "urdf.hpp"

namespace exo::rnea {
namespace {

TEST(RneaUrdf, RoundTripKeepsTheChainAndItsTorques) {
  std::mt19937 rng(21);
  for (int n : {1, 6, 20}) {
    const Model model(testing::random_specs(n, rng));
    std::ostringstream xml;
    write_urdf(model, xml);
    const Model back = load_urdf_string(xml.str());
    ASSERT_EQ(back.nv(), model.nv());
    ASSERT_EQ(back.specs().size(), model.specs().size());
    for (size_t i = 0; i < model.specs().size(); ++i) {
      const JointSpec &a = model.specs()[i], &b = back.specs()[i];
      EXPECT_EQ(a.name, b.name);
      EXPECT_EQ(a.type, b.type);
      EXPECT_LT((a.R - b.R).norm(), 1e-13);
      EXPECT_LT((a.p - b.p).norm(), 1e-15);
      EXPECT_NEAR(a.body.mass_kg, b.body.mass_kg, 1e-15);
      EXPECT_LT((a.body.about_com_kg_m2 - b.body.about_com_kg_m2).norm(), 1e-15);
    }
    const auto k = testing::random_knots(n, 5, rng);
    Eigen::MatrixXd t1, t2;
    rnea_knots(model, Algo::Serial, k.Q, k.V, k.A, t1);
    rnea_knots(back, Algo::Serial, k.Q, k.V, k.A, t2);
    EXPECT_LT(testing::rel_err(t2, t1), 1e-12);
  }
}

TEST(RneaUrdf, SoftDigitExportsAsAPlanarChain) {
  const Model model = soft_digit_model(SoftDigitParams::from(exo::Params::load_default()), {3, 3, 3});
  std::ostringstream xml;
  write_urdf(model, xml, "exo_digit");
  const Model back = load_urdf_string(xml.str());
  EXPECT_EQ(back.nv(), 9);
  EXPECT_TRUE(back.is_planar());
  EXPECT_EQ(back.base_link(), "hand");
}

TEST(RneaUrdf, RpyConventionIsZYX) {
  const Eigen::Vector3d rpy(0.3, -0.7, 1.9);
  const Eigen::Matrix3d R = rpy_to_matrix(rpy);
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(1.9, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(-0.7, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX())).toRotationMatrix();
  EXPECT_LT((R - expected).norm(), 1e-15);
  EXPECT_LT((matrix_to_rpy(R) - rpy).norm(), 1e-14);
}

std::string error_of(const std::string& xml) {
  try {
    load_urdf_string(xml, "bad.urdf");
  } catch (const UrdfError& e) {
    return e.what();
  }
  return "no error";
}

const char* kHead = "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n";

TEST(RneaUrdf, MalformedFilesNameFileLineAndColumn) {
  EXPECT_EQ(error_of("<robot><link name=\"a\">").rfind("bad.urdf:1:1: XML:", 0), 0u) << error_of("<robot><link name=\"a\">");
  const std::string bad_number = std::string(kHead) +
      "<joint name=\"j\" type=\"revolute\">\n<parent link=\"a\"/><child link=\"b\"/>\n"
      "  <origin xyz=\"0 0 zero\"/>\n</joint>\n</robot>\n";
  EXPECT_NE(error_of(bad_number).find("bad.urdf:6:11: attribute 'xyz' holds '0 0 zero'"), std::string::npos)
      << error_of(bad_number);
  const std::string short_axis = std::string(kHead) +
      "<joint name=\"j\" type=\"revolute\">\n<parent link=\"a\"/><child link=\"b\"/>\n"
      "<axis xyz=\"0 1\"/>\n</joint>\n</robot>\n";
  EXPECT_NE(error_of(short_axis).find("bad.urdf:6:7: attribute 'xyz' holds '0 1': expected 3 numbers, got 2"),
            std::string::npos) << error_of(short_axis);
}

TEST(RneaUrdf, UnsupportedStructuresAreRefused) {
  const std::string floating = std::string(kHead) +
      "<joint name=\"j\" type=\"floating\">\n<parent link=\"a\"/><child link=\"b\"/>\n</joint>\n</robot>\n";
  EXPECT_NE(error_of(floating).find(":4:17: joint type 'floating' is not supported"), std::string::npos)
      << error_of(floating);
  const std::string branch = std::string(kHead) + "<link name=\"c\"/>\n"
      "<joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n"
      "<joint name=\"j2\" type=\"fixed\"><parent link=\"a\"/><child link=\"c\"/></joint>\n</robot>\n";
  EXPECT_NE(error_of(branch).find("only serial chains"), std::string::npos) << error_of(branch);
  const std::string unknown = std::string(kHead) +
      "<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"zz\"/></joint>\n</robot>\n";
  EXPECT_NE(error_of(unknown).find("unknown link 'zz'"), std::string::npos);
  const std::string negative = "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"><inertial><mass value=\"-1\"/>"
      "<inertia ixx=\"1\" iyy=\"1\" izz=\"1\"/></inertial></link>"
      "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 1\"/></joint></robot>";
  EXPECT_NE(error_of(negative).find("mass must be >= 0"), std::string::npos) << error_of(negative);
  const std::string unphysical = "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"><inertial><mass value=\"1\"/>"
      "<inertia ixx=\"1\" iyy=\"1\" izz=\"5\"/></inertial></link>"
      "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 1\"/></joint></robot>";
  EXPECT_NE(error_of(unphysical).find("triangle inequality"), std::string::npos) << error_of(unphysical);
  EXPECT_THROW(load_urdf_file("/nonexistent/x.urdf"), UrdfError);
}

}  // namespace
}  // namespace exo::rnea
