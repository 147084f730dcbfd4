// The RNEA feed-forward streamed with every knot, as the PC computes it at the bench: inverse
// dynamics of the soft exo-digit chain carrying the finger (host_sim/rnea, the soft-digit model
// of [rnea]) at (q_d, qd_d, qdd_d), mapped to the three segments by virtual work,
// Q_s = sum_j tau_j d(theta_j)/d(q_s). Gravity is the plant's, turned into the RNEA frame.
#pragma once

#include <Eigen/Dense>
#include <memory>

#include "params.hpp"

namespace exo::sim {

class FeedForward {
 public:
  explicit FeedForward(const Params& params);
  ~FeedForward();
  Eigen::Vector3d segment_torques(const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                                  const Eigen::Vector3d& qdd);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace exo::sim
