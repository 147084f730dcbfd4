// URDF in and out (tinyxml2). Serial chains only: one root link, at most one child joint per
// link; joint types revolute, continuous, prismatic, fixed. Errors name file:line:col.
#pragma once

#include <ostream>
#include <stdexcept>
#include <string>

#include "model.hpp"

namespace exo::rnea {

class UrdfError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

Model load_urdf_file(const std::string& path);
Model load_urdf_string(const std::string& xml, const std::string& origin = "<string>");
// Writes the model's chain (fixed joints included) as URDF. The model has no joint limits:
// revolute and prismatic joints get wide ones (+-1e9), so that other readers (Pinocchio)
// keep one coordinate per revolute joint, which "continuous" would make two.
void write_urdf(const Model& model, std::ostream& out, const std::string& robot_name = "chain");
void write_urdf_file(const Model& model, const std::string& path, const std::string& robot_name = "chain");

// Roll-pitch-yaw as URDF defines it: R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d rpy_to_matrix(const Eigen::Vector3d& rpy);
Eigen::Vector3d matrix_to_rpy(const Eigen::Matrix3d& R);

}  // namespace exo::rnea
