#include "soft_digit.hpp"

#include <string>

namespace exo::rnea {
namespace {

std::array<double, 3> triple(const exo::Params& params, const std::string& key) {
  const std::vector<double> v = params.vec(key);
  if (v.size() != 3) throw ModelError(key + ": expected 3 values (one per segment)");
  return {v[0], v[1], v[2]};
}

Inertia box(double mass, double lx, double ly, double lz, const Eigen::Vector3d& com) {
  Inertia b;
  b.mass_kg = mass;
  b.com_m = com;
  b.about_com_kg_m2 = (mass / 12.0 * Eigen::Vector3d(ly * ly + lz * lz, lx * lx + lz * lz, lx * lx + ly * ly)).asDiagonal();
  return b;
}

// A solid cylinder along x.
Inertia rod(double mass, double radius, double length, const Eigen::Vector3d& com) {
  Inertia b;
  b.mass_kg = mass;
  b.com_m = com;
  const double across = mass * (3 * radius * radius + length * length) / 12.0;
  b.about_com_kg_m2 = Eigen::Vector3d(mass * radius * radius / 2.0, across, across).asDiagonal();
  return b;
}

JointSpec fixed(const std::string& name, const Eigen::Vector3d& p, const Inertia& body) {
  JointSpec j;
  j.name = name;
  j.type = JointType::Fixed;
  j.p = p;
  j.link = name + "_link";
  j.body = body;
  return j;
}

}  // namespace

SoftDigitParams SoftDigitParams::from(const exo::Params& params) {
  SoftDigitParams p;
  p.segment_length_m = triple(params, "exo.soft_length_m");  // the exo-digit geometry, one source
  p.silicone_mass_kg = triple(params, "rnea.silicone_mass_kg");
  p.block_length_m = triple(params, "rnea.block_length_m");
  p.block_mass_kg = triple(params, "rnea.block_mass_kg");
  p.finger_link_mass_kg = triple(params, "rnea.finger_link_mass_kg");
  p.finger_link_radius_m = triple(params, "rnea.finger_link_radius_m");
  p.finger_half_length_m = triple(params, "finger.link_half_length_m");
  const std::vector<double> section = params.vec("rnea.soft_section_m");
  if (section.size() != 2) throw ModelError("rnea.soft_section_m: expected [width, thickness]");
  p.section_width_m = section[0];
  p.section_thickness_m = section[1];
  p.block_height_m = params.scalar("rnea.block_height_m");
  return p;
}

SegmentSplit split_evenly(int total) {
  if (total < 3) throw ModelError("the soft digit needs at least 3 micro joints (one per segment)");
  SegmentSplit s;
  for (int i = 0; i < 3; ++i) s[i] = total / 3 + (i < total % 3 ? 1 : 0);
  return s;
}

Model soft_digit_model(const SoftDigitParams& p, const SegmentSplit& micro) {
  std::vector<JointSpec> chain;
  double carried = 0.0;  // length from the last joint frame to the next joint, along x
  for (int s = 0; s < 3; ++s) {
    if (micro[s] < 1) throw ModelError("every segment needs at least one micro joint");
    const double step = p.segment_length_m[s] / micro[s];
    const double mass = p.silicone_mass_kg[s] / micro[s];
    for (int j = 0; j < micro[s]; ++j) {
      JointSpec m;
      m.name = "seg" + std::to_string(s + 1) + "_j" + std::to_string(j);
      m.type = JointType::Revolute;
      m.axis = -Eigen::Vector3d::UnitZ();
      m.p = Eigen::Vector3d(carried, 0, 0);
      m.link = m.name + "_link";
      m.body = box(mass, step, p.section_thickness_m, p.section_width_m, {step / 2, 0, 0});
      chain.push_back(m);
      carried = step;
    }
    const double lb = p.block_length_m[s];
    const std::string id = std::to_string(s + 1);
    chain.push_back(fixed("block" + id, {carried, 0, 0},
                          box(p.block_mass_kg[s], lb, p.block_height_m, p.section_width_m, {lb / 2, 0, 0})));
    // The phalanx lies under the block, its axis one radius below the exo's underside.
    const double half = p.finger_half_length_m[s], r = p.finger_link_radius_m[s];
    chain.push_back(fixed("finger" + id, {0, 0, 0},
                          rod(p.finger_link_mass_kg[s], r, 2 * half, {half, -p.section_thickness_m / 2 - r, 0})));
    carried = lb;
  }
  return Model(chain, "hand");
}

Eigen::VectorXd micro_from_segments(const Eigen::Vector3d& segments, const SegmentSplit& micro) {
  Eigen::VectorXd out(micro[0] + micro[1] + micro[2]);
  int i = 0;
  for (int s = 0; s < 3; ++s)
    for (int j = 0; j < micro[s]; ++j) out[i++] = segments[s] / micro[s];
  return out;
}

Eigen::Vector3d segment_torques(const Eigen::VectorXd& tau, const SegmentSplit& micro) {
  if (tau.size() != micro[0] + micro[1] + micro[2])
    throw ModelError("segment_torques: tau does not match the segment split");
  Eigen::Vector3d q = Eigen::Vector3d::Zero();
  int i = 0;
  for (int s = 0; s < 3; ++s)
    for (int j = 0; j < micro[s]; ++j) q[s] += tau[i++] / micro[s];
  return q;
}

}  // namespace exo::rnea
