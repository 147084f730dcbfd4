// Algorithm 2 of Colorado et al. (seeds/000): the chain recurrences of one knot solved by
// Kogge-Stone recursive doubling, ceil(log2 n) doubling steps after one local step, on p
// threads that each own a contiguous block of joints (blocked when p < n).
//
//  1. local: every joint's pose X_i(q_i) and velocity term S_i qd_i;
//  2. velocities: the affine recurrence v_i = X_i v_{i-1} + S_i qd_i is the scan of the
//     elements (X_i, S_i qd_i) under (X2, b2) o (X1, b1) = (X2 X1, X2 b1 + b2); it returns
//     every v_i and every pose in the base frame X_{0,i};
//  3. accelerations: a_i = X_i a_{i-1} + c_i with c_i = S_i qdd_i + v_i x S_i qd_i; with the
//     poses known it is the prefix sum of c_i carried into the base frame, a plain
//     Kogge-Stone sum, then carried back to frame i;
//  4. forces: f_i = f_body,i + X_{i+1}^* f_{i+1} is, likewise, a suffix sum in the base frame.
// The work is O(n log n) against the serial O(n): it pays only with many cores.
#include <atomic>
#include <thread>
#include <vector>

#include "rnea.hpp"

namespace exo::rnea {
namespace {

class SpinBarrier {
 public:
  explicit SpinBarrier(int parties) : parties_(parties) {}
  void wait() {
    if (parties_ == 1) return;
    const int gen = generation_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 == parties_) {
      arrived_.store(0, std::memory_order_relaxed);
      generation_.fetch_add(1, std::memory_order_acq_rel);
      return;
    }
    for (int spins = 0; generation_.load(std::memory_order_acquire) == gen; ++spins)
      if (spins > 2000) std::this_thread::yield();  // the machine may be shared
  }

 private:
  const int parties_;
  std::atomic<int> arrived_{0};
  std::atomic<int> generation_{0};
};

struct Affine {
  Pose<double> pose;  // of the later frame in the earlier one
  Motion<double> b;
};

Affine combine(const Affine& lo, const Affine& hi) {
  return {compose(lo.pose, hi.pose), motion_to_child(hi.pose, lo.b) + hi.b};
}

// Double-buffered arrays for the three scans, shared by the threads.
struct Workspace {
  std::vector<Affine> aff[2];
  std::vector<Motion<double>> mot[2];
  std::vector<Force<double>> frc[2];
  std::vector<Motion<double>> vel;
  explicit Workspace(int n) : vel(n) {
    for (int b = 0; b < 2; ++b) {
      aff[b].resize(n);
      mot[b].resize(n);
      frc[b].resize(n);
    }
  }
};

// Inclusive Kogge-Stone scan of buf[0] over [lo, hi) of this thread; `reverse` scans from the
// tip. Returns the buffer index holding the result.
template <class T, class Op>
int kogge_stone(std::vector<T>* buf, int n, int lo, int hi, bool reverse, SpinBarrier& barrier,
                Op op) {
  int in = 0;
  for (int d = 1; d < n; d *= 2) {
    const std::vector<T>& src = buf[in];
    std::vector<T>& dst = buf[1 - in];
    for (int i = lo; i < hi; ++i) {
      if (!reverse)
        dst[i] = i >= d ? op(src[i - d], src[i]) : src[i];
      else
        dst[i] = i + d < n ? op(src[i], src[i + d]) : src[i];
    }
    barrier.wait();
    in = 1 - in;
  }
  return in;
}

void scan_knot(const Model& model, Workspace& ws, SpinBarrier& barrier, int lo, int hi,
               const double* q, const double* qd, const double* qdd, double* tau) {
  const std::vector<KernelJoint>& joints = model.kernel();
  const int n = model.nv();
  for (int i = lo; i < hi; ++i) {
    const KernelJoint& k = joints[i];
    double sn, cs;
    sincos(q[i], sn, cs);
    Motion<double> b{{0, 0, 0}, {0, 0, 0}};
    add_joint_velocity(k.type == JointType::Revolute, qd[i] * k.axis, b);
    ws.aff[0][i] = {joint_pose(k, q[i], sn, cs), b};
  }
  barrier.wait();
  const int ra = kogge_stone(ws.aff, n, lo, hi, false, barrier, combine);
  const std::vector<Affine>& base = ws.aff[ra];  // pose of each frame in the base, v_i
  for (int i = lo; i < hi; ++i) {
    const KernelJoint& k = joints[i];
    const Motion<double>& v = base[i].b;
    const Motion<double> c =
        joint_acceleration(k.type == JointType::Revolute, k.axis, qdd[i], qd[i] * k.axis, v);
    ws.vel[i] = v;
    ws.mot[0][i] = motion_to_parent(base[i].pose, c);
  }
  barrier.wait();
  const int rm = kogge_stone(ws.mot, n, lo, hi, false, barrier,
                             [](const Motion<double>& x, const Motion<double>& y) { return x + y; });
  const V3<double> g{model.gravity.x(), model.gravity.y(), model.gravity.z()};
  const Motion<double> a0{{0, 0, 0}, {-g.x, -g.y, -g.z}};
  for (int i = lo; i < hi; ++i) {
    const Motion<double> a = motion_to_child(base[i].pose, a0 + ws.mot[rm][i]);
    ws.frc[0][i] = force_to_parent(base[i].pose, body_force(joints[i], ws.vel[i], a));
  }
  barrier.wait();
  const int rf = kogge_stone(ws.frc, n, lo, hi, true, barrier,
                             [](const Force<double>& x, const Force<double>& y) { return x + y; });
  for (int i = lo; i < hi; ++i) {
    const Force<double> f = force_to_child(base[i].pose, ws.frc[rf][i]);
    tau[i] = joints[i].type == JointType::Revolute ? dot(joints[i].axis, f.n) : dot(joints[i].axis, f.f);
  }
  barrier.wait();
}

}  // namespace

void rnea_scan(const Model& model, const Eigen::MatrixXd& Q, const Eigen::MatrixXd& V,
               const Eigen::MatrixXd& A, Eigen::MatrixXd& Tau, int threads) {
  const int n = model.nv();
  if (n == 0) return;
  const int p = std::max(1, std::min(threads, n));
  Workspace ws(n);
  SpinBarrier barrier(p);
  auto worker = [&](int t) {
    const int lo = static_cast<int>(int64_t(n) * t / p), hi = static_cast<int>(int64_t(n) * (t + 1) / p);
    for (Eigen::Index k = 0; k < Q.cols(); ++k)
      scan_knot(model, ws, barrier, lo, hi, Q.col(k).data(), V.col(k).data(), A.col(k).data(),
                Tau.col(k).data());
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < p; ++t) pool.emplace_back(worker, t);
  worker(0);
  for (auto& th : pool) th.join();
}

}  // namespace exo::rnea
