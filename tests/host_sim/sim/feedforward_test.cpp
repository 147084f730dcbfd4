// The streamed feed-forward against the plant: held still, the segment torques the RNEA asks
// for, carried to the finger joints by the contact mapping, cancel the plant's gravity.
#include "feedforward.hpp"

#include <gtest/gtest.h>

#include "exo_model.hpp"
#include "finger_dynamics.hpp"

TEST(FeedForward, HoldingStillItCancelsThePlantsGravity) {
  const exo::Params params = exo::Params::load_default();
  exo::sim::FeedForward ff(params);
  const auto model = exo::model::ExoModel::from_params(params);
  const auto body = exo::plant::FingerBody::from_params(params);
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d q : {Eigen::Vector3d(0.3, 0.6, 0.2), Eigen::Vector3d(0.8, 1.2, 0.6)}) {
    const Eigen::Vector3d tau_seg = ff.segment_torques(q, zero, zero);
    // joint torque of segment torques alone: the linear part of actuation_joint_torque
    const Eigen::Vector3d joint = exo::model::actuation_joint_torque(model, q, zero, tau_seg) -
                                  exo::model::actuation_joint_torque(model, q, zero, zero);
    const Eigen::Vector3d gravity = exo::plant::gravity_torque(body, q);
    EXPECT_LT((joint + gravity).norm(), 0.4 * gravity.norm());  // lumped vs distributed masses
  }
}
