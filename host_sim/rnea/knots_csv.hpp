// Knot files of the CLI: a header row, then one row per knot. Errors name file:line:col.
#pragma once

#include <Eigen/Dense>
#include <stdexcept>
#include <string>
#include <vector>

namespace exo::rnea {

class CsvError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A table of numbers: rows x columns, after a header row of `columns` names.
struct CsvTable {
  std::vector<std::string> header;
  Eigen::MatrixXd values;  // rows x columns
};

// Reads a CSV with a header; every data row must hold exactly `columns` finite numbers
// (columns < 0: as many as the header names). Blank lines are skipped.
CsvTable read_csv(const std::string& text, const std::string& origin, int columns = -1);
CsvTable read_csv_file(const std::string& path, int columns = -1);

// Knots for n joints: rows q1..qn, qd1..qdn, qdd1..qddn; returned as n x pt matrices.
struct Knots {
  Eigen::MatrixXd Q, V, A;
};
Knots read_knots_file(const std::string& path, int n);

// Writes header + rows (each row of `rows` one line, %.17g) to a temporary file renamed onto
// `path`, so a failed write leaves an existing file intact.
void write_csv_file(const std::string& path, const std::vector<std::string>& header,
                    const Eigen::MatrixXd& rows);
std::vector<std::string> numbered(const std::string& prefix, int count);  // prefix1..prefixN

}  // namespace exo::rnea
