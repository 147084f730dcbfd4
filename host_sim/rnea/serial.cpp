#include <thread>
#include <vector>

#include "rnea.hpp"

namespace exo::rnea {
namespace {

void check_knot(const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                const Eigen::VectorXd& a) {
  const Eigen::Index n = model.nv();
  if (q.size() != n || v.size() != n || a.size() != n)
    throw ModelError("rnea: q, v, a must have " + std::to_string(n) + " entries");
}

// Runs body(first, last) on `threads` contiguous column ranges of [0, pt).
template <class Body>
void split_columns(int pt, int threads, Body body) {
  threads = std::max(1, std::min(threads, pt));
  if (threads == 1) {
    body(0, pt);
    return;
  }
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t)
    pool.emplace_back(body, static_cast<int>(int64_t(pt) * t / threads),
                      static_cast<int>(int64_t(pt) * (t + 1) / threads));
  body(0, pt / threads);
  for (auto& th : pool) th.join();
}

}  // namespace

Data::Data(const Model& model) : tau(model.nv()) {
  serial.resize(model.nv());
  soa.resize(model.nv());
  planar.resize(model.nv());
}

const Eigen::VectorXd& rnea(const Model& model, Data& data, const Eigen::VectorXd& q,
                            const Eigen::VectorXd& v, const Eigen::VectorXd& a) {
  check_knot(model, q, v, a);
  rnea_soa_kernel(model.soa(), model.gravity, data.soa, q.data(), v.data(), a.data(), data.tau.data());
  return data.tau;
}

const Eigen::VectorXd& rnea_planar(const Model& model, Data& data, const Eigen::VectorXd& q,
                                   const Eigen::VectorXd& v, const Eigen::VectorXd& a) {
  check_knot(model, q, v, a);
  if (!model.is_planar()) throw ModelError("rnea_planar: the joint axes are not all parallel");
  rnea_planar_kernel<double>(*model.planar(), model.gravity, data.planar, q.data(), v.data(),
                             a.data(), data.tau.data());
  return data.tau;
}

Algo algo_from_name(const std::string& name) {
  if (name == "serial") return Algo::Serial;
  if (name == "scan") return Algo::Scan;
  if (name == "batch") return Algo::Batch;
  if (name == "planar") return Algo::Planar;
  throw ModelError("unknown algorithm '" + name + "' (serial, scan, batch, planar)");
}

const char* algo_name(Algo algo) {
  switch (algo) {
    case Algo::Serial: return "serial";
    case Algo::Scan: return "scan";
    case Algo::Batch: return "batch";
    case Algo::Planar: return "planar";
  }
  return "?";
}

void rnea_serial_range(const Model& model, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& V,
                       const Eigen::MatrixXd& A, Eigen::MatrixXd& Tau, int first, int last) {
  SoaScratch ws;
  ws.resize(model.nv());
  for (int k = first; k < last; ++k)
    rnea_soa_kernel(model.soa(), model.gravity, ws, Q.col(k).data(), V.col(k).data(), A.col(k).data(),
                    Tau.col(k).data());
}

void rnea_knots(const Model& model, Algo algo, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& V,
                const Eigen::MatrixXd& A, Eigen::MatrixXd& Tau, int threads) {
  const Eigen::Index n = model.nv();
  if (Q.rows() != n || V.rows() != n || A.rows() != n || V.cols() != Q.cols() ||
      A.cols() != Q.cols())
    throw ModelError("rnea_knots: Q, V, A must all be " + std::to_string(n) + " x pt");
  if (threads < 1) throw ModelError("rnea_knots: threads must be >= 1");
  if (algo == Algo::Planar && !model.is_planar())
    throw ModelError("planar: the joint axes are not all parallel; use serial or batch");
  Tau.resize(n, Q.cols());
  const int pt = static_cast<int>(Q.cols());
  if (pt == 0) return;
  switch (algo) {
    case Algo::Serial:
      split_columns(pt, threads, [&](int f, int l) { rnea_serial_range(model, Q, V, A, Tau, f, l); });
      break;
    case Algo::Batch:
    case Algo::Planar: {
      const bool planar = algo == Algo::Planar;
      split_columns(pt, threads,
                    [&](int f, int l) { rnea_batch_range(model, planar, Q, V, A, Tau, f, l); });
      break;
    }
    case Algo::Scan: rnea_scan(model, Q, V, A, Tau, threads); break;
  }
}

}  // namespace exo::rnea
