#include "knots_csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace exo::rnea {
namespace {

struct Field {
  std::string text;
  int col;  // 1-based column of its first character
};

std::vector<Field> split(const std::string& line) {
  std::vector<Field> out;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    const size_t end = comma == std::string::npos ? line.size() : comma;
    size_t b = start, e = end;
    while (b < e && (line[b] == ' ' || line[b] == '\t')) ++b;
    while (e > b && (line[e - 1] == ' ' || line[e - 1] == '\t' || line[e - 1] == '\r')) --e;
    out.push_back({line.substr(b, e - b), static_cast<int>(b) + 1});
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

bool blank(const std::string& line) { return line.find_first_not_of(" \t\r") == std::string::npos; }

[[noreturn]] void fail(const std::string& origin, int line, int col, const std::string& msg) {
  throw CsvError(origin + ":" + std::to_string(line) + ":" + std::to_string(col) + ": " + msg);
}

}  // namespace

std::vector<std::string> numbered(const std::string& prefix, int count) {
  std::vector<std::string> out;
  for (int i = 1; i <= count; ++i) out.push_back(prefix + std::to_string(i));
  return out;
}

CsvTable read_csv(const std::string& text, const std::string& origin, int columns) {
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  CsvTable table;
  while (std::getline(in, line)) {
    ++lineno;
    if (!blank(line)) break;
  }
  if (lineno == 0 || blank(line)) fail(origin, 1, 1, "empty file: expected a header row");
  for (const Field& f : split(line)) table.header.push_back(f.text);
  const int width = columns < 0 ? static_cast<int>(table.header.size()) : columns;
  if (static_cast<int>(table.header.size()) != width)
    fail(origin, lineno, 1, "header has " + std::to_string(table.header.size()) + " columns, expected " +
                                std::to_string(width));
  std::vector<double> values;
  int rows = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (blank(line)) continue;
    const std::vector<Field> fields = split(line);
    for (int c = 0; c < static_cast<int>(fields.size()); ++c) {
      const Field& f = fields[c];
      if (c >= width)
        fail(origin, lineno, f.col, "too many columns: expected " + std::to_string(width));
      char* end = nullptr;
      errno = 0;
      const double x = std::strtod(f.text.c_str(), &end);
      if (f.text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(x))
        fail(origin, lineno, f.col, "column " + std::to_string(c + 1) + " ('" + table.header[c] +
                                        "'): expected a finite number, got '" + f.text + "'");
      values.push_back(x);
    }
    if (static_cast<int>(fields.size()) < width)
      fail(origin, lineno, static_cast<int>(line.size()) + 1,
           "too few columns: " + std::to_string(fields.size()) + " of " + std::to_string(width));
    ++rows;
  }
  table.values = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      values.data(), rows, width);
  return table;
}

CsvTable read_csv_file(const std::string& path, int columns) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CsvError(path + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  return read_csv(text.str(), path, columns);
}

Knots read_knots_file(const std::string& path, int n) {
  const CsvTable t = read_csv_file(path, 3 * n);
  Knots k;
  k.Q = t.values.leftCols(n).transpose();
  k.V = t.values.middleCols(n, n).transpose();
  k.A = t.values.rightCols(n).transpose();
  return k;
}

void write_csv_file(const std::string& path, const std::vector<std::string>& header,
                    const Eigen::MatrixXd& rows) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw CsvError(path + ": cannot write");
    for (size_t c = 0; c < header.size(); ++c) out << (c ? "," : "") << header[c];
    out << "\n";
    char buf[32];
    for (Eigen::Index r = 0; r < rows.rows(); ++r) {
      for (Eigen::Index c = 0; c < rows.cols(); ++c) {
        std::snprintf(buf, sizeof buf, "%.17g", rows(r, c));
        out << (c ? "," : "") << buf;
      }
      out << "\n";
    }
    if (!out) throw CsvError(path + ": write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw CsvError(path + ": cannot replace");
}

}  // namespace exo::rnea
