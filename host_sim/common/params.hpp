// Reads params/exo_digit.toml, the one source of truth for model parameters (host side).
//
// The file is a TOML subset (see its header): [section], key = number | [numbers] | "string".
// Values are addressed as "section.key". Run-time overrides for mismatch studies:
//   set("plant.k_scale", "1.2")       assigns a value (every element of an array)
//   set("finger.joint_stiffness_nm_per_rad", "*1.2")  scales every element
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace exo {

class ParamError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Params {
 public:
  // Throws ParamError naming file and line for anything outside the subset.
  static Params load(const std::string& path);
  static Params parse(const std::string& text, const std::string& origin = "<string>");
  // The checked-in file: $EXO_PARAMS if set, else params/exo_digit.toml found from the
  // source tree this binary was built from.
  static Params load_default();

  bool has(const std::string& name) const;
  double scalar(const std::string& name) const;  // a number (or a one-element array)
  std::vector<double> vec(const std::string& name) const;
  std::string str(const std::string& name) const;
  double scalar_or(const std::string& name, double fallback) const;

  // "name=value" or "name=*factor"; the key must exist. Throws ParamError.
  void apply_override(const std::string& assignment);
  void set(const std::string& name, const std::string& value);

  const std::string& origin() const { return origin_; }
  std::vector<std::string> names() const;

 private:
  struct Value {
    std::vector<double> numbers;
    std::string text;
    bool is_string = false;
    bool is_array = false;
  };
  const Value& get(const std::string& name) const;
  std::map<std::string, Value> values_;
  std::string origin_;
};

}  // namespace exo
