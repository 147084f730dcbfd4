// A three-element parameter (one value per joint or chamber) as an Eigen vector.
#pragma once

#include <Eigen/Dense>
#include <stdexcept>
#include <string>

#include "params.hpp"

namespace exo::plant {

inline Eigen::Vector3d param_vec3(const Params& p, const std::string& name) {
  const auto v = p.vec(name);
  if (v.size() != 3) throw std::invalid_argument(name + " needs 3 values");
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

}  // namespace exo::plant
