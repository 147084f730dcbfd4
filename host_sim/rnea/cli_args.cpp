#include "cli_args.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "params.hpp"
#include "rnea.hpp"
#include "soft_digit.hpp"
#include "urdf.hpp"

namespace exo::rnea {

long parse_int(const std::string& flag, const std::string& text, long lo, long hi) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end || errno || v < lo || v > hi)
    throw UsageError(flag + " expects an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                     "], got '" + text + "'");
  return v;
}

double parse_positive(const std::string& flag, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end || !(v > 0) || !std::isfinite(v))
    throw UsageError(flag + " expects a positive number, got '" + text + "'");
  return v;
}

Eigen::Vector3d parse_gravity(const std::string& text) {
  std::istringstream in(text);
  Eigen::Vector3d g;
  std::string part;
  for (int i = 0; i < 3; ++i) {
    if (!std::getline(in, part, ',')) throw UsageError("--gravity expects gx,gy,gz, got '" + text + "'");
    char* end = nullptr;
    g[i] = std::strtod(part.c_str(), &end);
    if (part.empty() || *end || !std::isfinite(g[i]))
      throw UsageError("--gravity expects three finite numbers gx,gy,gz, got '" + text + "'");
  }
  if (std::getline(in, part)) throw UsageError("--gravity expects exactly three numbers, got '" + text + "'");
  return g;
}

const char* usage() {
  return "usage: rnea (--urdf FILE | --soft-digit M) --in knots.csv --out tau.csv\n"
         "            [--gravity gx,gy,gz] [--algo serial|scan|batch|planar|mpi] [--threads N]\n"
         "  knots.csv: a header row, then rows q1..qn,qd1..qdn,qdd1..qddn (SI units; n = the\n"
         "  moving joints from the root, fixed joints excluded). tau.csv: header tau1..taun,\n"
         "  one row per knot. --soft-digit M: the exo-digit with M micro joints per segment\n"
         "  (params/exo_digit.toml [rnea]). Default gravity 0,-9.81,0 m/s^2 in the base frame.\n"
         "  --algo mpi: run under mpirun; knots are split across ranks.\n";
}

CliOptions parse_cli(int argc, char** argv) {
  CliOptions o;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      o.help = true;
      return o;
    }
    if (i + 1 >= argc) throw UsageError("missing value after " + flag);
    const std::string value = argv[++i];
    if (flag == "--urdf") o.urdf = value;
    else if (flag == "--soft-digit") o.soft_digit_m = static_cast<int>(parse_int(flag, value, 1, 1000000));
    else if (flag == "--in") o.in = value;
    else if (flag == "--out") o.out = value;
    else if (flag == "--gravity") o.gravity = parse_gravity(value);
    else if (flag == "--algo") o.algo = value;
    else if (flag == "--threads") o.threads = static_cast<int>(parse_int(flag, value, 1, 1024));
    else throw UsageError("unknown option " + flag);
  }
  if (o.urdf.empty() == (o.soft_digit_m == 0)) throw UsageError("give exactly one of --urdf FILE, --soft-digit M");
  if (o.in.empty() || o.out.empty()) throw UsageError("--in and --out are required");
  if (o.algo != "mpi") algo_from_name(o.algo);  // validates the name
  return o;
}

Model build_model(const CliOptions& o) {
  Model model = o.urdf.empty()
                    ? soft_digit_model(SoftDigitParams::from(exo::Params::load_default()),
                                       {o.soft_digit_m, o.soft_digit_m, o.soft_digit_m})
                    : load_urdf_file(o.urdf);
  model.gravity = o.gravity;
  return model;
}

}  // namespace exo::rnea
