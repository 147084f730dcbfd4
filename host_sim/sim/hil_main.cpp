// build/host/hil: the exo-digit firmware (build/native/exo) in closed loop on the simulated
// finger, lock-stepped; prints the RMSE table and writes telemetry.csv and summary.json.
#include <sys/stat.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>

#include "report.hpp"
#include "session.hpp"

namespace {

const char* kUsage =
    "usage: hil [options]\n"
    "  --traj paper|FILE.csv   reference (paper: Alam et al. 2023 Sec. 5.3, mirrored)\n"
    "  --duration S            seconds of the trajectory (default: all of it)\n"
    "  --seed N                sensor noise, offsets and drift (default 1)\n"
    "  --law paper|exact       control law sent to the firmware (default: parameter file)\n"
    "  --feedforward on|off    RNEA feed-forward (default: parameter file)\n"
    "  --set name=value        world parameter override (name=*factor scales), repeatable\n"
    "  --console LINE          console line sent to the firmware before the run ($name=value)\n"
    "  --fault kind[:dev]@t    inject a fault at t s of virtual time, repeatable; kinds:\n"
    "                          unplug nack bus_low freeze mprls_integrity leak supply_loss\n"
    "  --realtime X            pace virtual time at X times real time (default: flat out)\n"
    "  --lead-in S             rest -> start pose before the trajectory (default 2)\n"
    "  --start-at S            the PC's first line ($zero) not before S s of virtual time\n"
    "  --run-at S              $run not before S s of virtual time (default 0: once primed)\n"
    "  --accel-cal on|off      the accelerometer calibration sweep before the run (default on)\n"
    "  --pty-link PATH         expose the firmware's UART as a pty, symlinked at PATH\n"
    "  --firmware PATH         native firmware (default: build/native/exo beside this binary)\n"
    "  --out DIR               output directory (default build/hil/run)\n"
    "  --quiet                 no table\n";

[[noreturn]] void usage_error(const std::string& msg) {
  std::cerr << "hil: " << msg << "\n" << kUsage;
  std::exit(2);
}

double number(const std::string& opt, const std::string& v) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !std::isfinite(x)) usage_error(opt + " needs a number, got '" + v + "'");
  return x;
}

int on_off(const std::string& opt, const std::string& v, const char* zero, const char* one) {
  if (v == zero) return 0;
  if (v == one) return 1;
  usage_error(opt + " takes " + zero + " or " + one + ", got '" + v + "'");
}

std::string self_dir() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  buf[n] = '\0';
  std::string p(buf);
  return p.substr(0, p.rfind('/'));
}

void make_dirs(const std::string& path) {
  for (size_t i = 1; i <= path.size(); ++i)
    if (i == path.size() || path[i] == '/') ::mkdir(path.substr(0, i).c_str(), 0755);
  struct stat st{};
  if (::stat(path.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) usage_error("cannot create " + path);
}

}  // namespace

int main(int argc, char** argv) {
  exo::sim::RunOptions opt;
  opt.firmware = self_dir() + "/../native/exo";
  opt.out_dir = "build/hil/run";
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage_error(a + " needs a value");
      return argv[++i];
    };
    if (a == "--traj") opt.trajectory = value();
    else if (a == "--duration") opt.duration_s = number(a, value());
    else if (a == "--seed") opt.seed = uint64_t(number(a, value()));
    else if (a == "--law") opt.law = on_off(a, value(), "paper", "exact");
    else if (a == "--feedforward") opt.feedforward = on_off(a, value(), "off", "on");
    else if (a == "--set") opt.sets.push_back(value());
    else if (a == "--console") opt.console.push_back(value());
    else if (a == "--fault") {
      try {
        opt.faults.push_back(exo::sim::parse_fault(value()));
      } catch (const exo::sim::FaultError& e) {
        usage_error(e.what());
      }
    } else if (a == "--realtime") opt.realtime = number(a, value());
    else if (a == "--lead-in") opt.lead_in_s = number(a, value());
    else if (a == "--run-at") opt.run_at_s = number(a, value());
    else if (a == "--start-at") opt.start_at_s = number(a, value());
    else if (a == "--accel-cal") opt.accel_cal = on_off(a, value(), "off", "on") == 1;
    else if (a == "--pty-link") opt.pty_link = value();
    else if (a == "--firmware") opt.firmware = value();
    else if (a == "--out") opt.out_dir = value();
    else if (a == "--quiet") quiet = true;
    else if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else usage_error("unknown option " + a);
  }
  if (opt.duration_s < 0.0 || opt.realtime < 0.0 || opt.lead_in_s < 0.0 || opt.run_at_s < 0.0 ||
      opt.start_at_s < 0.0)
    usage_error("--duration, --realtime, --lead-in, --start-at and --run-at must be >= 0");
  try {
    exo::Params params = exo::Params::load_default();
    for (const std::string& s : opt.sets) params.apply_override(s);  // fail before starting anything
    make_dirs(opt.out_dir);
    const exo::sim::RunResult r = exo::sim::run_session(opt, exo::Params::load_default());
    const exo::sim::Rmse e = exo::sim::compute_rmse(r);
    exo::sim::write_telemetry_csv(r, opt.out_dir + "/telemetry.csv");
    exo::sim::write_summary_json(r, e, opt.out_dir + "/summary.json");
    std::ofstream console(opt.out_dir + "/console.log");
    for (const std::string& line : r.console) console << line << "\n";
    if (!quiet) exo::sim::print_table(r, e, std::cout);
    std::cout << "wrote " << opt.out_dir << "/summary.json, telemetry.csv, console.log\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "hil: " << e.what() << "\n";
    return 1;
  }
}
