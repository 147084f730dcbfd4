// Pinocchio's RNEA timed on the chains of `make bench` (tools/rnea/bench.py builds this
// against the headers of the PyPI `pin` wheel; benchmark only, never part of `make test`).
//   pin_bench CHAIN.txt PT REPS THREADS KNOTS.f64 TAU_OUT.f64
// CHAIN.txt (written by rnea_bench export-chain): one line per moving joint:
//   type R(9, row-major) p(3) axis(3) mass com(3) Icom(xx xy xz yy yz zz)
// with fixed joints already merged, so both libraries see the same bodies. Prints one JSON
// object: median and minimum seconds for all PT knots over REPS runs after one warm-up.
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <thread>
#include <vector>

namespace pin = pinocchio;

pin::Model read_chain(const char* path) {
  std::ifstream in(path);
  pin::Model model;
  pin::JointIndex parent = 0;
  int type;
  int index = 0;
  while (in >> type) {
    Eigen::Matrix3d R;
    Eigen::Vector3d p, axis, com;
    double mass, xx, xy, xz, yy, yz, zz;
    for (int i = 0; i < 9; ++i) in >> R(i / 3, i % 3);
    in >> p.x() >> p.y() >> p.z() >> axis.x() >> axis.y() >> axis.z() >> mass >> com.x() >> com.y() >> com.z() >> xx >> xy >> xz >> yy >> yz >> zz;
    Eigen::Matrix3d I;
    I << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    const pin::SE3 placement(R, p);
    const std::string name = "j" + std::to_string(index++);
    if (type == 0)
      parent = model.addJoint(parent, pin::JointModelRevoluteUnaligned(axis), placement, name);
    else
      parent = model.addJoint(parent, pin::JointModelPrismaticUnaligned(axis), placement, name);
    model.appendBodyToJoint(parent, pin::Inertia(mass, com, I), pin::SE3::Identity());
  }
  return model;
}

int main(int argc, char** argv) {
  if (argc != 7) {
    std::cerr << "usage: pin_bench CHAIN.txt PT REPS THREADS KNOTS.f64 TAU_OUT.f64\n";
    return 2;
  }
  pin::Model model = read_chain(argv[1]);
  model.gravity.linear(Eigen::Vector3d(0, -9.81, 0));
  const int n = model.nv, pt = std::stoi(argv[2]), reps = std::stoi(argv[3]), threads = std::stoi(argv[4]);
  Eigen::MatrixXd Q(n, pt), V(n, pt), A(n, pt), T(n, pt);
  std::ifstream kin(argv[5], std::ios::binary);
  for (auto* m : {&Q, &V, &A}) kin.read(reinterpret_cast<char*>(m->data()), m->size() * sizeof(double));
  if (!kin) {
    std::cerr << "pin_bench: short knot file\n";
    return 2;
  }
  std::vector<pin::Data> datas;
  for (int t = 0; t < threads; ++t) datas.emplace_back(model);
  auto run = [&]() {
    auto part = [&](int t) {
      for (int k = pt * t / threads; k < pt * (t + 1) / threads; ++k)
        T.col(k) = pin::rnea(model, datas[t], Q.col(k), V.col(k), A.col(k));
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(part, t);
    part(0);
    for (auto& th : pool) th.join();
  };
  run();
  std::vector<double> runs;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    run();
    runs.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::ofstream tout(argv[6], std::ios::binary);
  tout.write(reinterpret_cast<const char*>(T.data()), T.size() * sizeof(double));
  std::sort(runs.begin(), runs.end());
  std::printf("{\"n\": %d, \"pt\": %d, \"threads\": %d, \"seconds\": %.9g, \"seconds_min\": %.9g, \"runs\": %d}\n", n, pt,
              threads, runs[runs.size() / 2], runs[0], reps);
  return 0;
}
