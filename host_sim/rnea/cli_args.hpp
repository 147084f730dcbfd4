// Command line of build/host/rnea (see usage()).
#pragma once

#include <Eigen/Dense>
#include <stdexcept>
#include <string>

#include "model.hpp"

namespace exo::rnea {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CliOptions {
  std::string urdf;
  int soft_digit_m = 0;  // micro joints per segment; 0: --urdf is used
  std::string in, out;
  Eigen::Vector3d gravity{0.0, -9.81, 0.0};
  std::string algo = "serial";
  int threads = 1;
  bool help = false;
};

// Option values, checked; messages name the flag. Shared with refgen.
long parse_int(const std::string& flag, const std::string& text, long lo, long hi);
double parse_positive(const std::string& flag, const std::string& text);
Eigen::Vector3d parse_gravity(const std::string& text);  // "gx,gy,gz"

const char* usage();
CliOptions parse_cli(int argc, char** argv);  // throws UsageError
Model build_model(const CliOptions& options);  // from --urdf or --soft-digit, gravity applied

}  // namespace exo::rnea
