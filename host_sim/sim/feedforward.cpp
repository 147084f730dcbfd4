#include "feedforward.hpp"

#include "rnea.hpp"
#include "soft_digit.hpp"

namespace exo::sim {

struct FeedForward::Impl {
  rnea::SegmentSplit split;
  rnea::Model model;
  rnea::Data data;
  Impl(const rnea::SegmentSplit& s, rnea::Model m) : split(s), model(std::move(m)), data(model) {}
};

namespace {

std::unique_ptr<FeedForward::Impl> make_impl(const Params& params) {
  const int m = int(params.scalar("rnea.micro_joints_per_segment"));
  const rnea::SegmentSplit split{m, m, m};
  rnea::Model model = rnea::soft_digit_model(rnea::SoftDigitParams::from(params), split);
  // plant base frame: x along the finger, y towards flexion; the RNEA chain flexes towards -y
  const auto g = params.vec("plant.gravity_base_m_per_s2");
  model.gravity = Eigen::Vector3d(g.at(0), -g.at(1), 0.0);
  return std::make_unique<FeedForward::Impl>(split, std::move(model));
}

}  // namespace

FeedForward::FeedForward(const Params& params) : impl_(make_impl(params)) {}
FeedForward::~FeedForward() = default;

Eigen::Vector3d FeedForward::segment_torques(const Eigen::Vector3d& q, const Eigen::Vector3d& qd,
                                             const Eigen::Vector3d& qdd) {
  const auto& s = impl_->split;
  const Eigen::VectorXd& tau =
      rnea::rnea(impl_->model, impl_->data, rnea::micro_from_segments(q, s), rnea::micro_from_segments(qd, s),
                 rnea::micro_from_segments(qdd, s));
  return rnea::segment_torques(tau, s);
}

}  // namespace exo::sim
