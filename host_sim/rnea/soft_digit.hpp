// The soft exo-digit as an n-DOF chain: each of the three soft segments split into micro
// joints under constant curvature (every micro angle = q_s / m_s), each micro link carrying
// 1/m_s of the segment's silicone; after segment s the rigid block s and finger link s are
// welded on (fixed joints). All axes are parallel (flexion about -z, toward the palm at -y),
// so the model takes the planar fast path. Numbers come from params/exo_digit.toml:
// [rnea] (masses, lengths, sections) and [finger] (link half-lengths).
#pragma once

#include <array>

#include "model.hpp"
#include "params.hpp"

namespace exo::rnea {

struct SoftDigitParams {
  std::array<double, 3> segment_length_m, silicone_mass_kg, block_length_m, block_mass_kg,
      finger_link_mass_kg, finger_link_radius_m, finger_half_length_m;
  double section_width_m, section_thickness_m, block_height_m;
  static SoftDigitParams from(const exo::Params& params);
};

using SegmentSplit = std::array<int, 3>;  // micro joints per segment
SegmentSplit split_evenly(int total_joints);  // total >= 3; the remainder to the first segments

Model soft_digit_model(const SoftDigitParams& p, const SegmentSplit& micro);

// Micro-joint coordinates of segment coordinates (angle, rate or acceleration): x / m_s.
Eigen::VectorXd micro_from_segments(const Eigen::Vector3d& segments, const SegmentSplit& micro);
// Virtual work: Q_s = sum_j tau_j d(theta_j)/d(q_s) = sum over segment s of tau_j / m_s.
Eigen::Vector3d segment_torques(const Eigen::VectorXd& tau, const SegmentSplit& micro);

}  // namespace exo::rnea
