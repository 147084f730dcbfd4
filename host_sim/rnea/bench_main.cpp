// build/bench/rnea_bench: timing driver for `make bench` (tools/rnea/bench.py runs it).
//   rnea_bench export-digit N OUT.urdf
//       the soft exo-digit with N micro joints (split evenly over the segments) as URDF
//   rnea_bench export-chain URDF OUT.txt
//       the chain with fixed joints merged, one line per moving joint, for tools/rnea/pin_bench
//   rnea_bench time URDF PT REPS ALGOS THREADS (KNOTS.f64 | random:SEED) [TAU_OUT.f64]
//       ALGOS, THREADS: comma lists. Knots: raw little-endian doubles, Q then V then A, each
//       n x PT column-major. Prints one JSON object per (algo, threads): the median and the
//       minimum of REPS timed runs after one warm-up run, seconds for all PT knots.
//   rnea_bench latency URDF ALGO CALLS REPS
//       one knot at a time (Data reused, as a controller would): median seconds per call.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "params.hpp"
#include "rnea.hpp"
#include "soft_digit.hpp"
#include "urdf.hpp"

namespace {

using namespace exo::rnea;
using Clock = std::chrono::steady_clock;

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) out.push_back(item);
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct KnotMatrices {
  Eigen::MatrixXd Q, V, A;
};

KnotMatrices load_knots(const std::string& source, int n, int pt) {
  KnotMatrices k{Eigen::MatrixXd(n, pt), Eigen::MatrixXd(n, pt), Eigen::MatrixXd(n, pt)};
  if (source.rfind("random:", 0) == 0) {
    std::mt19937_64 rng(std::stoull(source.substr(7)));
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (auto* m : {&k.Q, &k.V, &k.A})
      for (Eigen::Index i = 0; i < m->size(); ++i) m->data()[i] = u(rng);
    return k;
  }
  std::ifstream in(source, std::ios::binary);
  for (auto* m : {&k.Q, &k.V, &k.A})
    in.read(reinterpret_cast<char*>(m->data()), static_cast<std::streamsize>(m->size() * sizeof(double)));
  if (!in) throw std::runtime_error(source + ": expected 3 x " + std::to_string(n) + " x " + std::to_string(pt) + " doubles");
  return k;
}

int time_algos(char** argv, int argc) {
  const Model model = load_urdf_file(argv[2]);
  const int pt = std::stoi(argv[3]), reps = std::stoi(argv[4]);
  const KnotMatrices k = load_knots(argv[7], model.nv(), pt);
  Eigen::MatrixXd tau;
  for (const std::string& name : split(argv[5]))
    for (const std::string& th : split(argv[6])) {
      const Algo algo = algo_from_name(name);
      const int threads = std::stoi(th);
      rnea_knots(model, algo, k.Q, k.V, k.A, tau, threads);  // warm-up (allocations, caches)
      std::vector<double> runs;
      for (int r = 0; r < reps; ++r) {
        const auto t0 = Clock::now();
        rnea_knots(model, algo, k.Q, k.V, k.A, tau, threads);
        runs.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
      }
      std::printf("{\"n\": %d, \"pt\": %d, \"algo\": \"%s\", \"threads\": %d, \"seconds\": %.9g, "
                  "\"seconds_min\": %.9g, \"runs\": %d}\n",
                  model.nv(), pt, name.c_str(), threads, median(runs),
                  *std::min_element(runs.begin(), runs.end()), reps);
      std::fflush(stdout);
      if (argc > 8 && name == "serial" && threads == 1) {
        std::ofstream out(argv[8], std::ios::binary);
        out.write(reinterpret_cast<const char*>(tau.data()), static_cast<std::streamsize>(tau.size() * sizeof(double)));
      }
    }
  return 0;
}

// type R(9) p(3) axis(3) mass com(3) Icom(xx xy xz yy yz zz), per moving joint.
int export_chain(const char* urdf, const char* path) {
  const Model model = load_urdf_file(urdf);
  std::FILE* out = std::fopen(path, "w");
  if (!out) throw std::runtime_error(std::string(path) + ": cannot write");
  for (const KernelJoint& k : model.kernel()) {
    const bool revolute = k.type == JointType::Revolute;
    std::fprintf(out, "%d", revolute ? 0 : 1);
    for (int e = 0; e < 9; ++e) std::fprintf(out, " %.17g", revolute ? k.A.m[e] + k.B.m[e] : k.A.m[e]);
    const double m = k.mass;
    const V3<double> c = m > 0 ? V3<double>{k.h.x / m, k.h.y / m, k.h.z / m} : V3<double>{0, 0, 0};
    const double cc = dot(c, c);
    const double cv[3] = {c.x, c.y, c.z};
    double I[9];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) I[3 * i + j] = k.Ibar.m[3 * i + j] - m * ((i == j ? cc : 0.0) - cv[i] * cv[j]);
    std::fprintf(out, " %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g", k.p.x, k.p.y, k.p.z, k.axis.x,
                 k.axis.y, k.axis.z, m, c.x, c.y, c.z);
    std::fprintf(out, " %.17g %.17g %.17g %.17g %.17g %.17g\n", I[0], I[1], I[2], I[4], I[5], I[8]);
  }
  std::fclose(out);
  return 0;
}

int latency(char** argv) {
  const Model model = load_urdf_file(argv[2]);
  const Algo algo = algo_from_name(argv[3]);
  const int calls = std::stoi(argv[4]), reps = std::stoi(argv[5]);
  const KnotMatrices k = load_knots("random:7", model.nv(), calls);
  Data data(model);
  std::vector<double> runs;
  double sink = 0.0;
  for (int r = 0; r <= reps; ++r) {
    const auto t0 = Clock::now();
    for (int c = 0; c < calls; ++c) {
      const Eigen::VectorXd& tau = algo == Algo::Planar ? rnea_planar(model, data, k.Q.col(c), k.V.col(c), k.A.col(c))
                                                        : rnea(model, data, k.Q.col(c), k.V.col(c), k.A.col(c));
      sink += tau[0];
    }
    if (r > 0) runs.push_back(std::chrono::duration<double>(Clock::now() - t0).count() / calls);
  }
  std::printf("{\"n\": %d, \"pt\": 1, \"algo\": \"%s\", \"threads\": 1, \"seconds\": %.9g, "
              "\"seconds_min\": %.9g, \"runs\": %d, \"calls_per_run\": %d, \"check\": %.3g}\n",
              model.nv(), argv[3], median(runs), *std::min_element(runs.begin(), runs.end()), reps, calls,
              sink);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string mode = argc > 1 ? argv[1] : "";
    if (mode == "export-digit" && argc == 4) {
      const Model m = soft_digit_model(SoftDigitParams::from(exo::Params::load_default()), split_evenly(std::stoi(argv[2])));
      write_urdf_file(m, argv[3], "exo_digit");
      return 0;
    }
    if (mode == "export-chain" && argc == 4) return export_chain(argv[2], argv[3]);
    if (mode == "time" && argc >= 8) return time_algos(argv, argc);
    if (mode == "latency" && argc == 6) return latency(argv);
    std::cerr << "usage: see the head of host_sim/rnea/bench_main.cpp\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "rnea_bench: error: " << e.what() << "\n";
    return 2;
  }
}
