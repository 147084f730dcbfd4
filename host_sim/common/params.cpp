#include "params.hpp"

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>

#ifndef EXO_SOURCE_DIR
#define EXO_SOURCE_DIR "."
#endif

namespace exo {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::string strip_comment(const std::string& line) {
  bool in_string = false;
  for (size_t i = 0; i < line.size(); ++i) {
    if (line[i] == '"') in_string = !in_string;
    if (line[i] == '#' && !in_string) return line.substr(0, i);
  }
  return line;
}

bool parse_number(const std::string& token, double& out) {
  const std::string t = trim(token);
  if (t.empty()) return false;
  std::string cleaned;
  for (char c : t)
    if (c != '_') cleaned += c;  // TOML allows 1_000
  char* end = nullptr;
  errno = 0;
  out = std::strtod(cleaned.c_str(), &end);
  return errno == 0 && end && *end == '\0';
}

}  // namespace

Params Params::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ParamError("cannot open parameter file " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path);
}

Params Params::load_default() {
  if (const char* env = std::getenv("EXO_PARAMS")) return load(env);
  return load(std::string(EXO_SOURCE_DIR) + "/params/exo_digit.toml");
}

Params Params::parse(const std::string& text, const std::string& origin) {
  Params p;
  p.origin_ = origin;
  std::istringstream in(text);
  std::string raw, section;
  int lineno = 0;
  auto fail = [&](const std::string& why) {
    throw ParamError(origin + ":" + std::to_string(lineno) + ": " + why);
  };
  while (std::getline(in, raw)) {
    ++lineno;
    const std::string line = trim(strip_comment(raw));
    if (line.empty()) continue;
    if (line.front() == '[') {
      if (line.back() != ']' || line.size() < 3) fail("malformed section header");
      section = trim(line.substr(1, line.size() - 2));
      continue;
    }
    const auto eq = line.find('=');
    if (eq == std::string::npos) fail("expected key = value");
    const std::string key = trim(line.substr(0, eq));
    const std::string rhs = trim(line.substr(eq + 1));
    if (key.empty() || rhs.empty()) fail("expected key = value");
    if (section.empty()) fail("key outside any [section]");
    Value v;
    if (rhs.front() == '"') {
      if (rhs.size() < 2 || rhs.back() != '"') fail("unterminated string");
      v.is_string = true;
      v.text = rhs.substr(1, rhs.size() - 2);
    } else if (rhs.front() == '[') {
      if (rhs.back() != ']') fail("array must close on the same line");
      v.is_array = true;
      std::stringstream items(rhs.substr(1, rhs.size() - 2));
      std::string item;
      while (std::getline(items, item, ',')) {
        if (trim(item).empty()) continue;  // trailing comma
        double x;
        if (!parse_number(item, x)) fail("not a number in array: '" + trim(item) + "'");
        v.numbers.push_back(x);
      }
    } else if (rhs == "true" || rhs == "false") {
      v.numbers.push_back(rhs == "true" ? 1.0 : 0.0);
    } else {
      double x;
      if (!parse_number(rhs, x)) fail("not a number: '" + rhs + "'");
      v.numbers.push_back(x);
    }
    const std::string name = section + "." + key;
    if (p.values_.count(name)) fail("duplicate key " + name);
    p.values_[name] = v;
  }
  return p;
}

const Params::Value& Params::get(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) throw ParamError(origin_ + ": no parameter '" + name + "'");
  return it->second;
}

bool Params::has(const std::string& name) const { return values_.count(name) != 0; }

double Params::scalar(const std::string& name) const {
  const Value& v = get(name);
  if (v.is_string || v.numbers.size() != 1)
    throw ParamError(origin_ + ": parameter '" + name + "' is not a single number");
  return v.numbers[0];
}

double Params::scalar_or(const std::string& name, double fallback) const {
  return has(name) ? scalar(name) : fallback;
}

std::vector<double> Params::vec(const std::string& name) const {
  const Value& v = get(name);
  if (v.is_string) throw ParamError(origin_ + ": parameter '" + name + "' is a string");
  return v.numbers;
}

std::string Params::str(const std::string& name) const {
  const Value& v = get(name);
  if (!v.is_string) throw ParamError(origin_ + ": parameter '" + name + "' is not a string");
  return v.text;
}

void Params::set(const std::string& name, const std::string& value) {
  auto it = values_.find(name);
  if (it == values_.end()) throw ParamError("--set: no parameter '" + name + "'");
  Value& v = it->second;
  const std::string val = trim(value);
  if (v.is_string) {
    v.text = val;
    return;
  }
  const bool scale = !val.empty() && val.front() == '*';
  double x;
  if (!parse_number(scale ? val.substr(1) : val, x))
    throw ParamError("--set " + name + ": not a number: '" + val + "'");
  for (double& n : v.numbers) n = scale ? n * x : x;
}

void Params::apply_override(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos) throw ParamError("--set expects name=value or name=*factor");
  set(trim(assignment.substr(0, eq)), assignment.substr(eq + 1));
}

std::vector<std::string> Params::names() const {
  std::vector<std::string> out;
  for (const auto& kv : values_) out.push_back(kv.first);
  return out;
}

}  // namespace exo
