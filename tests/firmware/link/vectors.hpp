// Reads the link's shared test vectors (tests/vectors/*.txt, written by generate.py).
#pragma once

#include <cstdint>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace link_vectors {

inline std::string vector_dir() {
  std::string here = __FILE__;  // .../tests/firmware/link/vectors.hpp
  const auto at = here.rfind("tests/firmware/link/");
  if (at == std::string::npos) throw std::runtime_error("cannot locate tests/vectors from " + here);
  return here.substr(0, at) + "tests/vectors/";
}

// Non-comment lines of a vector file, split on spaces.
inline std::vector<std::vector<std::string>> read(const std::string &name) {
  std::ifstream in(vector_dir() + name);
  if (!in) throw std::runtime_error("cannot open " + vector_dir() + name);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::vector<std::string> row;
    for (std::string f; fields >> f;) row.push_back(f);
    rows.push_back(row);
  }
  return rows;
}

inline std::vector<uint8_t> unhex(const std::string &hex) {
  std::vector<uint8_t> out;
  if (hex == "-") return out;
  for (size_t i = 0; i + 1 < hex.size(); i += 2) out.push_back(uint8_t(std::stoul(hex.substr(i, 2), nullptr, 16)));
  return out;
}

inline std::string tohex(const uint8_t *p, size_t n) {
  static const char *digits = "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < n; ++i) {
    s += digits[p[i] >> 4];
    s += digits[p[i] & 15];
  }
  return s.empty() ? "-" : s;
}

}  // namespace link_vectors
