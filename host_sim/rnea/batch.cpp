// Many knots at once: kLanes knots per SIMD instruction (Lanes<kLanes>), the remainder one by
// one. Knots arrive as matrix columns; each tile of kLanes columns is transposed into
// joint-major lanes so that every load in the kernel is one contiguous vector.
#include <vector>

#include "rnea.hpp"

namespace exo::rnea {
namespace {

constexpr int kLanes = 8;
using Pack = Lanes<kLanes>;

struct Tile {
  std::vector<Pack> q, qd, qdd, tau;
  explicit Tile(int n) : q(n), qd(n), qdd(n), tau(n) {}
  void load(const Eigen::MatrixXd& Q, const Eigen::MatrixXd& V, const Eigen::MatrixXd& A, int k0) {
    const int n = static_cast<int>(q.size());
    for (int l = 0; l < kLanes; ++l) {
      const double* qc = Q.col(k0 + l).data();
      const double* vc = V.col(k0 + l).data();
      const double* ac = A.col(k0 + l).data();
      for (int i = 0; i < n; ++i) {
        q[i][l] = qc[i];
        qd[i][l] = vc[i];
        qdd[i][l] = ac[i];
      }
    }
  }
  void store(Eigen::MatrixXd& Tau, int k0) const {
    const int n = static_cast<int>(q.size());
    for (int l = 0; l < kLanes; ++l) {
      double* tc = Tau.col(k0 + l).data();
      for (int i = 0; i < n; ++i) tc[i] = tau[i][l];
    }
  }
};

}  // namespace

void rnea_batch_range(const Model& model, bool planar, const Eigen::MatrixXd& Q,
                      const Eigen::MatrixXd& V, const Eigen::MatrixXd& A, Eigen::MatrixXd& Tau,
                      int first, int last) {
  const int n = model.nv();
  Tile tile(n);
  SerialScratch<Pack> serial_ws;
  PlanarScratch<Pack> planar_ws;
  if (planar)
    planar_ws.resize(n);
  else
    serial_ws.resize(n);
  int k = first;
  for (; k + kLanes <= last; k += kLanes) {
    tile.load(Q, V, A, k);
    if (planar)
      rnea_planar_kernel<Pack>(*model.planar(), model.gravity, planar_ws, tile.q.data(),
                               tile.qd.data(), tile.qdd.data(), tile.tau.data());
    else
      rnea_serial_kernel<Pack>(model, serial_ws, tile.q.data(), tile.qd.data(), tile.qdd.data(),
                               tile.tau.data());
    tile.store(Tau, k);
  }
  if (k == last) return;
  Data data(model);
  for (; k < last; ++k) {
    const Eigen::VectorXd q = Q.col(k), v = V.col(k), a = A.col(k);
    Tau.col(k) = planar ? rnea_planar(model, data, q, v, a) : rnea(model, data, q, v, a);
  }
}

}  // namespace exo::rnea
